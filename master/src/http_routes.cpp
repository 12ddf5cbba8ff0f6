// HttpRoutes (http_routes.h).
#include "http_routes.h"

#include <nlohmann/json.hpp>

#include "api_documents.h"
#include "bearer_token.h"
#include "metrics_page.h"
#include "monitor_page.h"
#include "thumbnail_spool.h"

namespace slabfarm::master {
namespace {

constexpr const char* kJson = "application/json";
constexpr const char* kJobsPrefix = "/api/v1/jobs/";

HttpReply json(int status, const nlohmann::ordered_json& document) {
  // A path echoed in an error may hold bytes that are not UTF-8: replaced, never thrown.
  return HttpReply{status, kJson, document.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n", {}};
}

HttpReply error(int status, const std::string& why) { return json(status, {{"error", why}}); }

bool ended(const nlohmann::ordered_json& job) {
  const std::string state = job.value("state", "");
  return state == "done" || state == "failed" || state == "cancelled";
}

// The web monitor (docs/monitor.md) from the snapshot's documents: a slab map for every queued
// or running job and the most recent ended ones the page shows (the last in the list).
HttpReply monitor(const MasterSnapshot& s) {
  const nlohmann::ordered_json jobs = jobsDocument(s);
  const nlohmann::ordered_json& list = jobs["jobs"];
  size_t endedLeft = 0;
  for (const auto& j : list) endedLeft += ended(j) ? 1 : 0;
  std::vector<nlohmann::json> details;
  for (const auto& j : list) {
    if (ended(j) && endedLeft-- > kEndedJobsShown) continue;
    if (std::optional<nlohmann::ordered_json> d = jobDocument(s, j.value("id", ""))) details.emplace_back(*d);
  }
  return HttpReply{200, "text/html; charset=utf-8",
                   renderMonitorPage(nlohmann::json(statusDocument(s)), nlohmann::json(jobs), details,
                                     nlohmann::json(workersDocument(s))),
                   {{"Cache-Control", "no-store"}}};
}

}  // namespace

HttpReply HttpRoutes::answer(const HttpRequest& request) const {
  if (!token_.empty() && !bearerMatches(request.authorization, token_)) {
    HttpReply r = error(401, "this master's HTTP side needs `Authorization: Bearer TOKEN` (its --http-token)");
    r.headers.push_back({"WWW-Authenticate", "Bearer"});
    return r;
  }
  if (request.method != "GET" && request.method != "HEAD") {
    HttpReply r = error(405, request.method + " " + request.path + ": the master's HTTP side is read-only (GET, HEAD)");
    r.headers.push_back({"Allow", "GET, HEAD"});
    return r;
  }
  const std::shared_ptr<const MasterSnapshot> snapshot = board_.latest();
  const std::string& path = request.path;
  if (path == "/") return monitor(*snapshot);
  if (path.rfind("/thumbs/", 0) == 0) {
    Result<std::string> png = readThumbnailForUrl(spool_, path);
    if (!png.ok()) return error(404, png.status().message());
    return HttpReply{200, "image/png", std::move(png).value(), {{"Cache-Control", "no-store"}}};
  }
  if (path == "/metrics") return HttpReply{200, "text/plain; version=0.0.4; charset=utf-8", metricsPage(*snapshot), {}};
  if (path == "/api/v1/status") return json(200, statusDocument(*snapshot));
  if (path == "/api/v1/jobs") return json(200, jobsDocument(*snapshot));
  if (path == "/api/v1/workers") return json(200, workersDocument(*snapshot));
  if (path.rfind(kJobsPrefix, 0) == 0) {
    const std::string id = path.substr(std::string(kJobsPrefix).size());
    if (std::optional<nlohmann::ordered_json> job = jobDocument(*snapshot, id)) return json(200, *job);
    return error(404, "job " + id + ": unknown");
  }
  return error(404, path + ": no such page (see /, /api/v1/status, /api/v1/jobs, /api/v1/workers, /metrics)");
}

}  // namespace slabfarm::master
