// MasterServer::Impl: the HTTP side (master_loop.h; docs/api.md, docs/master-threads.md):
// `--http` checked at bind() before the spool is touched (bind_safety.h) and its server started
// once the socket is bound; what each booked slab and written frame took recorded in the
// metrics and the job's progress; the snapshot the HTTP threads read, taken on the loop at most
// every options.snapshotEvery and published on the board (a pointer swap).
#include "master_loop.h"
#include "bearer_token.h"
#include "bind_safety.h"
#include "slabfarm/version.h"

namespace slabfarm::master {

Status MasterServer::Impl::checkHttp() {
  if (options.http.empty()) {
    if (!options.httpToken.empty())
      return Status::invalidArgument("master: --http-token " + options.httpToken.string() + " needs --http ADDR:PORT");
    return Status::ok();
  }
  Result<HttpAddress> address = parseHttpAddress(options.http);
  if (!address.ok()) return address.status().withContext("master");
  std::string warning;
  if (Status st = checkHttpBindSafety(options.http, !options.httpToken.empty(), options.insecure, warning); !st.isOk())
    return st;
  if (!warning.empty()) log(warning);
  // With keys a client sees only its own jobs; the HTTP side shows every job, so it is an
  // admin's and needs the token even on loopback (other local users).
  if (keyed && options.httpToken.empty() && !options.insecure)
    return Status::invalidArgument("master: --http on a master with --key needs --http-token FILE: it shows every "
                                   "job, while keys show a client only its own (docs/api.md), or --insecure");
  if (!options.httpToken.empty()) {
    Result<std::string> token = readBearerToken(options.httpToken);
    if (!token.ok()) return token.status().withContext("master");
    httpToken = std::move(token).value();
  }
  return Status::ok();
}

Status MasterServer::Impl::startHttp() {
  if (options.http.empty()) return Status::ok();
  publishSnapshot(true);  // the first requests see the resumed jobs
  httpRoutes = std::make_unique<HttpRoutes>(board, httpToken, options.spool);
  Result<std::unique_ptr<HttpServer>> server = HttpServer::start(parseHttpAddress(options.http).value(), *httpRoutes);
  if (!server.ok()) return server.status().withContext("master");
  http = std::move(server).value();
  log("HTTP on " + http->url() + (httpToken.empty() ? "" : " (bearer token)"));
  return Status::ok();
}

void MasterServer::Impl::observeSlabDone(const IntakeDone& d) {
  ++metrics.slabsCompleted;
  metrics.slabRenderSeconds.observe(d.renderSeconds);
  if (auto job = jobs.find(d.key.job); job != jobs.end())
    job->second.progress.slabDone(d.key.frame, d.key.slab, d.worker, d.renderSeconds);
}

void MasterServer::Impl::observeFrameWritten(const FrameWritten& w) {
  metrics.frameAssemblySeconds.observe(w.seconds);
  if (auto job = jobs.find(w.job); job != jobs.end()) job->second.progress.frameWritten(w.frame, w.seconds);
}

// The cost on the loop: every job's status (small), the live jobs' frames and slabs, the
// workers; an ended job's message is built once and shared after (frozenJobs).
void MasterServer::Impl::publishSnapshot(bool now) {
  if (!http && !now) return;  // no HTTP side: nobody reads it
  const auto at = std::chrono::steady_clock::now();
  if (!now && at - lastSnapshot < options.snapshotEvery) return;
  lastSnapshot = at;
  auto s = std::make_shared<MasterSnapshot>();
  s->version = slabfarmVersion();
  s->gitCommit = slabfarmGitCommit();
  s->uptimeSeconds = std::chrono::duration<double>(at - started).count();
  s->endpoint = endpoint;
  s->keyed = keyed;
  s->masterRun = runId;
  // Ended jobs are frozen: neither their status (outputs and all) nor their frames are built again.
  for (const auto& [id, kept] : endedBefore) {
    std::shared_ptr<const v1::JobStatus>& frozen = frozenJobs[id];
    if (!frozen) {
      auto status = std::make_shared<v1::JobStatus>(kept);
      status->set_master_run(runId);
      frozen = std::move(status);
    }
    s->jobs.push_back(frozen);
  }
  for (const JobStatus& js : scheduler.jobs()) {
    if (auto frozen = frozenJobs.find(js.id); frozen != frozenJobs.end()) {
      s->jobs.push_back(frozen->second);
      continue;
    }
    auto status = std::make_shared<v1::JobStatus>(statusMessage(js));
    const JobState* book = scheduler.book(js.id);
    auto record = jobs.find(js.id);
    if (record != jobs.end()) record->second.progress.fill(*status, book);
    if (book && !book->finished())
      for (const FrameState& f : book->frames) s->queueDepth += f.queue.size();
    // Ended for good once its end ran (its outputs all in).
    if (book && book->finished() && record != jobs.end() && record->second.finished) frozenJobs[js.id] = status;
    s->jobs.push_back(std::move(status));
  }
  std::stable_sort(s->jobs.begin(), s->jobs.end(), [](const auto& a, const auto& b) {
    return jobNumber(a->job_id()) < jobNumber(b->job_id());
  });
  v1::WorkerList workers = workerList();
  s->workers.assign(std::make_move_iterator(workers.mutable_workers()->begin()),
                    std::make_move_iterator(workers.mutable_workers()->end()));
  s->metrics = metrics;
  s->wire = counters;
  board.publish(std::move(s));
}

}  // namespace slabfarm::master
