// MasterServer::Impl: the workers' side of the loop (master_loop.h; docs/master.md, "The
// socket loop"): hellos, work requests and heartbeats into the scheduler, results checked by
// the job's assembler, the scheduler's assignments and cancels out, heartbeats to the alive.
#include <algorithm>
#include <filesystem>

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

void MasterServer::Impl::onWorkRequest(const std::string& route, uint32_t credits) {
  const std::string w = workerAt(route);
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
  Result<SlabDelivery> slab = job->second.assembler->decode(h, m.payload, spec->y0, spec->y1);
  if (!slab.ok()) {
    // A result that does not fit the job counts as the slab failing on that worker.
    scheduler.slabFailed(worker, key, h.attempt(), slab.status().message());
    log("result of " + describe(key) + " from " + worker + " refused: " + slab.status().message());
    return;
  }
  for (const zmq::message_t& f : m.payload) counters.payload += f.size();
  counters.resultWire += messageBytes(m) + worker.size();
  if (scheduler.slabDone(worker, key, h.attempt()) == ReportOutcome::kAccepted) {
    // Durable before the loop sends this worker anything more (its next assignment is what
    // tells it the result arrived): written synchronously, one small transaction per slab.
    if (Status st = journal->slabDone(key, spec->y0, spec->y1, h, m.payload); !st.isOk())
      log("journal: " + st.message() + " (the result is kept in memory only)");
    job->second.assembler->keep(std::move(slab).value());
    job->second.tails[h.frame()].slabEnded(clock.now());
    notifyWatchers(h.job_id(), "");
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
