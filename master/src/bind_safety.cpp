// Safe by default (bind_safety.h).
#include "bind_safety.h"

namespace slabfarm::master {

bool isLocalEndpoint(const std::string& endpoint) {
  if (endpoint.rfind("ipc://", 0) == 0 || endpoint.rfind("inproc://", 0) == 0) return true;
  if (endpoint.rfind("tcp://", 0) != 0) return false;
  std::string host = endpoint.substr(6);
  // A source address ("tcp://SRC;DST") is for connect only; a bind has HOST:PORT.
  if (host.find(';') != std::string::npos) return false;
  const size_t colon = host.rfind(':');
  if (colon == std::string::npos) return false;
  host.resize(colon);
  if (host == "localhost" || host == "lo" || host == "[::1]" || host == "::1") return true;
  // 127.0.0.0/8, written as a dotted quad of digits only.
  if (host.rfind("127.", 0) != 0) return false;
  int dots = 0;
  for (char c : host) {
    if (c == '.') ++dots;
    else if (c < '0' || c > '9') return false;
  }
  return dots == 3;
}

Status checkBindSafety(const std::string& endpoint, bool haveKey, bool insecure, std::string& warning) {
  warning.clear();
  if (haveKey || isLocalEndpoint(endpoint)) return Status::ok();
  if (!insecure)
    return Status::invalidArgument("master: refusing to bind " + endpoint +
                                   " without --key: anyone who reaches it could register as a worker or submit and "
                                   "cancel jobs (give --key and --authorized, see docs/keys.md, or --insecure)");
  warning = "WARNING: --insecure: " + endpoint +
            " is served WITHOUT keys or encryption: anyone who reaches it may register as a worker, receive "
            "scenes, submit and cancel any job";
  return Status::ok();
}

Status checkHttpBindSafety(const std::string& address, bool haveToken, bool insecure, std::string& warning) {
  warning.clear();
  if (haveToken || isLocalEndpoint("tcp://" + address)) return Status::ok();
  if (!insecure)
    return Status::invalidArgument("master: refusing to serve HTTP on " + address +
                                   " without --http-token: anyone who reaches it could read every job and "
                                   "worker (give --http-token FILE, see docs/api.md, or --insecure)");
  warning = "WARNING: --insecure: http://" + address + " is served WITHOUT a token: anyone who reaches it may read "
            "every job, its outputs' paths and the workers";
  return Status::ok();
}

}  // namespace slabfarm::master
