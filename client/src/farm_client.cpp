// FarmClient: requests to the master over a DEALER (farm_client.h, docs/farm.md).
#include "farm_client.h"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <optional>
#include <utility>

#include <zmq.hpp>

#include "resend_schedule.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/curve_keys.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status_json.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::client {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::string secondsText(milliseconds ms) {
  char buf[32];
  if (ms.count() % 1000 == 0)
    std::snprintf(buf, sizeof buf, "%lld s", static_cast<long long>(ms.count() / 1000));
  else
    std::snprintf(buf, sizeof buf, "%.1f s", double(ms.count()) / 1000.0);
  return buf;
}

JobState stateOf(v1::JobStatus::State s) {
  switch (s) {
    case v1::JobStatus::QUEUED: return JobState::kQueued;
    case v1::JobStatus::RUNNING: return JobState::kRunning;
    case v1::JobStatus::DONE: return JobState::kDone;
    case v1::JobStatus::FAILED: return JobState::kFailed;
    case v1::JobStatus::CANCELLED: return JobState::kCancelled;
    default: return JobState::kUnknown;
  }
}

FarmJobStatus jobStatusOf(const v1::JobStatus& m) {
  FarmJobStatus s;
  s.jobId = m.job_id();
  s.state = stateOf(m.state());
  s.framesDone = m.frames_done();
  s.framesTotal = m.frames_total();
  s.slabsDone = m.slabs_done();
  s.slabsTotal = m.slabs_total();
  s.error = m.error();
  s.outputs.assign(m.outputs().begin(), m.outputs().end());
  s.owner = m.owner();
  s.json = jobJson(m).dump();
  return s;
}

FarmWorkerStatus workerStatusOf(const v1::WorkerStatus& m) {
  FarmWorkerStatus w;
  const v1::WorkerHello& h = m.hello();
  w.workerId = h.worker_id();
  w.hostname = h.hostname();
  w.threads = h.threads();
  w.memoryBytes = h.memory_bytes();
  w.isa = h.isa();
  w.buildId = h.build_id();
  w.version = h.version();
  w.gitCommit = h.git_commit();
  for (const v1::ShaderIdentity& s : h.shaders()) {
    const std::optional<Sha256> hash = sha256FromBytes(s.sha256());
    w.shaders.push_back(FarmShader{s.name(), hash ? toHex(*hash) : std::string()});
  }
  w.maxSlabsInFlight = h.max_slabs_in_flight();
  w.alive = m.alive();
  w.slabsInFlight = m.slabs_in_flight();
  w.millisecondsSinceHeartbeat = m.milliseconds_since_heartbeat();
  w.slabs.assign(m.slabs().begin(), m.slabs().end());
  w.json = workerJson(m).dump();
  return w;
}

std::string bytesOf(const Sha256& h) { return std::string(reinterpret_cast<const char*>(h.data()), h.size()); }

// A scene file's bytes, checked against its manifest entry: a file changed since the manifest
// was made is an error here rather than a refusal by the master.
Result<std::vector<uint8_t>> readBlob(const std::filesystem::path& path, const ManifestFile& entry) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::ioError(path.string() + ": cannot open");
  std::vector<uint8_t> bytes(entry.size);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size()));
  const bool whole = uint64_t(in.gcount()) == entry.size && in.peek() == std::char_traits<char>::eof();
  if (!whole || sha256Of(bytes) != entry.sha256)
    return Status::ioError(path.string() + ": changed while it was submitted; submit again");
  return bytes;
}

bool sameStatus(const FarmJobStatus& a, const FarmJobStatus& b) {
  return a.state == b.state && a.framesDone == b.framesDone && a.framesTotal == b.framesTotal &&
         a.slabsDone == b.slabsDone && a.slabsTotal == b.slabsTotal && a.error == b.error &&
         a.outputs == b.outputs;
}

}  // namespace

struct FarmClient::Impl {
  std::string endpoint;
  milliseconds timeout;
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::dealer};
  proto::WireLimits limits;
  uint64_t nextRequestId = 1;
  bool keyed = false;  // over CURVE: silence may be a refused key (ZAP gives the client no reply)

  Status fail(const std::string& message) const {
    return Status::ioError("master " + endpoint + ": " + message);
  }
  Status noAnswer(milliseconds waited) const {
    return fail("no answer in " + secondsText(waited) + (keyed ? ": the master may have refused this key" : ""));
  }
  Status noAnswer() const { return noAnswer(timeout); }

  // Sends one request; blocking up to the timeout when the socket's queue is full (a bundle
  // upload fills it), so a request is never dropped for want of room.
  Result<uint64_t> send(proto::WireMessage&& message) {
    const uint64_t id = nextRequestId++;
    message.envelope.set_request_id(id);
    proto::WireStatus sent = proto::send(socket, std::move(message), zmq::send_flags::none);
    if (!sent.ok()) {
      // EAGAIN after ZMQ_SNDTIMEO: the master is not taking messages.
      return sent.error().message.find("would block") != std::string::npos
                 ? noAnswer()
                 : fail("send: " + sent.error().message);
    }
    return id;
  }

  // The next well-formed message, or nullopt when none arrived by `until`. Malformed messages
  // are skipped (they come from our own master; the codec's line says what was wrong).
  std::optional<proto::WireMessage> receive(Clock::time_point until) {
    for (;;) {
      const auto left = std::chrono::duration_cast<milliseconds>(until - Clock::now());
      zmq::pollitem_t item{static_cast<void*>(socket), 0, ZMQ_POLLIN, 0};
      int ready = 0;
      try {
        ready = zmq::poll(&item, 1, std::max(left, milliseconds(0)));
      } catch (const zmq::error_t& e) {
        // A signal (the user's Ctrl-C, handled by the caller's flag) interrupts the poll: poll
        // again for what is left of the time; anything else ends the wait.
        if (e.num() == EINTR && Clock::now() < until) continue;
        return std::nullopt;
      }
      if (ready <= 0) return std::nullopt;
      std::optional<proto::Received> r = proto::recvFrom(socket, limits, zmq::recv_flags::dontwait);
      if (!r) continue;
      if (r->message.ok()) return std::move(r->message).value();
      if (r->socketError) return std::nullopt;
    }
  }

  // Waits for the reply to request `id` whose body is `expected` (or an ErrorReply). A reply
  // without a request id is accepted when its body is the expected one: a master that does not
  // echo ids still works for one request at a time.
  Result<proto::WireMessage> reply(uint64_t id, v1::Envelope::BodyCase expected) {
    const Clock::time_point until = Clock::now() + timeout;
    for (;;) {
      std::optional<proto::WireMessage> m = receive(until);
      if (!m) return noAnswer();
      const v1::Envelope& e = m->envelope;
      const bool ours = e.request_id() == id ||
                        (e.request_id() == 0 && e.body_case() == expected);
      if (!ours) continue;
      if (e.body_case() == v1::Envelope::kError) return fail(e.error().message());
      if (e.body_case() == expected) return std::move(*m);
    }
  }

  // One blob as blob_chunk messages of kBundleChunkBytes, in offset order, paced by blocking
  // sends on a full queue (send()).
  Status sendBlob(const Sha256& hash, const std::vector<uint8_t>& bytes) {
    uint64_t offset = 0;
    do {
      const size_t n = size_t(std::min<uint64_t>(kBundleChunkBytes, bytes.size() - offset));
      proto::WireMessage chunk;
      v1::BlobChunk* c = chunk.envelope.mutable_blob_chunk();
      c->set_sha256(bytesOf(hash));
      c->set_offset(offset);
      c->set_total_size(bytes.size());
      chunk.payload.emplace_back(bytes.data() + offset, n);
      Result<uint64_t> sent = send(std::move(chunk));
      if (!sent.ok()) return sent.status();
      offset += n;
    } while (offset < bytes.size());
    return Status::ok();
  }

  // Asks the master whether it takes a job of these settings (JobSubmit.check_only;
  // docs/limits.md) before the scene is read or uploaded, so a job over its limits costs
  // nothing. Only LIMIT_EXCEEDED refuses: an older master refuses any check (the bundle is
  // missing), and then the submit itself gets the real answer.
  Status checkSubmit(const RenderSettings& settings) {
    proto::WireMessage m;
    v1::JobSubmit* s = m.envelope.mutable_submit();
    setJobSubmitSettings(*s, settings);
    s->set_check_only(true);
    Result<uint64_t> id = send(std::move(m));
    if (!id.ok()) return id.status();
    const Clock::time_point until = Clock::now() + timeout;
    for (;;) {
      std::optional<proto::WireMessage> r = receive(until);
      if (!r) return noAnswer();
      const v1::Envelope& e = r->envelope;
      if (e.request_id() != id.value()) continue;
      if (e.body_case() == v1::Envelope::kSubmitted) return Status::ok();
      if (e.body_case() == v1::Envelope::kError)
        return e.error().code() == v1::ErrorReply::LIMIT_EXCEEDED ? fail(e.error().message()) : Status::ok();
    }
  }

  Result<proto::WireMessage> request(proto::WireMessage&& message, v1::Envelope::BodyCase expected) {
    Result<uint64_t> id = send(std::move(message));
    if (!id.ok()) return id.status();
    return reply(id.value(), expected);
  }

  // A request safe to repeat (status, workers: they change nothing): sent again on the backoff
  // schedule (resend_schedule.h) while no answer came, so a master started again meanwhile
  // answers one of the copies; an answer to any copy is the reply. Gives up after the timeout.
  Result<proto::WireMessage> requestFollowing(const v1::Envelope& body, v1::Envelope::BodyCase expected) {
    ResendSchedule schedule(BackoffPolicy{}, timeout);
    uint64_t first = 0, last = 0;  // the copies' request ids
    for (;;) {
      const Clock::time_point now = Clock::now();
      if (schedule.givenUp(now)) return noAnswer();
      if (!schedule.waiting() || schedule.resendDue(now)) {
        proto::WireMessage copy;
        copy.envelope = body;
        Result<uint64_t> id = send(std::move(copy));
        if (!id.ok()) return id.status();
        if (first == 0) first = id.value();
        last = id.value();
        schedule.sent(now);
      }
      std::optional<proto::WireMessage> m = receive(std::min(schedule.nextResend(), schedule.giveUpAt()));
      if (!m) continue;
      const v1::Envelope& e = m->envelope;
      const bool ours = (e.request_id() >= first && e.request_id() <= last) ||
                        (e.request_id() == 0 && e.body_case() == expected);
      if (!ours) continue;
      if (e.body_case() == v1::Envelope::kError) return fail(e.error().message());
      if (e.body_case() == expected) return std::move(*m);
    }
  }
};

FarmClient::FarmClient(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
FarmClient::FarmClient(FarmClient&&) noexcept = default;
FarmClient& FarmClient::operator=(FarmClient&&) noexcept = default;
FarmClient::~FarmClient() = default;

const std::string& FarmClient::endpoint() const { return impl_->endpoint; }

Result<FarmClient> FarmClient::connect(const std::string& endpoint, milliseconds timeout, const ClientKeyFiles& keys) {
  auto impl = std::make_unique<Impl>();
  impl->endpoint = endpoint;
  impl->timeout = timeout;
  proto::WireStatus configured = proto::configureSocket(impl->socket, impl->limits);
  if (!configured.ok()) return impl->fail(configured.error().message);
  Result<CurveClientKeys> curve = readCurveClientKeys(keys.key, keys.masterKey);
  if (!curve.ok()) return curve.status();
  if (Status st = setCurveClient(impl->socket, curve.value()); !st.isOk()) return st;
  impl->keyed = curve.value().enabled();
  try {
    impl->socket.set(zmq::sockopt::sndtimeo, int(std::min<int64_t>(timeout.count(), INT32_MAX)));
    // A master that went away is dialled again after 0.1 s, then after delays doubling up to
    // 2 s (ZeroMQ's own reconnect; the same backoff as the requests' resends).
    const BackoffPolicy backoff;
    impl->socket.set(zmq::sockopt::reconnect_ivl, int(backoff.first.count()));
    impl->socket.set(zmq::sockopt::reconnect_ivl_max, int(backoff.max.count()));
    impl->socket.connect(endpoint);
  } catch (const zmq::error_t& e) {
    return Status::invalidArgument("master " + endpoint + ": not an endpoint ZeroMQ can connect to (" +
                                   e.what() + "); write tcp://HOST:PORT");
  }
  return FarmClient(std::move(impl));
}

Result<Submitted> FarmClient::submit(const RenderJob& job, const std::filesystem::path& scenePath,
                                     const std::string& outputPattern, int32_t priority) {
  // Absolute (under one of the master's output roots) or relative (to its first root): the
  // master resolves and checks it (docs/output-roots.md).
  if (outputPattern.empty()) return Status::invalidArgument("output: empty (give a path under the master's output roots)");
  if (Status st = impl_->checkSubmit(job.settings); !st.isOk()) return st;  // before the scene is read
  Result<SceneManifest> made = makeSceneManifest(scenePath);
  if (!made.ok()) return made.status();
  const SceneManifest& scene = made.value();
  const uint64_t firstId = impl_->nextRequestId;

  // 1. The manifest; the master answers with the entries whose blobs it lacks.
  proto::WireMessage offer;
  offer.envelope.mutable_bundle_offer()->set_manifest_sha256(bytesOf(scene.sha256));
  offer.payload.emplace_back(scene.bytes.data(), scene.bytes.size());
  Result<proto::WireMessage> wanted = impl_->request(std::move(offer), v1::Envelope::kBlobsWanted);
  if (!wanted.ok()) return wanted.status();
  Submitted out{{}, toHex(scene.archiveSha256), scene.archiveSize, toHex(scene.sha256),
                uint32_t(scene.manifest.files.size()), 0, 0, scene.warnings};

  // 2. Those blobs, each in offset order (an empty file is one empty chunk). The master answers
  // chunks only with an error; such an error, echoing a chunk's id, fails the submit below.
  for (uint32_t entry : wanted.value().envelope.blobs_wanted().entries()) {
    if (entry >= scene.manifest.files.size()) return impl_->fail("blobs_wanted names entry " + std::to_string(entry) + ", past the manifest");
    Result<std::vector<uint8_t>> blob = readBlob(scene.paths[entry], scene.manifest.files[entry]);
    if (!blob.ok()) return blob.status();
    Status sent = impl_->sendBlob(scene.manifest.files[entry].sha256, blob.value());
    if (!sent.isOk()) return sent;
    ++out.blobsUploaded;
    out.bytesUploaded += blob.value().size();
  }

  // 3. The job.
  proto::WireMessage m;
  v1::JobSubmit* s = m.envelope.mutable_submit();
  setJobSubmitSettings(*s, job.settings);
  s->mutable_bundle()->set_sha256(bytesOf(scene.archiveSha256));
  s->mutable_bundle()->set_size(scene.archiveSize);
  s->mutable_bundle()->set_scene_path(scene.sceneName);
  s->mutable_bundle()->set_manifest_sha256(bytesOf(scene.sha256));
  s->mutable_bundle()->set_manifest_size(scene.bytes.size());
  s->set_output_pattern(outputPattern);
  s->set_priority(priority);
  Result<uint64_t> id = impl_->send(std::move(m));
  if (!id.ok()) return id.status();
  const Clock::time_point until = Clock::now() + impl_->timeout;
  for (;;) {
    std::optional<proto::WireMessage> r = impl_->receive(until);
    if (!r) return impl_->noAnswer();
    const v1::Envelope& e = r->envelope;
    const uint64_t rid = e.request_id();
    if (e.body_case() == v1::Envelope::kError && rid >= firstId && rid <= id.value())
      return impl_->fail(e.error().message());
    if (e.body_case() == v1::Envelope::kSubmitted && (rid == id.value() || rid == 0)) {
      if (e.submitted().job_id().empty()) return impl_->fail("submitted, but no job id in the reply");
      out.jobId = e.submitted().job_id();
      return out;
    }
  }
}

Result<std::vector<FarmJobStatus>> FarmClient::status(const std::string& jobId) {
  v1::Envelope ask;
  ask.mutable_status_request()->set_job_id(jobId);
  Result<proto::WireMessage> r = impl_->requestFollowing(ask, v1::Envelope::kStatus);
  if (!r.ok()) return r.status();
  std::vector<FarmJobStatus> jobs;
  for (const v1::JobStatus& j : r.value().envelope.status().jobs()) jobs.push_back(jobStatusOf(j));
  return jobs;
}

Result<FarmJobStatus> FarmClient::cancel(const std::string& jobId) {
  proto::WireMessage m;
  m.envelope.mutable_job_cancel()->set_job_id(jobId);
  Result<proto::WireMessage> r = impl_->request(std::move(m), v1::Envelope::kStatus);
  if (!r.ok()) return r.status();
  for (const v1::JobStatus& j : r.value().envelope.status().jobs())
    if (j.job_id() == jobId) return jobStatusOf(j);
  return impl_->fail("job " + jobId + ": the cancel's reply does not list the job");
}

Result<std::vector<FarmWorkerStatus>> FarmClient::workers() {
  v1::Envelope ask;
  ask.mutable_list_workers();
  Result<proto::WireMessage> r = impl_->requestFollowing(ask, v1::Envelope::kWorkers);
  if (!r.ok()) return r.status();
  std::vector<FarmWorkerStatus> list;
  for (const v1::WorkerStatus& w : r.value().envelope.workers().workers())
    list.push_back(workerStatusOf(w));
  return list;
}

Result<FarmJobStatus> FarmClient::wait(const std::string& jobId,
                                       const std::function<void(const FarmProgress&)>& onProgress,
                                       const std::function<bool()>& interrupted,
                                       const WaitOptions& options) {
  Impl& c = *impl_;
  const milliseconds statusEvery = options.statusEvery;
  const milliseconds silence = options.silence.count() > 0 ? options.silence : c.timeout;
  std::vector<uint64_t> watchIds;  // every watch sent (a restarted master is watched again)
  auto sendWatch = [&]() -> Status {
    proto::WireMessage watch;
    watch.envelope.mutable_watch()->set_job_id(jobId);
    Result<uint64_t> id = c.send(std::move(watch));
    if (!id.ok()) return id.status();
    watchIds.push_back(id.value());
    return Status::ok();
  };
  auto isWatch = [&](uint64_t rid) { return std::find(watchIds.begin(), watchIds.end(), rid) != watchIds.end(); };
  if (Status st = sendWatch(); !st.isOk()) return st;

  std::optional<FarmJobStatus> last;
  // The status request in flight, sent again on the backoff schedule while unanswered (ids
  // askFirst..askLast; 0: none) — a master killed meanwhile lost it.
  ResendSchedule asks(BackoffPolicy{}, silence);
  uint64_t askFirst = 0, askLast = 0;
  uint64_t watchedRun = 0;  // JobStatus.master_run of the master the latest watch went to
  Clock::time_point nextAsk = Clock::now();
  for (;;) {
    if (interrupted && interrupted()) return Status::cancelled("interrupted");
    const Clock::time_point now = Clock::now();
    if (asks.givenUp(now)) return c.noAnswer(silence);
    if ((!asks.waiting() && now >= nextAsk) || asks.resendDue(now)) {
      proto::WireMessage ask;
      ask.envelope.mutable_status_request()->set_job_id(jobId);
      Result<uint64_t> id = c.send(std::move(ask));
      if (!id.ok()) return id.status();
      if (!asks.waiting()) askFirst = id.value();
      askLast = id.value();
      asks.sent(now);
    }
    // Short polls: `interrupted` is looked at between them.
    Clock::time_point until = now + milliseconds(100);
    until = std::min(until, asks.waiting() ? asks.nextResend() : nextAsk);
    std::optional<proto::WireMessage> m = c.receive(until);
    if (!m) continue;
    const v1::Envelope& e = m->envelope;
    const uint64_t rid = e.request_id();
    const bool askReply = asks.waiting() && rid >= askFirst && rid <= askLast;
    switch (e.body_case()) {
      case v1::Envelope::kProgress: {
        const v1::ProgressEvent& p = e.progress();
        if (p.job_id() != jobId) break;
        if (last) {
          // The event's counters are the job's; the frames and outputs come with the next status.
          last->slabsDone = std::max<uint64_t>(last->slabsDone, p.slabs_done());
          if (p.slabs_total() > 0) last->slabsTotal = p.slabs_total();
          if (onProgress) onProgress(FarmProgress{*last, p.message()});
        }
        nextAsk = Clock::now();  // a frame may have been written: ask for the status now
        break;
      }
      case v1::Envelope::kError:
        if (askReply || isWatch(rid)) return c.fail(e.error().message());
        break;
      case v1::Envelope::kStatus: {
        // Replies to our status requests, and the master's own to the watch: where the job
        // stands when the watch starts and, unasked (request id 0), when it ends.
        if (rid != 0 && !askReply && !isWatch(rid)) break;
        if (askReply) {
          asks.answered();
          nextAsk = Clock::now() + statusEvery;
        }
        const auto& jobs = e.status().jobs();
        auto it = std::find_if(jobs.begin(), jobs.end(),
                               [&](const v1::JobStatus& j) { return j.job_id() == jobId; });
        if (it == jobs.end()) break;  // the master's status of every job, not ours
        FarmJobStatus s = jobStatusOf(*it);
        std::string note;
        if (isWatch(rid)) {
          watchedRun = it->master_run();
        } else if (it->master_run() != watchedRun) {
          // Another master run answers: the one our watch went to is gone, and the watch with it.
          watchedRun = it->master_run();
          if (Status st = sendWatch(); !st.isOk()) return st;
          note = "the master was restarted: watching " + jobId + " again";
        }
        if (onProgress && (!last || !sameStatus(*last, s) || !note.empty())) onProgress(FarmProgress{s, note});
        last = s;
        if (jobStateIsFinal(s.state)) return s;
        break;
      }
      default:
        break;
    }
  }
}

}  // namespace slabfarm::client
