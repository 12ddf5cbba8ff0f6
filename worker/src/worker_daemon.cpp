// The worker's socket loop (worker_daemon.h, docs/worker.md "The socket loop").
#include "worker_daemon.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <memory>
#include <optional>
#include <set>
#include <span>
#include <thread>
#include <utility>

#include "bundle_cache.h"
#include "bundle_fetch.h"
#include "slab_assignment.h"
#include "slab_result_message.h"
#include "slab_runner.h"
#include "slabfarm/proto/payload_layout.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/relative_name.h"
#include "slabfarm/render_settings.h"

#ifndef SLABFARM_VERSION
#define SLABFARM_VERSION "unknown"
#endif

namespace slabfarm::worker {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// The longest the loop sleeps in one poll: the latency of noticing that the render thread is
// done, that `stop` was set, or that a heartbeat is due.
constexpr milliseconds kPollSlice{20};
// Messages read per wake-up before the loop looks at its timers again (a flood of garbage must
// not starve the heartbeats).
constexpr int kMaxMessagesPerWake = 64;

std::string hostName() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0 || name[0] == '\0') return "localhost";
  return name;
}

uint64_t physicalMemory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), pageSize = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && pageSize > 0 ? uint64_t(pages) * uint64_t(pageSize) : 0;
}

std::string msText(milliseconds d) { return std::to_string(d.count()) + " ms"; }

std::string secondsText(Clock::duration d) {
  const double s = std::chrono::duration<double>(d).count();
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", s);
  return text;
}

// Checks the options and fills in the defaults (worker id, thread count).
Status resolveOptions(WorkerDaemonOptions& o) {
  if (o.master.empty()) return Status::invalidArgument("worker: no master endpoint");
  if (o.cacheDir.empty()) return Status::invalidArgument("worker: no bundle cache folder");
  if (o.stagingDir.empty()) return Status::invalidArgument("worker: no staging folder");
  if (o.workerId.empty()) o.workerId = hostName() + "-" + std::to_string(::getpid());
  // A ZeroMQ routing id is 1..255 bytes and may not start with a zero byte; it is also shown
  // in the master's logs and `slabfarm workers`, so control bytes are refused.
  if (o.workerId.size() > 255)
    return Status::invalidArgument("worker id " + quotedName(o.workerId) + ": longer than 255 bytes");
  for (unsigned char c : o.workerId)
    if (c < 0x20 || c == 0x7f)
      return Status::invalidArgument("worker id " + quotedName(o.workerId) + ": control characters");
  if (o.threads > kMaxRenderThreads)
    return Status::invalidArgument("worker: threads " + std::to_string(o.threads) + ": must be 0.." +
                                   std::to_string(kMaxRenderThreads));
  if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
  if (o.heartbeat.count() <= 0) return Status::invalidArgument("worker: heartbeat " + msText(o.heartbeat) + ": must be > 0");
  if (o.deadAfter <= o.heartbeat)
    return Status::invalidArgument("worker: dead after " + msText(o.deadAfter) + ": must be longer than the heartbeat " +
                                   msText(o.heartbeat));
  if (o.backoffMin.count() <= 0 || o.backoffMax < o.backoffMin)
    return Status::invalidArgument("worker: back-off " + msText(o.backoffMin) + " to " + msText(o.backoffMax) +
                                   ": must satisfy 0 < min <= max");
  return Status::ok();
}

// What a background task hands back to the loop.
struct TaskOutcome {
  bool slab = false;                          // a slab task (else: finishing jobs)
  std::optional<proto::WireMessage> message;  // the result to send; none when cancelled
  bool refetch = false;                       // the cached bundle was damaged (and removed)
  std::vector<std::string> log;
};

// One background task at a time (bundle put + render, or jobs' Cleanup), off the loop's thread
// so that heartbeats and cancels keep flowing. The loop starts it and polls done().
class TaskThread {
 public:
  ~TaskThread() { (void)join(); }
  bool busy() const { return thread_.joinable(); }
  bool done() const { return busy() && done_.load(std::memory_order_acquire); }
  void start(std::function<TaskOutcome()> work) {
    done_.store(false, std::memory_order_relaxed);
    thread_ = std::thread([this, work = std::move(work)] {
      outcome_ = work();
      done_.store(true, std::memory_order_release);
    });
  }
  TaskOutcome join() {
    if (thread_.joinable()) thread_.join();
    return std::move(outcome_);
  }

 private:
  std::thread thread_;
  std::atomic<bool> done_{false};
  TaskOutcome outcome_;
};

// The slab this worker holds (one at a time: max_slabs_in_flight 1).
struct Slab {
  enum class Phase { kFetching, kReady, kRendering };
  v1::SlabAssignment assignment;
  AssignedSlab assigned;
  std::string name;  // "job j1 frame 0 slab 3 (rows 48-64)", for log lines
  Phase phase = Phase::kReady;
  std::optional<BundleFetch> fetch;
  std::set<uint64_t> requestIds;      // its bundle requests: an error answering one ends the fetch
  std::vector<uint8_t> bundleBytes;   // fetched, for the render thread to put into the cache
  bool refetched = false;
  Clock::time_point started;
  std::shared_ptr<std::atomic<bool>> cancelled = std::make_shared<std::atomic<bool>>(false);
};

class Daemon {
 public:
  Daemon(WorkerDaemonOptions options, std::unique_ptr<BundleCache> cache, std::unique_ptr<SlabRunner> runner,
         const std::atomic<bool>& stop)
      : o_(std::move(options)), cache_(std::move(cache)), runner_(std::move(runner)), stop_(stop),
        backoff_(o_.backoffMin) {}

  Status run();

 private:
  std::string isa_;  // Embree's kernels on this CPU, found at the first hello
  void log(const std::string& line) {
    if (o_.log) o_.log(line);
  }
  Status connect(Clock::time_point now);
  void disconnect(Clock::time_point now, const std::string& why);
  void poll(milliseconds timeout);
  bool sendMessage(proto::WireMessage&& m, const std::string& what);
  void sendHello();
  void sendWorkRequest();
  void sendHeartbeat();
  void handle(proto::WireMessage&& m, Clock::time_point now);
  void onAssignment(const v1::SlabAssignment& a, Clock::time_point now);
  void onChunk(proto::WireMessage&& m, Clock::time_point now);
  void onCancel(const v1::Cancel& c);
  void onError(const v1::Envelope& e);
  void startFetch(Clock::time_point now);
  void pumpFetch(Clock::time_point now);
  void pumpTasks();
  void startRender();
  void failSlab(const std::string& error, bool refused);
  void sendResult(proto::WireMessage&& m);

  WorkerDaemonOptions o_;
  std::unique_ptr<BundleCache> cache_;
  std::unique_ptr<SlabRunner> runner_;
  const std::atomic<bool>& stop_;

  zmq::context_t context_{1};
  std::optional<zmq::socket_t> socket_;
  Clock::time_point lastHeard_, lastHeartbeat_, nextConnect_;
  milliseconds backoff_;
  uint64_t nextRequestId_ = 0;

  std::optional<Slab> slab_;
  std::optional<proto::WireMessage> heldResult_;  // finished while disconnected
  std::set<std::string> jobsToFinish_;             // cancelled whole: their renderers go
  TaskThread task_;
};

Status Daemon::connect(Clock::time_point now) {
  try {
    zmq::socket_t s(context_, zmq::socket_type::dealer);
    if (proto::WireStatus st = proto::configureSocket(s); !st.ok()) return Status::ioError("worker: " + st.error().message);
    // The master's ROUTER (ROUTER_HANDOVER) hands a reconnect under the same id over to the new
    // connection instead of ignoring it.
    s.set(zmq::sockopt::routing_id, o_.workerId);
    s.connect(o_.master);
    socket_.emplace(std::move(s));
  } catch (const zmq::error_t& e) {
    return Status::invalidArgument("worker: master " + o_.master + ": " + e.what());
  }
  lastHeard_ = now;  // the master gets deadAfter to answer the hello
  lastHeartbeat_ = now;
  log("connecting to " + o_.master + " as " + o_.workerId);
  sendHello();
  if (heldResult_) {
    proto::WireMessage m = std::move(*heldResult_);
    heldResult_.reset();
    sendResult(std::move(m));
  }
  if (!slab_) sendWorkRequest();
  return Status::ok();
}

void Daemon::disconnect(Clock::time_point now, const std::string& why) {
  socket_.reset();  // ZMQ_LINGER 0: whatever was queued for the dead master goes with it
  nextConnect_ = now + backoff_;
  log("master " + o_.master + " " + why + ": reconnecting in " + msText(backoff_));
  backoff_ = std::min(backoff_ * 2, o_.backoffMax);
  // The master forgets this worker's slabs when it says hello again; a bundle being fetched is
  // abandoned with them. A slab already rendering finishes: its result is sent on the new
  // connection and counts if the slab has no result yet (docs/master.md, "Results").
  if (slab_ && slab_->phase != Slab::Phase::kRendering) {
    log(slab_->name + ": abandoned (the master re-queues it)");
    slab_.reset();
  }
}

bool Daemon::sendMessage(proto::WireMessage&& m, const std::string& what) {
  if (!socket_) return false;
  proto::WireStatus st = proto::send(*socket_, std::move(m));
  if (!st.ok()) log("send " + what + ": " + st.error().message);
  return st.ok();
}

void Daemon::sendHello() {
  proto::WireMessage m;
  v1::WorkerHello* h = m.envelope.mutable_hello();
  h->set_worker_id(o_.workerId);
  h->set_hostname(hostName());
  h->set_threads(o_.threads);
  h->set_memory_bytes(physicalMemory());
  if (isa_.empty())
    if (Result<std::string> isa = rayTracingIsa(o_.threads); isa.ok()) isa_ = isa.value();
  h->set_isa(isa_);
  h->set_build_id(std::string("slabfarm ") + SLABFARM_VERSION);
  for (const ShaderIdentity& s : runner_->shaders()) {
    v1::ShaderIdentity* id = h->add_shaders();
    id->set_name(s.name);
    id->set_sha256(std::string(s.sha256.begin(), s.sha256.end()));
  }
  h->set_max_slabs_in_flight(1);
  sendMessage(std::move(m), "hello");
}

void Daemon::sendWorkRequest() {
  proto::WireMessage m;
  m.envelope.mutable_work_request()->set_credits(1);
  sendMessage(std::move(m), "work request");
}

void Daemon::sendHeartbeat() {
  proto::WireMessage m;
  v1::Heartbeat* h = m.envelope.mutable_heartbeat();
  h->set_worker_id(o_.workerId);
  if (slab_) {
    v1::Heartbeat::SlabProgress* p = h->add_slabs();
    p->set_job_id(slab_->assignment.job_id());
    p->set_frame(slab_->assignment.frame());
    p->set_slab_index(slab_->assignment.slab_index());
    // Core's renderSlab reports no progress of its own, so the fraction stays 0 until the
    // result: the entry tells the master which slab is still being worked on.
    p->set_fraction(0.0f);
  }
  sendMessage(std::move(m), "heartbeat");
}

void Daemon::sendResult(proto::WireMessage&& m) {
  if (!socket_) {
    heldResult_ = std::move(m);
    return;
  }
  const v1::SlabResultHeader header = m.envelope.result();  // small: no payload
  if (sendMessage(std::move(m), "result")) return;
  // The master must hear of the slab or it waits for it: a failure is small enough to go.
  v1::SlabAssignment a;
  a.set_job_id(header.job_id());
  a.set_frame(header.frame());
  a.set_slab_index(header.slab_index());
  a.set_y0(header.y0());
  a.set_y1(header.y1());
  a.set_attempt(header.attempt());
  sendMessage(slabFailureMessage(a, "worker " + o_.workerId + ": the result could not be sent", false), "result");
}

void Daemon::failSlab(const std::string& error, bool refused) {
  log(slab_->name + (refused ? ": refused: " : ": failed: ") + firstLine(error));
  sendResult(slabFailureMessage(slab_->assignment, error, refused));
  slab_.reset();
  sendWorkRequest();
}

void Daemon::handle(proto::WireMessage&& m, Clock::time_point now) {
  const v1::Envelope& e = m.envelope;
  switch (e.body_case()) {
    case v1::Envelope::kHeartbeat: return;  // hearing it was the point
    case v1::Envelope::kAssignment: onAssignment(e.assignment(), now); return;
    case v1::Envelope::kBundleChunk: onChunk(std::move(m), now); return;
    case v1::Envelope::kCancel: onCancel(e.cancel()); return;
    case v1::Envelope::kError: onError(e); return;
    default:
      log("master " + o_.master + ": dropped a " + proto::bodyName(e) + " message: not one a worker takes");
      return;
  }
}

void Daemon::onAssignment(const v1::SlabAssignment& a, Clock::time_point now) {
  const std::string name = "job " + a.job_id() + " frame " + std::to_string(a.frame()) + " slab " +
                           std::to_string(a.slab_index()) + " (rows " + std::to_string(a.y0()) + "-" +
                           std::to_string(a.y1()) + ")";
  if (slab_) {
    // The master assigns only against credits and this worker announced one slab at a time.
    log(name + ": refused: busy with " + slab_->name);
    sendResult(slabFailureMessage(a, "worker " + o_.workerId + " is busy with " + slab_->name +
                                         " (it takes one slab at a time)", false));
    return;
  }
  slab_.emplace();
  slab_->assignment = a;
  slab_->name = name;
  slab_->started = now;
  Result<AssignedSlab> assigned = readAssignment(a);
  if (!assigned.ok()) return failSlab(assigned.status().message(), false);
  slab_->assigned = std::move(assigned).value();
  // A shader this worker lacks, or has in another version, is a refusal of the whole job: the
  // master gives it to this worker never again (and fails it if no worker can take it).
  if (Status s = checkShaders(slab_->assigned.task.requiredShaders, runner_->shaders()); !s.isOk())
    return failSlab(s.message(), true);
  log(name + ": assigned (attempt " + std::to_string(a.attempt()) + ")");
  if (cache_->has(slab_->assigned.bundle)) {
    slab_->phase = Slab::Phase::kReady;
    return;
  }
  startFetch(now);
}

void Daemon::startFetch(Clock::time_point now) {
  Result<BundleFetch> fetch = BundleFetch::start(slab_->assigned.bundle, slab_->assigned.bundleSize);
  if (!fetch.ok()) return failSlab(fetch.status().message(), false);
  slab_->fetch.emplace(std::move(fetch).value());
  slab_->phase = Slab::Phase::kFetching;
  log("bundle " + shortHex(slab_->assigned.bundle) + "..: fetching " + std::to_string(slab_->assigned.bundleSize) +
      " bytes");
  pumpFetch(now);
}

void Daemon::pumpFetch(Clock::time_point now) {
  if (!slab_ || !slab_->fetch || !socket_) return;
  Result<std::vector<ChunkRequest>> requests = slab_->fetch->requests(now, o_.deadAfter);
  if (!requests.ok()) return failSlab(requests.status().message(), false);
  const Sha256& hash = slab_->fetch->hash();
  for (const ChunkRequest& r : requests.value()) {
    proto::WireMessage m;
    m.envelope.set_request_id(++nextRequestId_);
    v1::BundleChunkRequest* b = m.envelope.mutable_bundle_request();
    b->set_sha256(std::string(hash.begin(), hash.end()));
    b->set_offset(r.offset);
    b->set_length(r.length);
    slab_->requestIds.insert(nextRequestId_);
    sendMessage(std::move(m), "bundle request");
  }
}

void Daemon::onChunk(proto::WireMessage&& m, Clock::time_point now) {
  const v1::BundleChunk& c = m.envelope.bundle_chunk();
  const std::optional<Sha256> hash = sha256FromBytes(c.sha256());
  if (!slab_ || !slab_->fetch || !hash || *hash != slab_->fetch->hash()) {
    log("master " + o_.master + ": dropped a bundle chunk this worker is not fetching");
    return;
  }
  const zmq::message_t& frame = m.payload.at(0);  // decode() checked the layout: one frame
  Result<bool> accepted = slab_->fetch->accept(
      c.offset(), c.total_size(), std::span<const uint8_t>(static_cast<const uint8_t*>(frame.data()), frame.size()));
  if (!accepted.ok()) return failSlab(accepted.status().message(), false);
  if (!accepted.value()) {
    log("bundle " + shortHex(*hash) + "..: dropped a chunk at offset " + std::to_string(c.offset()) +
        " not asked for (or answered twice)");
    return;
  }
  if (!slab_->fetch->complete()) return pumpFetch(now);
  log("bundle " + shortHex(*hash) + "..: fetched in " + secondsText(now - slab_->started));
  slab_->bundleBytes = slab_->fetch->take();
  slab_->fetch.reset();
  slab_->requestIds.clear();
  slab_->phase = Slab::Phase::kReady;
}

void Daemon::onCancel(const v1::Cancel& c) {
  if (c.whole_job()) jobsToFinish_.insert(c.job_id());  // its renderer and shaders go too
  if (!slab_ || slab_->assignment.job_id() != c.job_id()) return;
  if (!c.whole_job() && (slab_->assignment.frame() != c.frame() || slab_->assignment.slab_index() != c.slab_index()))
    return;
  slab_->cancelled->store(true);
  log(slab_->name + ": cancelled by the master");
  if (slab_->phase == Slab::Phase::kRendering) return;  // the render thread ends it (no result)
  slab_.reset();
  sendWorkRequest();
}

void Daemon::onError(const v1::Envelope& e) {
  const v1::ErrorReply& r = e.error();
  const std::string text = quotedName(firstLine(r.message()));
  if (slab_ && slab_->fetch && slab_->requestIds.count(e.request_id()) != 0)
    return failSlab("bundle " + shortHex(slab_->fetch->hash()) + "..: the master refused a chunk request: " + text, false);
  log("master " + o_.master + ": error " + v1::ErrorReply::Code_Name(r.code()) + ": " + text);
}

void Daemon::startRender() {
  slab_->phase = Slab::Phase::kRendering;
  BundleCache* cache = cache_.get();
  SlabRunner* runner = runner_.get();
  const fs::path staging = o_.stagingDir;
  const v1::SlabAssignment assignment = slab_->assignment;
  const AssignedSlab assigned = slab_->assigned;
  const std::string name = slab_->name;
  std::shared_ptr<std::atomic<bool>> cancelled = slab_->cancelled;
  task_.start([cache, runner, staging, assignment, assigned, name, cancelled,
               bytes = std::move(slab_->bundleBytes)]() -> TaskOutcome {
    TaskOutcome out;
    out.slab = true;
    try {
      if (!bytes.empty()) {
        if (Status s = cache->put(assigned.bundle, bytes); !s.isOk()) {
          out.message = slabFailureMessage(assignment, s.message(), false);
          return out;
        }
      }
      Result<fs::path> scene = cache->scenePath(assigned.bundle);
      if (!scene.ok()) {
        // A damaged cached copy was removed: fetch it again rather than fail the slab.
        if (scene.status().code() == StatusCode::kCorrupt && bytes.empty()) out.refetch = true;
        else out.message = slabFailureMessage(assignment, scene.status().message(), false);
        out.log.push_back(name + ": " + scene.status().message());
        return out;
      }
      SlabTask task = assigned.task;
      task.scenePath = scene.value();
      task.stagingRoot = staging;
      const Clock::time_point t0 = Clock::now();
      Result<SlabOutput> output = runner->run(task, [cancelled] { return cancelled->load(); });
      if (!output.ok()) {
        if (output.status().code() != StatusCode::kCancelled)
          out.message = slabFailureMessage(assignment, output.status().message(), false);
        out.log.push_back(name + ": " + firstLine(output.status().message()));
        return out;
      }
      for (const std::string& w : output.value().warnings) out.log.push_back(name + ": warning: " + firstLine(w));
      out.log.push_back(name + ": rendered in " + secondsText(Clock::now() - t0));
      out.message = slabResultMessage(assignment, std::move(output).value());
    } catch (const std::exception& e) {
      // Core does not throw; memory can still run out (a bundle or a slab too large).
      out.message = slabFailureMessage(assignment, std::string("worker: ") + e.what(), false);
      out.log.push_back(name + ": " + e.what());
    }
    return out;
  });
}

void Daemon::pumpTasks() {
  if (task_.done()) {
    TaskOutcome out = task_.join();
    for (const std::string& line : out.log) log(line);
    if (out.slab && slab_) {
      if (slab_->cancelled->load()) {
        log(slab_->name + ": cancelled, no result sent");
        slab_.reset();
        if (socket_) sendWorkRequest();
      } else if (out.refetch && !slab_->refetched) {
        slab_->refetched = true;
        startFetch(Clock::now());
      } else {
        if (out.message) sendResult(std::move(*out.message));
        else if (out.refetch) sendResult(slabFailureMessage(slab_->assignment, "the cached bundle is damaged", false));
        slab_.reset();
        if (socket_) sendWorkRequest();  // else the hello on reconnecting is followed by one
      }
    }
  }
  if (task_.busy()) return;
  if (!jobsToFinish_.empty()) {
    std::set<std::string> jobs = std::move(jobsToFinish_);
    jobsToFinish_.clear();
    SlabRunner* runner = runner_.get();
    task_.start([runner, jobs]() -> TaskOutcome {
      TaskOutcome out;
      for (const std::string& job : jobs) {
        if (Status s = runner->finishJob(job); !s.isOk()) out.log.push_back(s.message());
      }
      return out;
    });
    return;
  }
  if (slab_ && slab_->phase == Slab::Phase::kReady) startRender();
}

void Daemon::poll(milliseconds timeout) {
  if (!socket_) {
    std::this_thread::sleep_for(timeout);
    return;
  }
  zmq::pollitem_t item{socket_->handle(), 0, ZMQ_POLLIN, 0};
  try {
    zmq::poll(&item, 1, timeout);
  } catch (const zmq::error_t& e) {
    if (e.num() != EINTR) log("worker: poll: " + std::string(e.what()));
    return;
  }
  if ((item.revents & ZMQ_POLLIN) == 0) return;
  for (int i = 0; i < kMaxMessagesPerWake && socket_; ++i) {
    std::optional<proto::Received> r = proto::recvFrom(*socket_, {}, zmq::recv_flags::dontwait);
    if (!r) return;
    const Clock::time_point now = Clock::now();
    if (r->socketError) {
      disconnect(now, "socket: " + r->message.error().message);
      return;
    }
    if (!r->message.ok()) {
      // Not counted as hearing from the master: a peer that does not speak the protocol (or
      // this version of it) is no master to stay connected to.
      log("master " + o_.master + ": dropped a message: " + r->message.error().message);
      continue;
    }
    lastHeard_ = now;
    backoff_ = o_.backoffMin;
    handle(std::move(r->message).value(), now);
  }
}

Status Daemon::run() {
  if (Status s = connect(Clock::now()); !s.isOk()) return s;
  while (!stop_.load()) {
    Clock::time_point now = Clock::now();
    if (!socket_ && now >= nextConnect_) {
      if (Status s = connect(now); !s.isOk()) {
        log(s.message());
        nextConnect_ = now + backoff_;
        backoff_ = std::min(backoff_ * 2, o_.backoffMax);
      }
    }
    poll(kPollSlice);
    pumpTasks();
    now = Clock::now();
    if (!socket_) continue;
    pumpFetch(now);
    if (now - lastHeartbeat_ >= o_.heartbeat) {
      lastHeartbeat_ = now;
      sendHeartbeat();
    }
    if (now - lastHeard_ > o_.deadAfter) disconnect(now, "silent for " + msText(o_.deadAfter));
  }
  if (slab_) slab_->cancelled->store(true);
  (void)task_.join();  // a slab in progress ends first: core's renderSlab is not interruptible
  log("worker " + o_.workerId + ": stopped");
  return Status::ok();
}

}  // namespace

Status runWorkerDaemon(const WorkerDaemonOptions& options, const std::atomic<bool>& stop) {
  WorkerDaemonOptions o = options;
  if (Status s = resolveOptions(o); !s.isOk()) return s;
  Result<std::unique_ptr<BundleCache>> cache = BundleCache::open(o.cacheDir);
  if (!cache.ok()) return cache.status().withContext("worker: bundle cache");
  SlabRunnerOptions runnerOptions;
  runnerOptions.shaderDirectories = o.shaderPath;
  runnerOptions.threads = o.threads;
  Result<std::unique_ptr<SlabRunner>> runner = SlabRunner::create(runnerOptions);
  if (!runner.ok()) return runner.status().withContext("worker: shaders");
  Daemon daemon(std::move(o), std::move(cache).value(), std::move(runner).value(), stop);
  return daemon.run();
}

}  // namespace slabfarm::worker
