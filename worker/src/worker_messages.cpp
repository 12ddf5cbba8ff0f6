// WorkerLoop: what the worker sends (worker_loop.h; docs/worker.md, "One connection" and "A
// slab"): the hello, work requests, heartbeats naming the held slab, results and failures.
#include "worker_loop.h"

#include "slabfarm/frame_renderer.h"
#include "slabfarm/slab_result_wire.h"
#include "slabfarm/text.h"
#include "slabfarm/version.h"
#include "this_host.h"

namespace slabfarm::worker {

bool WorkerLoop::sendMessage(proto::WireMessage&& m, const std::string& what) {
  if (!socket_) return false;
  proto::WireStatus st = proto::send(*socket_, std::move(m));
  if (!st.ok()) log("send " + what + ": " + st.error().message);
  return st.ok();
}

void WorkerLoop::sendHello() {
  proto::WireMessage m;
  v1::WorkerHello* h = m.envelope.mutable_hello();
  h->set_worker_id(o_.workerId);
  h->set_hostname(thisHostName());
  h->set_threads(o_.threads);
  h->set_memory_bytes(thisHostMemory());
  if (isa_.empty())
    if (Result<std::string> isa = rayTracingIsa(o_.threads); isa.ok()) isa_ = isa.value();
  h->set_isa(isa_);
  h->set_build_id(slabfarmBuildId());
  h->set_version(slabfarmVersion());
  h->set_git_commit(slabfarmGitCommit());
  for (const ShaderIdentity& s : runner_->shaders()) {
    v1::ShaderIdentity* id = h->add_shaders();
    id->set_name(s.name);
    id->set_sha256(std::string(s.sha256.begin(), s.sha256.end()));
  }
  h->set_max_slabs_in_flight(1);
  sendMessage(std::move(m), "hello");
}

void WorkerLoop::sendWorkRequest() {
  proto::WireMessage m;
  m.envelope.mutable_work_request()->set_credits(1);
  sendMessage(std::move(m), "work request");
}

void WorkerLoop::sendHeartbeat() {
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

// A result (or failure) goes now, or with the next connection when there is none.
void WorkerLoop::sendResult(proto::WireMessage&& m) {
  if (!socket_) {
    heldResult_ = std::move(m);
    return;
  }
  const v1::SlabResultHeader header = m.envelope.result();  // small: no payload
  if (sendMessage(std::move(m), "result")) return;
  // The master must hear of the slab or it waits for it: a failure is small enough to go.
  sendMessage(encodeSlabFailure(header, "worker " + o_.workerId + ": the result could not be sent", false), "result");
}

// The held slab ends without rendering: the failure (or refusal) goes, the worker asks again.
void WorkerLoop::failSlab(const std::string& error, bool refused) {
  log(slab_->name + (refused ? ": refused: " : ": failed: ") + firstLine(error));
  sendResult(encodeSlabFailure(slab_->assignment, error, refused));
  slab_.reset();
  sendWorkRequest();
}

}  // namespace slabfarm::worker
