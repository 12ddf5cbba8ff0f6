// HttpServer (http_server.h): cpp-httplib adapted to HttpRoutes.
#include "http_server.h"

#include <httplib.h>

#include <chrono>
#include <thread>

namespace slabfarm::master {
namespace {

constexpr size_t kThreads = 4;
constexpr size_t kMaxBodyBytes = 1024;

}  // namespace

Result<HttpAddress> parseHttpAddress(const std::string& text) {
  const std::string flag = "--http " + text + ": ";
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    return Status::invalidArgument(flag + "expected HOST:PORT (e.g. 127.0.0.1:8080; port 0 picks one)");
  HttpAddress a;
  a.host = text.substr(0, colon);
  if (a.host.front() == '[') {
    if (a.host.back() != ']') return Status::invalidArgument(flag + "an IPv6 host needs its closing ']'");
    a.host = a.host.substr(1, a.host.size() - 2);
  }
  const std::string port = text.substr(colon + 1);
  if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
    return Status::invalidArgument(flag + "port '" + port + "' is not 0..65535");
  a.port = std::stoi(port);
  return a;
}

struct HttpServer::Impl {
  httplib::Server server;
  std::thread thread;
  std::string url;
};

HttpServer::HttpServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

HttpServer::~HttpServer() {
  impl_->server.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

std::string HttpServer::url() const { return impl_->url; }

Result<std::unique_ptr<HttpServer>> HttpServer::start(const HttpAddress& address, const HttpRoutes& routes) {
  auto impl = std::make_unique<Impl>();
  httplib::Server& s = impl->server;
  s.new_task_queue = [] { return new httplib::ThreadPool(kThreads); };
  s.set_payload_max_length(kMaxBodyBytes);
  s.set_read_timeout(5, 0);
  s.set_write_timeout(5, 0);
  s.set_keep_alive_timeout(2);
  // Every request, whatever its method or path, is the routes' to answer (405 and 401 included).
  s.set_pre_routing_handler([&routes](const httplib::Request& req, httplib::Response& res) {
    HttpReply r;
    try {
      r = routes.answer(HttpRequest{req.method, req.path, req.get_header_value("Authorization")});
    } catch (const std::exception& e) {  // a stray bad_alloc: this request fails, the master lives
      r = HttpReply{500, "text/plain", std::string("internal error: ") + e.what() + "\n", {}};
    }
    res.status = r.status;
    for (const auto& [name, value] : r.headers) res.set_header(name, value);
    res.set_content(std::move(r.body), r.contentType.c_str());
    return httplib::Server::HandlerResponse::Handled;
  });
  const int port = address.port == 0 ? s.bind_to_any_port(address.host) : (s.bind_to_port(address.host, address.port) ? address.port : -1);
  const std::string shown = address.host.find(':') != std::string::npos ? "[" + address.host + "]" : address.host;
  if (port < 0)
    return Status::ioError("--http " + shown + ":" + std::to_string(address.port) +
                           ": cannot listen there (in use, or not an address of this machine)");
  impl->url = "http://" + shown + ":" + std::to_string(port);
  impl->thread = std::thread([server = &impl->server] { server->listen_after_bind(); });
  // httplib's stop() does nothing before its accept loop runs: wait for it, so that a server
  // destroyed at once still stops (the socket already queues connections meanwhile).
  for (int i = 0; i < 5000 && !impl->server.is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  if (!impl->server.is_running()) {
    impl->server.stop();
    impl->thread.detach();  // never started in 5 s: not waited for
    return Status::ioError("--http " + shown + ":" + std::to_string(port) + ": the HTTP server did not start");
  }
  return std::unique_ptr<HttpServer>(new HttpServer(std::move(impl)));
}

}  // namespace slabfarm::master
