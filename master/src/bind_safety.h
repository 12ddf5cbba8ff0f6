// Safe by default (docs/keys.md): whether the master may bind an endpoint with the keys it
// has. Loopback (tcp://127.x.y.z, localhost, [::1], the `lo` interface), ipc:// and inproc://
// reach only this machine; anything else (tcp://*, an address, an interface) is the network,
// where a master without --key would let anyone register as a worker or submit and cancel jobs.
// Thread contract: pure functions.
#pragma once

#include <string>

#include "slabfarm/status.h"

namespace slabfarm::master {

bool isLocalEndpoint(const std::string& endpoint);

// OK, or the one-line refusal of a keyless master on the network. `warning` gets the loud
// line to log when --insecure lets it through (empty otherwise).
Status checkBindSafety(const std::string& endpoint, bool haveKey, bool insecure, std::string& warning);

// The same rule for the HTTP side's `--http HOST:PORT` (docs/api.md, "Access"): off loopback it
// needs a bearer token (--http-token) unless `insecure`.
Status checkHttpBindSafety(const std::string& address, bool haveToken, bool insecure, std::string& warning);

}  // namespace slabfarm::master
