// ClientKeyFiles (client_key_files.h).
#include "client_key_files.h"

#include <cstdlib>

namespace slabfarm::client {

ClientKeyFiles ClientKeyFiles::fromEnvironment() {
  ClientKeyFiles f;
  if (const char* k = std::getenv("SLABFARM_KEY"); k && *k) f.key = k;
  if (const char* m = std::getenv("SLABFARM_MASTER_KEY"); m && *m) f.masterKey = m;
  return f;
}

}  // namespace slabfarm::client
