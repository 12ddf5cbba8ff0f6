// WorkerLoop: the loop and the connection's life (worker_loop.h; docs/worker.md, "One
// connection"): connect with the hello, poll, a master silent for deadAfter, back-off.
#include "worker_loop.h"

#include <cerrno>
#include <thread>
#include <utility>

#include "duration_text.h"
#include "slabfarm/proto/payload_layout.h"

namespace slabfarm::worker {
namespace {

using std::chrono::milliseconds;

// The longest the loop sleeps in one poll: the latency of noticing that the render thread is
// done, that `stop` was set, or that a heartbeat is due.
constexpr milliseconds kPollSlice{20};
// Messages read per wake-up before the loop looks at its timers again (a flood of garbage must
// not starve the heartbeats).
constexpr int kMaxMessagesPerWake = 64;

}  // namespace

WorkerLoop::WorkerLoop(WorkerDaemonOptions options, std::unique_ptr<BundleCache> cache,
                       std::unique_ptr<BlobCache> blobs, std::unique_ptr<SlabRunner> runner,
                       std::unique_ptr<SlabSandbox> sandbox, const std::atomic<bool>& stop)
    : o_(std::move(options)), cache_(std::move(cache)), blobs_(std::move(blobs)), runner_(std::move(runner)),
      sandbox_(std::move(sandbox)), stop_(stop),
      backoff_(o_.backoffMin) {}

Status WorkerLoop::run() {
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
    if (socket_) tend(Clock::now());
  }
  if (slab_) slab_->cancelled->store(true);
  (void)task_.join();  // a slab in progress ends first: core's renderSlab is not interruptible
  log("worker " + o_.workerId + ": stopped");
  return Status::ok();
}

// The timers of a live connection: the fetch's requests, the heartbeat, the master's silence.
void WorkerLoop::tend(Clock::time_point now) {
  pumpFetch(now);
  if (now - lastHeartbeat_ >= o_.heartbeat) {
    lastHeartbeat_ = now;
    sendHeartbeat();
  }
  if (now - lastHeard_ > o_.deadAfter)
    disconnect(now, "silent for " + msText(o_.deadAfter) + (o_.curve.enabled() ? " (it may have refused this key)" : ""));
}

Status WorkerLoop::connect(Clock::time_point now) {
  try {
    zmq::socket_t s(context_, zmq::socket_type::dealer);
    if (proto::WireStatus st = proto::configureSocket(s); !st.ok()) return Status::ioError("worker: " + st.error().message);
    // The master's ROUTER (ROUTER_HANDOVER) hands a reconnect under the same id over to the new
    // connection instead of ignoring it.
    s.set(zmq::sockopt::routing_id, o_.workerId);
    if (Status st = setCurveClient(s, o_.curve); !st.isOk()) return st.withContext("worker");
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

void WorkerLoop::disconnect(Clock::time_point now, const std::string& why) {
  socket_.reset();  // ZMQ_LINGER 0: whatever was queued for the dead master goes with it
  nextConnect_ = now + backoff_;
  log("master " + o_.master + " " + why + ": reconnecting in " + msText(backoff_));
  backoff_ = std::min(backoff_ * 2, o_.backoffMax);
  // The master forgets this worker's slabs when it says hello again; a bundle being fetched is
  // abandoned with them. A slab already rendering finishes: its result is sent on the new
  // connection and counts if the slab has no result yet (docs/master.md, "Results").
  if (slab_ && slab_->phase != HeldSlab::Phase::kRendering) {
    log(slab_->name + ": abandoned (the master re-queues it)");
    slab_.reset();
  }
}

void WorkerLoop::poll(milliseconds timeout) {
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

void WorkerLoop::handle(proto::WireMessage&& m, Clock::time_point now) {
  const v1::Envelope& e = m.envelope;
  switch (e.body_case()) {
    case v1::Envelope::kHeartbeat: return;  // hearing it was the point
    case v1::Envelope::kAssignment: onAssignment(e.assignment(), now); return;
    case v1::Envelope::kBundleChunk: onChunk(std::move(m), now); return;
    case v1::Envelope::kBlobChunk: onBlobChunk(std::move(m), now); return;
    case v1::Envelope::kCancel: onCancel(e.cancel()); return;
    case v1::Envelope::kError: onError(e); return;
    default:
      log("master " + o_.master + ": dropped a " + proto::bodyName(e) + " message: not one a worker takes");
      return;
  }
}

}  // namespace slabfarm::worker
