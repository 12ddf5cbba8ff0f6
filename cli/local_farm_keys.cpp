// LocalFarmKeys (local_farm_keys.h).
#include "local_farm_keys.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "slabfarm/curve_keys.h"

namespace slabfarm::cli {

Result<LocalFarmKeys> LocalFarmKeys::make(const std::filesystem::path& folder) {
  const std::filesystem::path dir = folder / "keys";
  if (::mkdir(dir.c_str(), 0700) != 0) return Status::ioError(dir.string() + ": cannot create: " + std::strerror(errno));
  LocalFarmKeys k;
  std::string authorized = "# render -j: this run's own keys\n";
  for (const char* who : {"master", "worker", "client"}) {
    Result<CurveKeyPair> pair = generateCurveKeyPair();
    if (!pair.ok()) return pair.status();
    if (Status st = writeCurveKeyFiles(dir / who, pair.value(), std::string("render -j: ") + who); !st.isOk()) return st;
    if (std::string(who) != "master") authorized += std::string(who) + " " + pair.value().publicKey + " local-" + who + "\n";
  }
  k.masterKey = dir / "master.key";
  k.masterPublic = dir / "master.pub";
  k.workerKey = dir / "worker.key";
  k.clientKey = dir / "client.key";
  k.authorized = dir / "authorized";
  std::ofstream out(k.authorized);
  out << authorized;
  out.close();
  if (!out) return Status::ioError(k.authorized.string() + ": cannot write");
  return k;
}

}  // namespace slabfarm::cli
