// HttpRoutes: what the master's HTTP side answers (docs/api.md), with no socket: a request's
// method, path and Authorization header in, the status, headers and body out. The HTTP server
// (http_server.h) only adapts cpp-httplib to it, so tests call it directly.
//   - Read-only: GET and HEAD; any other method 405 with `Allow: GET, HEAD`.
//   - With a token, a request without `Authorization: Bearer TOKEN` gets 401 (before anything
//     else is looked at).
//   - /metrics (text/plain; version=0.0.4), /api/v1/status, /api/v1/jobs, /api/v1/jobs/ID,
//     /api/v1/workers (application/json); an unknown job or path: 404 {"error": "..."}.
//   - `/` the web monitor's page (monitor_page.h, text/html), `/thumbs/JOB/FRAME.png` a finished
//     frame's thumbnail from the spool (thumbnail_spool.h; 404 for anything else there).
// Every answer comes from the board's latest snapshot: a request never waits for the loop.
// Ownership: borrows the board (must outlive it). Thread contract: answer() from any thread.
#pragma once

#include <filesystem>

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
  // `token` empty: no token asked for (a loopback bind, or --insecure). `spool`: the master's,
  // where the thumbnails are.
  HttpRoutes(const SnapshotBoard& board, std::string token, std::filesystem::path spool = {})
      : board_(board), token_(std::move(token)), spool_(std::move(spool)) {}

  HttpReply answer(const HttpRequest& request) const;

 private:
  const SnapshotBoard& board_;
  const std::string token_;
  const std::filesystem::path spool_;
};

}  // namespace slabfarm::master
