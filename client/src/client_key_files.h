// ClientKeyFiles: where a farm client finds its CURVE keys (docs/keys.md): its own key pair (a
// `slabfarm keygen` .key file) and the master's public key (its .pub file); both or neither
// (neither: a plain connection, for a master without keys on loopback or --insecure).
// The CLI takes them from --key/--master-key, else SLABFARM_KEY/SLABFARM_MASTER_KEY; a program
// using the library gets the same environment through fromEnvironment().
// Thread contract: a value; fromEnvironment reads the environment (getenv).
#pragma once

#include <filesystem>

namespace slabfarm::client {

struct ClientKeyFiles {
  std::filesystem::path key;        // this peer's secret (.key)
  std::filesystem::path masterKey;  // the master's public key (.pub)
  bool empty() const { return key.empty() && masterKey.empty(); }
  static ClientKeyFiles fromEnvironment();  // SLABFARM_KEY, SLABFARM_MASTER_KEY
};

}  // namespace slabfarm::client
