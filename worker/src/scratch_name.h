// The worker's caches name a write or removal in progress "<prefix><hex>-<pid>-<n>" (".tmp-",
// ".trash-"), so that the next process to open the cache can tell one whose process died (and
// remove it) from one another live process is still writing. Pure function; thread-safe.
#pragma once

#include <string>

namespace slabfarm::worker {

// The pid in such a name, or 0 when the name is not one.
inline long scratchNamePid(const std::string& name) {
  const size_t last = name.rfind('-');
  if (last == std::string::npos || last == 0) return 0;
  const size_t before = name.rfind('-', last - 1);
  if (before == std::string::npos) return 0;
  const std::string pid = name.substr(before + 1, last - before - 1);
  if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) return 0;
  return std::stol(pid);
}

}  // namespace slabfarm::worker
