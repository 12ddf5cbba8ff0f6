// MasterServer (see master_server.h): message handling, the scheduler's outputs, heartbeats.
#include "master_server.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>

#include <zmq.hpp>

#include "bundle_store.h"
#include "clock.h"
#include "job_assembler.h"
#include "scheduler.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/sha256.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;
using proto::WireMessage;

constexpr uint64_t kMaxBundleBytes = uint64_t(4) << 30;
constexpr uint32_t kMaxChunk = 1u << 20;

// Bytes the master moved: every frame of every message in and out (routing ids included), and
// the layer rows and shader files results carried (what a job must move at least).
struct WireCounters {
  uint64_t wire = 0, payload = 0;
  uint64_t resultWire = 0;  // the result messages alone (header + frames + routing id)
  double assemblySeconds = 0;  // writing frames: shader files, Proc, stitching, PSD
};

uint64_t messageBytes(const WireMessage& m) {
  uint64_t n = m.envelope.ByteSizeLong();
  for (const zmq::message_t& f : m.payload) n += f.size();
  return n;
}

struct JobRecord {
  WireCounters atSubmit;           // the counters when the job was submitted
  std::chrono::steady_clock::time_point submitted;
  std::unique_ptr<JobAssembler> assembler;
  v1::JobSettings settings;  // what every assignment of the job carries
  v1::BundleRef bundle;
  std::vector<std::string> outputs;
  std::set<std::string> watchers;  // clients' routing ids
  bool finished = false;           // the assembler's shaders were cleaned up
};

std::string firstLine(std::string s) {
  const size_t nl = s.find('\n');
  if (nl != std::string::npos) s.resize(nl);
  return s.size() > 1000 ? s.substr(0, 1000) : s;
}

v1::JobStatus::State stateOf(JobPhase p) {
  switch (p) {
    case JobPhase::kQueued: return v1::JobStatus::QUEUED;
    case JobPhase::kRunning: return v1::JobStatus::RUNNING;
    case JobPhase::kDone: return v1::JobStatus::DONE;
    case JobPhase::kFailed: return v1::JobStatus::FAILED;
    case JobPhase::kCancelled: return v1::JobStatus::CANCELLED;
  }
  return v1::JobStatus::STATE_UNSPECIFIED;
}

}  // namespace

struct MasterServer::Impl {
  MasterOptions options;
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::router};
  proto::WireLimits limits;
  SteadyClock clock;
  Scheduler scheduler{clock};
  std::optional<BundleStore> bundles;
  std::map<std::string, JobRecord> jobs;
  std::map<std::string, std::string> routeOfWorker;  // worker id -> routing id
  std::map<std::string, std::string> workerOfRoute;
  std::map<std::string, v1::WorkerHello> helloOf;  // worker id -> its latest hello
  std::chrono::steady_clock::time_point lastHeartbeat{};
  std::string endpoint;
  WireCounters counters;

  explicit Impl(MasterOptions o) : options(std::move(o)), scheduler(clock, SchedulerConfig{options.deadAfter}) {}

  void log(const std::string& line) const {
    if (options.log) options.log(line);
  }
  void send(const std::string& route, WireMessage&& m) {
    counters.wire += messageBytes(m) + route.size();
    if (proto::WireStatus st = proto::sendTo(socket, route, std::move(m)); !st.ok()) log(st.error().message);
  }
  void sendError(const std::string& route, v1::ErrorReply::Code code, const std::string& text, uint64_t request) {
    WireMessage m;
    m.envelope.set_request_id(request);
    m.envelope.mutable_error()->set_code(code);
    m.envelope.mutable_error()->set_message(firstLine(text));
    send(route, std::move(m));
  }

  void handle(const std::string& route, WireMessage&& m);
  void onHello(const std::string& route, const v1::WorkerHello& h);
  void onResult(const std::string& worker, WireMessage&& m);
  void onBundleRequest(const std::string& route, const v1::BundleChunkRequest& r, uint64_t request);
  void onBundleChunk(const std::string& route, WireMessage&& m);
  void onSubmit(const std::string& route, const v1::JobSubmit& s, uint64_t request);
  void replyStatus(const std::string& route, const std::string& job, uint64_t request);
  void replyWorkers(const std::string& route, uint64_t request);
  void processEvents();
  void sendAssignments();
  void notifyWatchers(const std::string& job, const std::string& message);
  void finishJob(const std::string& job);
  void heartbeats();
  v1::JobStatus statusMessage(const JobStatus& s) const;
};

void MasterServer::Impl::handle(const std::string& route, WireMessage&& m) {
  const v1::Envelope& e = m.envelope;
  const uint64_t request = e.request_id();
  auto worker = [&]() -> std::string {
    auto it = workerOfRoute.find(route);
    return it == workerOfRoute.end() ? std::string() : it->second;
  };
  switch (e.body_case()) {
    case v1::Envelope::kHello: onHello(route, e.hello()); return;
    case v1::Envelope::kWorkRequest: {
      const std::string w = worker();
      if (w.empty() || !scheduler.requestWork(w, e.work_request().credits()))
        log("work request from " + proto::routingIdText(route) + " without a hello: ignored");
      return;
    }
    case v1::Envelope::kHeartbeat: {
      const std::string w = worker();
      if (!w.empty()) scheduler.heartbeat(w);
      return;
    }
    case v1::Envelope::kResult: {
      const std::string w = worker();
      if (w.empty()) {
        log("result from " + proto::routingIdText(route) + " without a hello: dropped");
        return;
      }
      scheduler.heartbeat(w);
      onResult(w, std::move(m));
      return;
    }
    case v1::Envelope::kBundleRequest: {
      const std::string w = worker();
      if (!w.empty()) scheduler.heartbeat(w);
      onBundleRequest(route, e.bundle_request(), request);
      return;
    }
    case v1::Envelope::kBundleChunk: onBundleChunk(route, std::move(m)); return;
    case v1::Envelope::kSubmit: onSubmit(route, e.submit(), request); return;
    case v1::Envelope::kStatusRequest: replyStatus(route, e.status_request().job_id(), request); return;
    case v1::Envelope::kJobCancel: {
      const std::string& job = e.job_cancel().job_id();
      if (Status st = scheduler.cancelJob(job); !st.isOk()) {
        sendError(route, v1::ErrorReply::UNKNOWN_JOB, st.message(), request);
        return;
      }
      processEvents();
      replyStatus(route, job, request);
      return;
    }
    case v1::Envelope::kListWorkers: replyWorkers(route, request); return;
    case v1::Envelope::kWatch: {
      auto it = jobs.find(e.watch().job_id());
      if (it == jobs.end()) {
        sendError(route, v1::ErrorReply::UNKNOWN_JOB, "job " + e.watch().job_id() + ": unknown", request);
        return;
      }
      it->second.watchers.insert(route);
      replyStatus(route, it->first, request);  // where it stands now; progress events follow
      return;
    }
    case v1::Envelope::kError:
      log("error from " + proto::routingIdText(route) + ": " + firstLine(e.error().message()));
      return;
    default:
      log("message " + std::to_string(int(e.body_case())) + " from " + proto::routingIdText(route) +
          " is not one a master takes: dropped");
      return;
  }
}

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

void MasterServer::Impl::onResult(const std::string& worker, WireMessage&& m) {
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
  Result<ReceivedSlab> slab = job->second.assembler->decode(h, m.payload, spec->y0, spec->y1);
  if (!slab.ok()) {
    // A result that does not fit the job counts as the slab failing on that worker.
    scheduler.slabFailed(worker, key, h.attempt(), slab.status().message());
    log("result of " + describe(key) + " from " + worker + " refused: " + slab.status().message());
    return;
  }
  for (const zmq::message_t& f : m.payload) counters.payload += f.size();
  counters.resultWire += messageBytes(m) + worker.size();
  if (scheduler.slabDone(worker, key, h.attempt()) == ReportOutcome::kAccepted) {
    job->second.assembler->keep(std::move(slab).value());
    notifyWatchers(h.job_id(), "");
  }
}

void MasterServer::Impl::onBundleRequest(const std::string& route, const v1::BundleChunkRequest& r, uint64_t request) {
  const std::optional<Sha256> hash = sha256FromBytes(r.sha256());
  if (!hash || !bundles->has(*hash)) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, "bundle request for a bundle this master does not have", request);
    return;
  }
  Result<std::vector<uint8_t>> bytes = bundles->readChunk(*hash, r.offset(), std::min(r.length(), kMaxChunk));
  Result<uint64_t> total = bundles->size(*hash);
  if (!bytes.ok() || !total.ok()) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, bytes.ok() ? total.status().message() : bytes.status().message(), request);
    return;
  }
  WireMessage m;
  m.envelope.set_request_id(request);
  v1::BundleChunk* c = m.envelope.mutable_bundle_chunk();
  c->set_sha256(r.sha256());
  c->set_offset(r.offset());
  c->set_total_size(total.value());
  m.payload.emplace_back(bytes.value().data(), bytes.value().size());
  send(route, std::move(m));
}

void MasterServer::Impl::onBundleChunk(const std::string& route, WireMessage&& m) {
  const v1::BundleChunk& c = m.envelope.bundle_chunk();
  const std::optional<Sha256> hash = sha256FromBytes(c.sha256());
  if (!hash) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, "bundle chunk: sha256 is not 32 bytes", m.envelope.request_id());
    return;
  }
  const zmq::message_t& data = m.payload.at(0);  // the codec checked the layout
  if (Status st = bundles->putChunk(*hash, c.offset(), c.total_size(), data.data(), data.size()); !st.isOk()) {
    log("bundle upload from " + proto::routingIdText(route) + ": " + st.message());
    sendError(route, v1::ErrorReply::BAD_MESSAGE, st.message(), m.envelope.request_id());
  }
}

void MasterServer::Impl::onSubmit(const std::string& route, const v1::JobSubmit& s, uint64_t request) {
  auto refuse = [&](const std::string& why) { sendError(route, v1::ErrorReply::REFUSED, why, request); };
  const std::optional<Sha256> hash = sha256FromBytes(s.bundle().sha256());
  if (!hash || !bundles->has(*hash)) return refuse("submit: the scene bundle was not uploaded (send its bundle_chunks first)");
  if (s.output_pattern().empty() || !fs::path(s.output_pattern()).is_absolute())
    return refuse("submit: the output pattern must be an absolute path on the master");
  Result<RenderSettings> submitted = jobSubmitSettings(s);
  if (!submitted.ok()) return refuse(submitted.status().message());
  const RenderSettings& settings = submitted.value();
  if (Status st = validateRenderSettings(settings); !st.isOk()) return refuse(st.message());
  std::error_code ec;
  const fs::path folder = fs::path(s.output_pattern()).parent_path();
  if (!fs::is_directory(folder, ec)) return refuse("submit: output folder " + folder.string() + " does not exist on the master");
  Result<std::unique_ptr<JobAssembler>> assembler = JobAssembler::create(settings, s.output_pattern(), options.shaderPath);
  if (!assembler.ok()) return refuse(assembler.status().message());
  JobRecord record;
  record.bundle = s.bundle();
  // What the workers get: the settings as the client sent them (job_settings_wire.h) and the
  // job's own shaders named as the master loaded them, with the hashes of the master's copies
  // (workers load their own and compare).
  record.settings = jobSettingsToWire(settings);
  JobSpec spec;
  spec.priority = s.priority();
  const auto& loaded = assembler.value()->shaders();
  const size_t first = settings.layers.empty() ? 0 : 1;  // the standard shader comes first
  for (size_t i = 0; i < settings.shaders.size(); ++i) {
    const LayerShader& shader = *loaded[first + i];
    Result<Sha256> sha = sha256OfFile(shader.fileName());
    if (!sha.ok()) return refuse(sha.status().message());
    v1::ShaderUse* use = record.settings.mutable_shaders(int(i));
    use->set_name(shader.name());
    use->set_sha256(std::string(sha.value().begin(), sha.value().end()));
    spec.shaders.push_back(ShaderIdentity{shader.name(), sha.value(), shader.fileName()});
  }
  const uint32_t rows = settings.slabRows > 0 ? settings.slabRows : options.defaultSlabRows;
  for (int32_t f = settings.frameFirst; f <= settings.frameLast; ++f) {
    FrameSpec frame;
    frame.frame = f;
    for (uint32_t y0 = 0; y0 < settings.height; y0 += rows) frame.slabs.push_back({y0, std::min(settings.height, y0 + rows), 1.0});
    spec.frames.push_back(std::move(frame));
  }
  Result<std::string> id = scheduler.submit(spec);
  if (!id.ok()) return refuse(id.status().message());
  record.assembler = std::move(assembler).value();
  record.atSubmit = counters;
  record.submitted = std::chrono::steady_clock::now();
  jobs[id.value()] = std::move(record);
  log("job " + id.value() + " submitted: " + std::to_string(spec.frames.size()) + " frames of " +
      std::to_string(spec.frames.empty() ? 0 : spec.frames[0].slabs.size()) + " slabs");
  WireMessage m;
  m.envelope.set_request_id(request);
  m.envelope.mutable_submitted()->set_job_id(id.value());
  send(route, std::move(m));
}

v1::JobStatus MasterServer::Impl::statusMessage(const JobStatus& s) const {
  v1::JobStatus out;
  out.set_job_id(s.id);
  out.set_state(stateOf(s.phase));
  out.set_frames_done(s.framesDone);
  out.set_frames_total(s.framesTotal);
  out.set_slabs_done(s.slabsDone);
  out.set_slabs_total(s.slabsTotal);
  out.set_error(!s.error.empty() ? s.error : s.waiting);
  if (auto it = jobs.find(s.id); it != jobs.end())
    for (const std::string& o : it->second.outputs) out.add_outputs(o);
  return out;
}

void MasterServer::Impl::replyStatus(const std::string& route, const std::string& job, uint64_t request) {
  WireMessage m;
  m.envelope.set_request_id(request);
  v1::JobStatusList* list = m.envelope.mutable_status();
  if (job.empty()) {
    for (const JobStatus& s : scheduler.jobs()) *list->add_jobs() = statusMessage(s);
  } else if (std::optional<JobStatus> s = scheduler.jobStatus(job)) {
    *list->add_jobs() = statusMessage(*s);
  } else {
    sendError(route, v1::ErrorReply::UNKNOWN_JOB, "job " + job + ": unknown", request);
    return;
  }
  send(route, std::move(m));
}

void MasterServer::Impl::replyWorkers(const std::string& route, uint64_t request) {
  WireMessage m;
  m.envelope.set_request_id(request);
  v1::WorkerList* list = m.envelope.mutable_workers();
  for (const WorkerStatus& w : scheduler.workers()) {
    v1::WorkerStatus* out = list->add_workers();
    if (auto h = helloOf.find(w.id); h != helloOf.end()) *out->mutable_hello() = h->second;
    out->mutable_hello()->set_worker_id(w.id);
    out->mutable_hello()->set_threads(w.threads);
    out->set_alive(w.alive);
    out->set_slabs_in_flight(w.slabsInFlight);
    out->set_milliseconds_since_heartbeat(uint64_t(std::max<int64_t>(w.millisecondsSinceHeard, 0)));
  }
  send(route, std::move(m));
}

void MasterServer::Impl::notifyWatchers(const std::string& job, const std::string& message) {
  auto it = jobs.find(job);
  if (it == jobs.end() || it->second.watchers.empty()) return;
  const std::optional<JobStatus> s = scheduler.jobStatus(job);
  for (const std::string& route : it->second.watchers) {
    WireMessage m;
    v1::ProgressEvent* p = m.envelope.mutable_progress();
    p->set_job_id(job);
    if (s) {
      p->set_slabs_done(s->slabsDone);
      p->set_slabs_total(s->slabsTotal);
    }
    p->set_message(message);
    send(route, std::move(m));
  }
}

// The job ended (done, failed, cancelled): its shaders clean up, its watchers get the final
// status (a `status` message whose job state is final ends a watch).
void MasterServer::Impl::finishJob(const std::string& job) {
  auto it = jobs.find(job);
  if (it == jobs.end() || it->second.finished) return;
  it->second.finished = true;
  // The job's share of the master's traffic and time (bench/farm reads this line).
  const WireCounters& c0 = it->second.atSubmit;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.submitted).count();
  char line[256];
  std::snprintf(line, sizeof line,
                "job %s traffic: wire %llu bytes, slab payload %llu bytes (x%.4f), results alone x%.4f; "
                "assembly %.3f s of %.3f s (%.2f%%)",
                job.c_str(), (unsigned long long)(counters.wire - c0.wire), (unsigned long long)(counters.payload - c0.payload),
                counters.payload > c0.payload ? double(counters.wire - c0.wire) / double(counters.payload - c0.payload) : 0.0,
                counters.payload > c0.payload ? double(counters.resultWire - c0.resultWire) / double(counters.payload - c0.payload) : 0.0,
                counters.assemblySeconds - c0.assemblySeconds, wall,
                wall > 0 ? 100.0 * (counters.assemblySeconds - c0.assemblySeconds) / wall : 0.0);
  log(line);
  if (Status st = it->second.assembler->finish(); !st.isOk()) log("job " + job + ": " + st.message());
  for (const std::string& route : it->second.watchers) replyStatus(route, job, 0);
  it->second.watchers.clear();
}

void MasterServer::Impl::processEvents() {
  for (Event& event : scheduler.takeEvents()) {
    if (auto* c = std::get_if<CancelSlab>(&event)) {
      auto route = routeOfWorker.find(c->worker);
      if (route == routeOfWorker.end()) continue;
      WireMessage m;
      v1::Cancel* cancel = m.envelope.mutable_cancel();
      cancel->set_job_id(c->slab.job);
      cancel->set_frame(c->slab.frame);
      cancel->set_slab_index(c->slab.slab);
      send(route->second, std::move(m));
    } else if (auto* f = std::get_if<FrameComplete>(&event)) {
      JobRecord& job = jobs.at(f->job);
      const auto t0 = std::chrono::steady_clock::now();
      Result<std::string> written = job.assembler->writeFrame(f->frame, {}, [this](const std::string& l) { log(l); });
      counters.assemblySeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (written.ok()) {
        job.outputs.push_back(written.value());
        log("job " + f->job + ": wrote " + written.value());
        (void)scheduler.frameWritten(f->job, f->frame);
        notifyWatchers(f->job, "wrote " + written.value());
      } else {
        log("job " + f->job + ": " + written.status().message());
        (void)scheduler.frameFailed(f->job, f->frame, written.status().message());
      }
    } else if (auto* d = std::get_if<JobDone>(&event)) {
      log("job " + d->job + " done");
      finishJob(d->job);
    } else if (auto* x = std::get_if<JobFailed>(&event)) {
      log("job " + x->job + " failed: " + x->error);
      finishJob(x->job);
    } else if (auto* k = std::get_if<JobCancelled>(&event)) {
      log("job " + k->job + " cancelled");
      finishJob(k->job);
    } else if (auto* w = std::get_if<WorkerDied>(&event)) {
      log("worker " + w->worker + " is silent: dead, " + std::to_string(w->requeued.size()) + " slabs re-queued");
    } else if (auto* r = std::get_if<SlabRequeued>(&event)) {
      log(describe(r->slab) + " re-queued: " + r->reason);
    }
  }
}

void MasterServer::Impl::sendAssignments() {
  for (const Assignment& a : scheduler.dispatch()) {
    auto route = routeOfWorker.find(a.worker);
    auto job = jobs.find(a.slab.job);
    if (route == routeOfWorker.end() || job == jobs.end()) continue;
    WireMessage m;
    v1::SlabAssignment* s = m.envelope.mutable_assignment();
    s->set_job_id(a.slab.job);
    s->set_frame(a.slab.frame);
    s->set_slab_index(a.slab.slab);
    s->set_y0(a.y0);
    s->set_y1(a.y1);
    s->set_attempt(a.attempt);
    *s->mutable_bundle() = job->second.bundle;
    *s->mutable_settings() = job->second.settings;
    s->set_output_name(fs::path(job->second.assembler->outputPath(a.slab.frame)).filename().string());
    send(route->second, std::move(m));
  }
}

void MasterServer::Impl::heartbeats() {
  const auto now = std::chrono::steady_clock::now();
  if (now - lastHeartbeat < options.heartbeat) return;
  lastHeartbeat = now;
  for (const WorkerStatus& w : scheduler.workers()) {
    if (!w.alive) continue;
    auto route = routeOfWorker.find(w.id);
    if (route == routeOfWorker.end()) continue;
    WireMessage m;
    m.envelope.mutable_heartbeat();
    send(route->second, std::move(m));
  }
}

MasterServer::MasterServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MasterServer::~MasterServer() = default;

Result<std::unique_ptr<MasterServer>> MasterServer::bind(MasterOptions options) {
  if (options.spool.empty()) return Status::invalidArgument("master: no spool folder");
  auto impl = std::make_unique<Impl>(std::move(options));
  Result<BundleStore> store = BundleStore::open(impl->options.spool, kMaxBundleBytes);
  if (!store.ok()) return store.status();
  impl->bundles = std::move(store).value();
  if (proto::WireStatus st = proto::configureSocket(impl->socket, impl->limits); !st.ok())
    return Status::ioError("master: " + st.error().message);
  std::string address = impl->options.bind;
  if (address.size() > 2 && address.compare(address.size() - 2, 2, ":0") == 0) address.replace(address.size() - 1, 1, "*");
  try {
    impl->socket.bind(address);
    impl->endpoint = impl->socket.get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    return Status::ioError("master: cannot bind " + impl->options.bind + ": " + e.what());
  }
  return std::unique_ptr<MasterServer>(new MasterServer(std::move(impl)));
}

std::string MasterServer::endpoint() const { return impl_->endpoint; }

Status MasterServer::run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  m.log("master listening on " + m.endpoint);
  while (!stop.load()) {
    zmq::pollitem_t items[] = {{m.socket.handle(), 0, ZMQ_POLLIN, 0}};
    try {
      zmq::poll(items, 1, std::chrono::milliseconds(100));
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      return Status::ioError(std::string("master: poll: ") + e.what());
    }
    for (int n = 0; n < 256; ++n) {  // drain what arrived, then tend the schedule
      std::optional<proto::Received> r = proto::recvFrom(m.socket, m.limits, zmq::recv_flags::dontwait);
      if (!r) break;
      if (r->socketError) return Status::ioError("master: " + r->message.error().message);
      if (!r->message.ok()) {
        m.log("dropped a message from " + proto::routingIdText(r->routingId) + ": " + r->message.error().message);
        continue;
      }
      m.counters.wire += messageBytes(r->message.value()) + r->routingId.size();
      m.handle(r->routingId, std::move(r->message).value());
    }
    m.scheduler.tick();
    // Events may lead to more events (a frame written ends its job): until none are left.
    for (int round = 0; round < 4; ++round) m.processEvents();
    m.sendAssignments();
    m.heartbeats();
  }
  return Status::ok();
}

}  // namespace slabfarm::master
