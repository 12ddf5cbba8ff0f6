// MasterServer::Impl: the workers' side of the loop (master_loop.h; docs/master.md, "The
// socket loop"): hellos, work requests and heartbeats into the scheduler, results checked by
// the job's assembler, the scheduler's assignments and cancels out, heartbeats to the alive.
#include <algorithm>
#include <filesystem>
#include <memory>

#include "master_loop.h"

namespace slabfarm::master {

std::string MasterServer::Impl::workerAt(const std::string& route) const {
  auto it = workerOfRoute.find(route);
  return it == workerOfRoute.end() ? std::string() : it->second;
}

// Workers are known by the worker_id of their hello (the routing id when empty) and reached
// through the routing id of their latest hello.
void MasterServer::Impl::onHello(const std::string& route, const v1::WorkerHello& h) {
  WorkerInfo info;
  info.id = h.worker_id().empty() ? proto::routingIdText(route) : h.worker_id();
  info.threads = h.threads();
  info.maxSlabsInFlight = h.max_slabs_in_flight();
  for (const v1::ShaderIdentity& s : h.shaders()) {
    ShaderIdentity id;
    id.name = s.name();
    if (s.sha256().size() == id.sha256.size()) std::copy(s.sha256().begin(), s.sha256().end(), id.sha256.begin());
    info.shaders.push_back(std::move(id));
  }
  if (Status st = scheduler.hello(info); !st.isOk()) {
    log("hello from " + proto::routingIdText(route) + ": " + st.message());
    return;
  }
  if (auto old = routeOfWorker.find(info.id); old != routeOfWorker.end()) workerOfRoute.erase(old->second);
  routeOfWorker[info.id] = route;
  helloOf[info.id] = h;
  workerOfRoute[route] = info.id;
  log("worker " + info.id + " joined (" + std::to_string(info.threads) + " threads, " +
      std::to_string(info.shaders.size()) + " shaders)");
}

// A worker with a result at the intake gets no more work until it is booked (the next
// assignment is its only acknowledgement): its request's credits wait (they are a level, so
// the latest one counts).
void MasterServer::Impl::onWorkRequest(const std::string& route, uint32_t credits) {
  const std::string w = workerAt(route);
  if (!w.empty() && resultsAtIntake.count(w)) {
    scheduler.heartbeat(w);
    heldCredits[w] = credits;
    return;
  }
  if (w.empty() || !scheduler.requestWork(w, credits))
    log("work request from " + proto::routingIdText(route) + " without a hello: ignored");
}

void MasterServer::Impl::onHeartbeat(const std::string& route) {
  const std::string w = workerAt(route);
  if (!w.empty()) scheduler.heartbeat(w);
}

// A result from a peer that sent no hello is dropped: the worker reconnects and says hello
// after 3 s of the master's silence.
void MasterServer::Impl::onResultFrom(const std::string& route, proto::WireMessage&& m) {
  const std::string w = workerAt(route);
  if (w.empty()) {
    log("result from " + proto::routingIdText(route) + " without a hello: dropped");
    return;
  }
  scheduler.heartbeat(w);
  onResult(w, std::move(m));
}

// A result goes to the intake (result_intake.h): decoded, checked against the job and written
// to its spool file with fsync there, then booked by onIntakeDone on this thread. The frames
// move into the task; the loop keeps only the header's names.
void MasterServer::Impl::onResult(const std::string& worker, proto::WireMessage&& m) {
  const v1::SlabResultHeader& h = m.envelope.result();
  const SlabKey key{h.job_id(), h.frame(), h.slab_index()};
  auto job = jobs.find(h.job_id());
  const std::optional<SlabSpec> spec = scheduler.slab(key);
  if (job == jobs.end() || !spec) {
    log("result for " + describe(key) + " from " + worker + ": no such running slab: dropped");
    return;
  }
  if (!h.ok()) {
    const std::string error = firstLine(h.error());
    if (h.refused()) scheduler.workerRefused(worker, h.job_id(), error);
    else scheduler.slabFailed(worker, key, h.attempt(), error);
    log(describe(key) + " failed on " + worker + ": " + error);
    return;
  }
  if (!attemptsAtIntake.insert({key, h.attempt()}).second) {
    log("result for " + describe(key) + " from " + worker + ": that attempt is at the intake already: dropped");
    return;
  }
  IntakeDone d;
  d.worker = worker;
  d.key = key;
  d.attempt = h.attempt();
  d.y0 = spec->y0;
  d.y1 = spec->y1;
  d.file = journal->resultPath(key, spec->y0, h.attempt());
  d.wireBytes = messageBytes(m) + worker.size();
  for (const zmq::message_t& f : m.payload) d.payloadBytes += f.size();
  d.renderSeconds = h.statistics().trace_seconds() + h.statistics().resolve_seconds() + h.statistics().encode_seconds();
  // std::function needs a copyable closure: the frames (move-only) travel behind a pointer.
  auto payload = std::make_shared<std::vector<zmq::message_t>>(std::move(m.payload));
  std::function<IntakeDone()> task = [this, d = std::move(d), assembler = job->second.assembler.get(), header = h,
                                      payload]() mutable -> IntakeDone {
    try {
      if (options.beforeResultIntake) options.beforeResultIntake(d.key.job, d.key.frame);
      Result<SlabDelivery> slab = assembler->decode(header, *payload, d.y0, d.y1);
      if (!slab.ok()) {
        d.refused = slab.status();
        return std::move(d);
      }
      Result<SlabResultFileInfo> info = writeSlabResultFile(d.file, header, *payload);
      if (!info.ok()) {
        d.spoolFailed = info.status();
        return std::move(d);
      }
      // Kept as references into the spool file: the frame write streams the rows from there.
      streamSlabRowsFrom(slab.value(), header, info.value().frameOffsets, fileBytesSource(d.file));
      d.slab = std::move(slab).value();
      d.info = std::move(info).value();
    } catch (const std::exception& e) {  // a stray bad_alloc: the frame fails, the master lives
      d.spoolFailed = Status::ioError(std::string("result intake: ") + e.what());
    }
    return std::move(d);
  };
  if (!intake.submit(task)) {  // the loop reads no message while full: only when stopping
    attemptsAtIntake.erase({key, h.attempt()});
    log("result for " + describe(key) + " from " + worker + ": the intake is stopped: dropped");
    return;
  }
  ++resultsAtIntake[worker];
}

void MasterServer::Impl::drainIntake() {
  for (IntakeDone& d : intake.takeFinished()) onIntakeDone(std::move(d));
}

// First valid wins, on this thread: a result that does not fit the job counts as the slab
// failing on that worker; a spool that cannot take it fails the frame (a full disk); an
// accepted one is journaled and kept; a duplicate's file goes. Then the worker's held work
// request is let through: its next assignment follows the fsync and the row.
void MasterServer::Impl::onIntakeDone(IntakeDone&& d) {
  attemptsAtIntake.erase({d.key, d.attempt});
  auto job = jobs.find(d.key.job);
  bool keepFile = false;
  if (!d.refused.isOk()) {
    scheduler.slabFailed(d.worker, d.key, d.attempt, d.refused.message());
    log("result of " + describe(d.key) + " from " + d.worker + " refused: " + d.refused.message());
  } else if (!d.spoolFailed.isOk()) {
    log("result of " + describe(d.key) + " from " + d.worker + ": " + d.spoolFailed.message());
    if (scheduler.slab(d.key)) (void)scheduler.frameFailed(d.key.job, d.key.frame, d.spoolFailed.message());
  } else {
    counters.payload += d.payloadBytes;
    counters.resultWire += d.wireBytes;
    if (job != jobs.end() && scheduler.slabDone(d.worker, d.key, d.attempt) == ReportOutcome::kAccepted) {
      keepFile = true;
      job->second.assembler->keep(std::move(d.slab));
      job->second.tails[d.key.frame].slabEnded(clock.now());
      observeSlabDone(d);
      notifyWatchers(d.key.job, "");
      // The worker's next assignment waits for the row's commit on the journal's thread.
      journalWriter->submit([key = d.key, y0 = d.y0, y1 = d.y1, file = d.file, info = d.info](JobJournal& j) {
        return j.slabKept(key, y0, y1, file, info);
      }, [this, worker = d.worker](const Status& st) {
        if (!st.isOk()) log("journal: " + st.message() + " (the result is in the spool but not journaled)");
        resultBooked(worker);
      });
    }
  }
  if (!keepFile) {
    std::error_code ec;
    std::filesystem::remove(d.file, ec);
    resultBooked(d.worker);
  }
}

// One of the worker's results is booked (and journaled when accepted): once none is left at
// the intake, its held work request goes through.
void MasterServer::Impl::resultBooked(const std::string& worker) {
  auto at = resultsAtIntake.find(worker);
  if (at == resultsAtIntake.end() || --at->second > 0) return;
  resultsAtIntake.erase(at);
  if (auto held = heldCredits.find(worker); held != heldCredits.end()) {
    (void)scheduler.requestWork(worker, held->second);
    heldCredits.erase(held);
  }
}

void MasterServer::Impl::sendAssignments() {
  for (const Assignment& a : scheduler.dispatch()) {
    auto route = routeOfWorker.find(a.worker);
    auto job = jobs.find(a.slab.job);
    if (route == routeOfWorker.end() || job == jobs.end()) continue;
    job->second.tails[a.slab.frame].assigned(clock.now());
    proto::WireMessage m;
    v1::SlabAssignment* s = m.envelope.mutable_assignment();
    s->set_job_id(a.slab.job);
    s->set_frame(a.slab.frame);
    s->set_slab_index(a.slab.slab);
    s->set_y0(a.y0);
    s->set_y1(a.y1);
    s->set_attempt(a.attempt);
    *s->mutable_bundle() = job->second.bundle;
    *s->mutable_settings() = job->second.settings;
    s->set_output_name(std::filesystem::path(job->second.assembler->outputPath(a.slab.frame)).filename().string());
    send(route->second, std::move(m));
  }
}

void MasterServer::Impl::sendCancel(const CancelSlab& c) {
  auto route = routeOfWorker.find(c.worker);
  if (route == routeOfWorker.end()) return;
  proto::WireMessage m;
  v1::Cancel* cancel = m.envelope.mutable_cancel();
  cancel->set_job_id(c.slab.job);
  cancel->set_frame(c.slab.frame);
  cancel->set_slab_index(c.slab.slab);
  send(route->second, std::move(m));
}

// Once a heartbeat interval, to every worker the scheduler thinks alive.
void MasterServer::Impl::heartbeats() {
  const auto now = std::chrono::steady_clock::now();
  if (now - lastHeartbeat < options.heartbeat) return;
  lastHeartbeat = now;
  for (const WorkerStatus& w : scheduler.workers()) {
    if (!w.alive) continue;
    auto route = routeOfWorker.find(w.id);
    if (route == routeOfWorker.end()) continue;
    proto::WireMessage m;
    m.envelope.mutable_heartbeat();
    send(route->second, std::move(m));
  }
}

}  // namespace slabfarm::master
