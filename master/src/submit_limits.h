// The master's limits applied to what peers send (docs/limits.md): a submit's sizes before
// anything is read, planned or allocated for it (one call from prepareJob, and the whole of a
// check_only submit's answer), and the codec's and ZeroMQ's bounds for the master's socket.
// Pure functions of their arguments; thread-safe.
#pragma once

#include "master_limits.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::master {

// OK, or the one line that refuses the submit: its settings that do not parse or validate, a
// size over limits.job (checkJobLimits), or a bundle or manifest above limits.maxBundleBytes.
// Reads only the message: cheap enough for the socket thread (microseconds).
Status checkSubmitLimits(const v1::JobSubmit& submit, const MasterLimits& limits);

// The wire codec's limits for the master's socket: the whole message at most maxMessageBytes,
// one frame at most min(512 MiB, that), which configureSocket makes ZMQ_MAXMSGSIZE.
proto::WireLimits wireLimitsOf(const MasterLimits& limits);

}  // namespace slabfarm::master
