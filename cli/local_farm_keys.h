// LocalFarmKeys: the throwaway CURVE keys of `slabfarm render -j N` (docs/keys.md): a key pair
// each for its master, its workers and its client, and the master's --authorized file, made
// in the run's private folder (mode 0700, removed with it). So the local farm's traffic is
// encrypted and another user of the machine, who can reach its loopback port but not read the
// folder, gets no session.
// Thread contract: make() writes files; the value is plain.
#pragma once

#include <filesystem>

#include "slabfarm/status.h"

namespace slabfarm::cli {

struct LocalFarmKeys {
  std::filesystem::path masterKey, masterPublic, authorized, workerKey, clientKey;
  // In `folder`/keys (created 0700). Errors: cannot create or write.
  static Result<LocalFarmKeys> make(const std::filesystem::path& folder);
};

}  // namespace slabfarm::cli
