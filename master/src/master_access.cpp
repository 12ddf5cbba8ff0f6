// MasterServer::Impl: keys and roles (master_loop.h; docs/keys.md): the CURVE server and its
// ZAP thread set up at bind(), and each message's sender checked before its handler runs.
#include "bind_safety.h"
#include "master_loop.h"
#include "slabfarm/curve_keys.h"

namespace slabfarm::master {

Status MasterServer::Impl::setUpKeys() {
  std::string warning;
  if (Status st = checkBindSafety(options.bind, !options.keyFile.empty(), options.insecure, warning); !st.isOk()) return st;
  if (!warning.empty()) log(warning);
  if (options.keyFile.empty()) {
    if (!options.authorizedFile.empty())
      return Status::invalidArgument("master: --authorized " + options.authorizedFile.string() + " needs --key (the master's own key pair)");
    return Status::ok();
  }
  if (options.authorizedFile.empty())
    return Status::invalidArgument("master: --key needs --authorized FILE (the keys allowed in, 'ROLE Z85KEY NAME' lines)");
  Result<CurveKeyPair> own = readCurveSecretKeyFile(options.keyFile);
  if (!own.ok()) return own.status().withContext("master: --key");
  Result<AuthorizedKeys> allowed = AuthorizedKeys::read(options.authorizedFile);
  if (!allowed.ok()) return allowed.status().withContext("master: --authorized");
  log("keys: " + std::to_string(allowed.value().size()) + " authorized in " + options.authorizedFile.string());
  keyRing->replace(std::make_shared<const AuthorizedKeys>(std::move(allowed).value()));
  Result<std::unique_ptr<ZapHandler>> handler =
      ZapHandler::start(context, options.authorizedFile, keyRing, options.reloadKeys, [this](const std::string& l) { log(l); });
  if (!handler.ok()) return handler.status();
  zap = std::move(handler).value();
  if (Status st = setCurveServer(socket, own.value()); !st.isOk()) return st.withContext("master");
  keyed = true;
  return Status::ok();
}

bool MasterServer::Impl::admit(const std::string& route, const std::string& userId, const v1::Envelope& e) {
  if (!keyed) {
    sender = Sender{};  // no keys: everyone is an admin (docs/keys.md)
    return true;
  }
  Status refusal;
  const std::shared_ptr<const AuthorizedKeys> keys = keyRing->current();
  if (const AuthorizedKey* k = keys->find(userId)) {
    sender = Sender{k->role, k->name};
    refusal = mayUse(k->role, e.body_case());
    if (!refusal.isOk()) refusal = Status::invalidArgument("key '" + k->name + "' (" + peerRoleName(k->role) + "): " + refusal.message());
  } else {
    // Its session was opened before a re-read took the key out of the list.
    refusal = Status::invalidArgument("this key is no longer authorized");
  }
  if (refusal.isOk()) return true;
  if (e.body_case() == v1::Envelope::kError) return false;  // never answer an error with one
  const std::string seen = route + " " + std::to_string(int(e.body_case()));
  if (refusalsLogged.size() > 10000) refusalsLogged.clear();
  if (refusalsLogged.insert(seen).second)
    log("refused message " + std::to_string(int(e.body_case())) + " from " + proto::routingIdText(route) + ": " +
        refusal.message());
  sendError(route, v1::ErrorReply::FORBIDDEN, "refused: " + refusal.message(), e.request_id());
  return false;
}

std::string MasterServer::Impl::ownerOf(const std::string& job) const {
  if (auto it = jobs.find(job); it != jobs.end()) return it->second.owner;
  if (auto it = endedBefore.find(job); it != endedBefore.end()) return it->second.owner();
  return {};
}

bool MasterServer::Impl::refuseUnlessMine(const std::string& route, const std::string& job, uint64_t request) {
  if (!keyed || mayTouch(ownerOf(job))) return false;
  log("refused key '" + sender.name + "' (" + peerRoleName(sender.role) + ") job " + job + ": not its own");
  sendError(route, v1::ErrorReply::UNKNOWN_JOB, "job " + job + ": unknown, or not this key's", request);
  return true;
}

}  // namespace slabfarm::master
