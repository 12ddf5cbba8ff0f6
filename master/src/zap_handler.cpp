// ZapHandler (zap_handler.h): RFC 27's request and reply frames over a REP socket.
#include "zap_handler.h"

#include <cerrno>
#include <chrono>
#include <iterator>
#include <map>
#include <vector>

#include <zmq_addon.hpp>

namespace slabfarm::master {
namespace {

using Clock = std::chrono::steady_clock;

std::string z85Of(const zmq::message_t& key) {
  if (key.size() != 32) return {};
  char text[41];
  if (!zmq_z85_encode(text, static_cast<const uint8_t*>(key.data()), 32)) return {};
  return std::string(text, 40);
}

}  // namespace

Result<std::unique_ptr<ZapHandler>> ZapHandler::start(zmq::context_t& context, std::filesystem::path authorizedFile,
                                                      std::shared_ptr<KeyRing> ring, std::atomic<bool>* reload,
                                                      std::function<void(const std::string&)> log) {
  try {
    zmq::socket_t s(context, zmq::socket_type::rep);
    s.set(zmq::sockopt::linger, 0);
    s.bind("inproc://zeromq.zap.01");
    return std::unique_ptr<ZapHandler>(
        new ZapHandler(std::move(s), std::move(authorizedFile), std::move(ring), reload, std::move(log)));
  } catch (const zmq::error_t& e) {
    return Status::ioError(std::string("master: ZAP handler: ") + e.what());
  }
}

ZapHandler::ZapHandler(zmq::socket_t socket, std::filesystem::path file, std::shared_ptr<KeyRing> ring,
                       std::atomic<bool>* reload, std::function<void(const std::string&)> log)
    : socket_(std::move(socket)), file_(std::move(file)), ring_(std::move(ring)), reload_(reload), log_(std::move(log)) {
  thread_ = std::thread([this] { run(); });
}

ZapHandler::~ZapHandler() {
  stop_.store(true);
  if (thread_.joinable()) thread_.join();
}

void ZapHandler::run() {
  while (!stop_.load()) {
    if (reload_ && reload_->exchange(false)) reread();
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    try {
      if (zmq::poll(&item, 1, std::chrono::milliseconds(100)) <= 0) continue;
      std::vector<zmq::message_t> request;
      if (!zmq::recv_multipart(socket_, std::back_inserter(request), zmq::recv_flags::dontwait)) continue;
      answer(request);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      if (e.num() == ETERM) return;
      log_(std::string("ZAP handler: ") + e.what());
    }
  }
}

// Request: version "1.0", request id, domain, address, routing id, mechanism, credentials...
// Reply: version, request id, status code, status text, user id, metadata.
void ZapHandler::answer(std::vector<zmq::message_t>& request) {
  auto reply = [&](const std::string& code, const std::string& text, const std::string& user) {
    std::vector<zmq::message_t> out;
    out.emplace_back(std::string("1.0"));
    out.emplace_back(request.size() > 1 ? request[1].to_string() : std::string());
    out.emplace_back(code);
    out.emplace_back(text);
    out.emplace_back(user);
    out.emplace_back();
    (void)zmq::send_multipart(socket_, out);
  };
  if (request.size() < 6 || request[0].to_string_view() != "1.0") return reply("500", "bad ZAP request", "");
  const std::string address = request[3].to_string();
  if (request[5].to_string_view() != "CURVE" || request.size() < 7) {
    refused_.fetch_add(1);
    log_("refused a " + request[5].to_string() + " connection from " + address + ": this master takes CURVE keys only");
    return reply("400", "CURVE keys only", "");
  }
  const std::string key = z85Of(request[6]);
  const std::shared_ptr<const AuthorizedKeys> keys = ring_->current();
  if (keys->find(key) != nullptr) return reply("200", "OK", key);
  refused_.fetch_add(1);
  const Clock::time_point now = Clock::now();
  auto it = lastLogged_.find(key);
  if (it == lastLogged_.end() || now - it->second > std::chrono::minutes(1)) {
    if (lastLogged_.size() > 1000) lastLogged_.clear();
    lastLogged_[key] = now;
    log_("refused key " + key + " from " + address + ": not in " + file_.string());
  }
  reply("400", "key not authorized", "");
}

void ZapHandler::reread() {
  Result<AuthorizedKeys> keys = AuthorizedKeys::read(file_);
  if (!keys.ok()) {
    log_("SIGHUP: keeping the " + std::to_string(ring_->current()->size()) + " keys in force: " + keys.status().message());
    return;
  }
  const size_t n = keys.value().size();
  ring_->replace(std::make_shared<const AuthorizedKeys>(std::move(keys).value()));
  log_("SIGHUP: " + file_.string() + " read again: " + std::to_string(n) + " keys");
}

}  // namespace slabfarm::master
