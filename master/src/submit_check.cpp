// MasterServer::Impl: the answer to a check_only submit (master_loop.h; docs/limits.md): the
// client asks before it reads or uploads the scene, so an absurd job costs it nothing. The
// same pure check as every submit's first step (submit_limits.h); nothing is kept.
#include "master_loop.h"
#include "submit_limits.h"

namespace slabfarm::master {

void MasterServer::Impl::answerSubmitCheck(const std::string& route, const v1::JobSubmit& s, uint64_t request) {
  if (Status st = checkSubmitLimits(s, options.limits); !st.isOk())
    return sendError(route, v1::ErrorReply::LIMIT_EXCEEDED, st.message(), request);
  proto::WireMessage m;
  m.envelope.set_request_id(request);
  m.envelope.mutable_submitted();  // an empty job_id: checked, nothing made
  send(route, std::move(m));
}

}  // namespace slabfarm::master
