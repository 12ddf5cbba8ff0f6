// WorkerLoop: the slab it holds (worker_loop.h; docs/worker.md, "A slab"): the assignment
// (refused at once when a shader is missing or differs), the bundle from the cache or fetched
// in chunks, cancels, the render on the task thread and what its outcome sends.
#include "worker_loop.h"

#include <span>
#include <utility>

#include "duration_text.h"
#include "slab_render_task.h"
#include "slabfarm/relative_name.h"
#include "slabfarm/slab_result_wire.h"
#include "slabfarm/text.h"

namespace slabfarm::worker {

void WorkerLoop::onAssignment(const v1::SlabAssignment& a, Clock::time_point now) {
  const std::string name = slabName(a);
  if (slab_) {
    // The master assigns only against credits and this worker announced one slab at a time.
    log(name + ": refused: busy with " + slab_->name);
    sendResult(encodeSlabFailure(a, "worker " + o_.workerId + " is busy with " + slab_->name +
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
  if (slab_->assigned.manifest) return startFetch(now);  // complete at once when all is cached
  if (cache_->has(slab_->assigned.bundle)) {
    slab_->phase = HeldSlab::Phase::kReady;
    return;
  }
  startFetch(now);
}

void WorkerLoop::startFetch(Clock::time_point now) {
  if (slab_->assigned.manifest) {
    const Sha256& manifest = *slab_->assigned.manifest;
    // One worker of a shared cache fetches a scene; another given it meanwhile waits for it
    // (pumpFetch tries again) rather than fetching the same blobs a second time.
    slab_->fetchLock = blobs_->tryFetchLock(manifest);
    slab_->phase = HeldSlab::Phase::kFetching;
    if (!slab_->fetchLock) {
      if (!slab_->waitingForFetch) log("manifest " + shortHex(manifest) + "..: another worker on this cache fetches it: waiting");
      slab_->waitingForFetch = true;
      return;
    }
    slab_->waitingForFetch = false;
    Result<SceneFetch> fetch = SceneFetch::start(manifest, slab_->assigned.manifestSize, *blobs_);
    if (!fetch.ok()) return failSlab(fetch.status().message(), false);
    slab_->sceneFetch.emplace(std::move(fetch).value());
    if (slab_->sceneFetch->complete()) return finishSceneFetch(now);
    log("manifest " + shortHex(*slab_->assigned.manifest) + "..: fetching the blobs this worker lacks");
    return pumpFetch(now);
  }
  Result<BundleFetch> fetch = BundleFetch::start(slab_->assigned.bundle, slab_->assigned.bundleSize);
  if (!fetch.ok()) return failSlab(fetch.status().message(), false);
  slab_->fetch.emplace(std::move(fetch).value());
  slab_->phase = HeldSlab::Phase::kFetching;
  log("bundle " + shortHex(slab_->assigned.bundle) + "..: fetching " + std::to_string(slab_->assigned.bundleSize) +
      " bytes");
  pumpFetch(now);
}

// The chunk requests the fetch's window allows now (new ones, and re-asks of silent ones).
void WorkerLoop::pumpFetch(Clock::time_point now) {
  if (slab_ && slab_->waitingForFetch && socket_) return startFetch(now);
  if (slab_ && slab_->sceneFetch && socket_) return pumpSceneFetch(now);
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

void WorkerLoop::onChunk(proto::WireMessage&& m, Clock::time_point now) {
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
  slab_->phase = HeldSlab::Phase::kReady;
}

void WorkerLoop::pumpSceneFetch(Clock::time_point now) {
  Result<std::vector<BlobRequest>> requests = slab_->sceneFetch->requests(now, o_.deadAfter);
  if (!requests.ok()) return failSlab(requests.status().message(), false);
  for (const BlobRequest& r : requests.value()) {
    proto::WireMessage m;
    m.envelope.set_request_id(++nextRequestId_);
    v1::BlobChunkRequest* b = m.envelope.mutable_blob_request();
    b->set_sha256(std::string(r.hash.begin(), r.hash.end()));
    b->set_offset(r.chunk.offset);
    b->set_length(r.chunk.length);
    slab_->requestIds.insert(nextRequestId_);
    sendMessage(std::move(m), "blob request");
  }
}

void WorkerLoop::onBlobChunk(proto::WireMessage&& m, Clock::time_point now) {
  const v1::BlobChunk& c = m.envelope.blob_chunk();
  const std::optional<Sha256> hash = sha256FromBytes(c.sha256());
  if (!slab_ || !slab_->sceneFetch || !hash) {
    log("master " + o_.master + ": dropped a blob chunk this worker is not fetching");
    return;
  }
  const zmq::message_t& frame = m.payload.at(0);  // decode() checked the layout: one frame
  Result<bool> accepted = slab_->sceneFetch->accept(
      *hash, c.offset(), c.total_size(), std::span<const uint8_t>(static_cast<const uint8_t*>(frame.data()), frame.size()));
  if (!accepted.ok()) return failSlab(accepted.status().message(), false);
  if (!accepted.value()) {
    log("blob " + shortHex(*hash) + "..: dropped a chunk at offset " + std::to_string(c.offset()) +
        " not asked for (or answered twice)");
    return;
  }
  if (!slab_->sceneFetch->complete()) return pumpFetch(now);
  log("manifest " + shortHex(slab_->sceneFetch->manifestHash()) + "..: fetched " +
      std::to_string(slab_->sceneFetch->bytesFetched()) + " bytes in " + secondsText(now - slab_->started));
  finishSceneFetch(now);
}

void WorkerLoop::finishSceneFetch(Clock::time_point) {
  slab_->manifest = slab_->sceneFetch->manifest();
  slab_->blobs = slab_->sceneFetch->take();
  slab_->sceneFetch.reset();
  if (slab_->blobs.empty()) slab_->fetchLock.reset();  // nothing to put: all was cached
  slab_->requestIds.clear();
  slab_->phase = HeldSlab::Phase::kReady;
}

void WorkerLoop::onCancel(const v1::Cancel& c) {
  if (c.whole_job()) jobsToFinish_.insert(c.job_id());  // its renderer and shaders go too
  if (!slab_ || slab_->assignment.job_id() != c.job_id()) return;
  if (!c.whole_job() && (slab_->assignment.frame() != c.frame() || slab_->assignment.slab_index() != c.slab_index()))
    return;
  slab_->cancelled->store(true);
  log(slab_->name + ": cancelled by the master");
  if (slab_->phase == HeldSlab::Phase::kRendering) return;  // the render thread ends it (no result)
  slab_.reset();
  sendWorkRequest();
}

void WorkerLoop::onError(const v1::Envelope& e) {
  const v1::ErrorReply& r = e.error();
  const std::string text = quotedName(firstLine(r.message()));
  if (slab_ && slab_->fetch && slab_->requestIds.count(e.request_id()) != 0)
    return failSlab("bundle " + shortHex(slab_->fetch->hash()) + "..: the master refused a chunk request: " + text, false);
  if (slab_ && slab_->sceneFetch && slab_->requestIds.count(e.request_id()) != 0)
    return failSlab("manifest " + shortHex(slab_->sceneFetch->manifestHash()) + "..: the master refused a blob request: " + text, false);
  log("master " + o_.master + ": error " + v1::ErrorReply::Code_Name(r.code()) + ": " + text);
}

void WorkerLoop::startRender() {
  slab_->phase = HeldSlab::Phase::kRendering;
  SlabRenderInput in{slab_->assignment, slab_->assigned,       slab_->name,
                     std::move(slab_->bundleBytes), slab_->manifest, std::move(slab_->blobs),
                     nullptr, o_.stagingDir, slab_->cancelled};
  if (slab_->fetchLock) in.fetchLock = std::make_shared<FetchLock>(std::move(*slab_->fetchLock));
  slab_->fetchLock.reset();
  task_.start([cache = cache_.get(), blobs = blobs_.get(), runner = runner_.get(), sandbox = sandbox_.get(),
               in = std::move(in)]() mutable {
    return renderSlabTask(*cache, *blobs, *runner, sandbox, std::move(in));
  });
}

// The task thread: a finished task's outcome handled, then the next task — jobs to finish
// first (their Cleanup), else the held slab once its bundle is there.
void WorkerLoop::pumpTasks() {
  if (task_.done()) finishTask(task_.join());
  if (task_.busy()) return;
  if (!jobsToFinish_.empty()) {
    std::set<std::string> jobs = std::move(jobsToFinish_);
    jobsToFinish_.clear();
    task_.start([runner = runner_.get(), sandbox = sandbox_.get(), jobs]() -> TaskOutcome {
      TaskOutcome out;
      for (const std::string& job : jobs)
        if (Status s = sandbox ? sandbox->finishJob(job) : runner->finishJob(job); !s.isOk()) out.log.push_back(s.message());
      return out;
    });
    return;
  }
  if (slab_ && slab_->phase == HeldSlab::Phase::kReady) startRender();
}

void WorkerLoop::finishTask(TaskOutcome out) {
  for (const std::string& line : out.log) log(line);
  if (!out.slab || !slab_) return;
  if (slab_->cancelled->load()) {
    log(slab_->name + ": cancelled, no result sent");
  } else if (out.refetch && !slab_->refetched) {
    slab_->refetched = true;
    startFetch(Clock::now());
    return;
  } else if (out.message) {
    sendResult(std::move(*out.message));
  } else if (out.refetch) {
    sendResult(encodeSlabFailure(slab_->assignment, "the cached bundle is damaged", false));
  }
  slab_.reset();
  if (socket_) sendWorkRequest();  // else the hello on reconnecting is followed by one
}

}  // namespace slabfarm::worker
