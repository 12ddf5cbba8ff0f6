// HttpServer: the master's HTTP side (docs/api.md) on cpp-httplib: a listening socket and a
// small pool of threads of its own that answer every request with HttpRoutes
// (http_routes.h) from the published snapshot. It never calls into the loop, so a slow or
// hostile HTTP client cannot make the master deaf (docs/master-threads.md).
// Limits: 4 threads, requests' bodies refused over 1 KiB (it is read-only), 5 s read and write
// timeouts, idle keep-alive connections closed after 2 s.
//
// Ownership: owns the httplib server, its accept thread and pool; borrows the routes (they
// must outlive it). Thread contract: start() and the destructor on one thread; the destructor
// stops accepting, finishes the requests being answered and joins every thread.
#pragma once

#include <memory>
#include <string>

#include "http_routes.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

// "HOST:PORT" (an IPv6 host in brackets: "[::1]:8080"); port 0 picks a free one.
struct HttpAddress {
  std::string host;  // as given, brackets stripped
  int port = 0;
};
// Errors name the flag and the value: "--http 127.0.0.1: expected HOST:PORT".
Result<HttpAddress> parseHttpAddress(const std::string& text);

class HttpServer {
 public:
  static Result<std::unique_ptr<HttpServer>> start(const HttpAddress& address, const HttpRoutes& routes);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // "http://HOST:PORT" with the port bound (IPv6 hosts in brackets).
  std::string url() const;

 private:
  struct Impl;
  explicit HttpServer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slabfarm::master
