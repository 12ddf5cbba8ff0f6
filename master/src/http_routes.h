// HttpRoutes: what the master's HTTP side answers (docs/api.md), with no socket: a request's
// method, path and Authorization header in, the status, headers and body out. The HTTP server
// (http_server.h) only adapts cpp-httplib to it, so tests call it directly.
//   - Read-only: GET and HEAD; any other method 405 with `Allow: GET, HEAD`.
//   - With a token, a request without `Authorization: Bearer TOKEN` gets 401 (before anything
//     else is looked at).
//   - /metrics (text/plain; version=0.0.4), /api/v1/status, /api/v1/jobs, /api/v1/jobs/ID,
//     /api/v1/workers (application/json); an unknown job or path: 404 {"error": "..."}.
//   - `/` is the web monitor's (another module's); until it is wired, 404 like any other path.
// Every answer comes from the board's latest snapshot: a request never waits for the loop.
// Ownership: borrows the board (must outlive it). Thread contract: answer() from any thread.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "snapshot_board.h"

namespace slabfarm::master {

struct HttpRequest {
  std::string method;         // "GET", "HEAD", ...
  std::string path;           // without the query string
  std::string authorization;  // the header's value, "" when absent
};

struct HttpReply {
  int status = 200;
  std::string contentType;
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // beside Content-Type
};

class HttpRoutes {
 public:
  // `token` empty: no token asked for (a loopback bind, or --insecure).
  HttpRoutes(const SnapshotBoard& board, std::string token) : board_(board), token_(std::move(token)) {}

  HttpReply answer(const HttpRequest& request) const;

 private:
  const SnapshotBoard& board_;
  const std::string token_;
};

}  // namespace slabfarm::master
