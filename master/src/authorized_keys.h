// AuthorizedKeys: the master's allow-list of CURVE keys, read from its --authorized file
// (docs/keys.md): one key per line, `ROLE Z85KEY NAME`, ROLE one of worker, client, admin,
// NAME one word (the job owner's name for a client or admin key, shown in logs for all);
// blank lines and `#` comments ignored. A malformed line fails the whole file with one line
// naming file:line, so a typo never silently drops or grants a key.
// Also PeerRole's rights: which messages each role may send (mayUse) — pure.
// Thread contract: values; parse/read are pure (read reads one file). KeyRing holds the list in
// force and is thread-safe: the ZAP thread replaces it on SIGHUP, the loop reads it.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::master {

enum class PeerRole { kWorker, kClient, kAdmin };
const char* peerRoleName(PeerRole r);  // "worker", "client", "admin"

struct AuthorizedKey {
  PeerRole role = PeerRole::kClient;
  std::string publicKey;  // Z85
  std::string name;
};

class AuthorizedKeys {
 public:
  // `source` names the text in errors ("authorized.txt").
  static Result<AuthorizedKeys> parse(std::string_view text, const std::string& source);
  static Result<AuthorizedKeys> read(const std::filesystem::path& file);
  const AuthorizedKey* find(const std::string& publicKey) const;  // nullptr: not listed
  size_t size() const { return byKey_.size(); }

 private:
  std::map<std::string, AuthorizedKey> byKey_;
};

// Whether a peer of `role` may send a message of this kind (docs/keys.md, "Roles"): workers
// the worker side (hello, work requests, heartbeats, results, bundle and blob requests), clients
// the client side (uploads, submit, status, cancel, watch, workers), admins both. Errors may
// come from anyone. Refused: the reason, one line ("a client key may not register as a worker").
Status mayUse(PeerRole role, v1::Envelope::BodyCase body);

// The list in force, replaced whole (a bad new file keeps the old one: the caller decides).
class KeyRing {
 public:
  std::shared_ptr<const AuthorizedKeys> current() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return keys_;
  }
  void replace(std::shared_ptr<const AuthorizedKeys> keys) {
    std::lock_guard<std::mutex> lock(mutex_);
    keys_ = std::move(keys);
  }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const AuthorizedKeys> keys_ = std::make_shared<AuthorizedKeys>();
};

}  // namespace slabfarm::master
