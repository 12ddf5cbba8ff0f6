#include "master_limits.h"

#include <algorithm>

namespace slabfarm::master {
namespace {

constexpr uint64_t kMiB = uint64_t(1) << 20, kGiB = uint64_t(1) << 30;

}  // namespace

MasterLimits defaultMasterLimits(uint64_t memoryBytes) {
  MasterLimits l;
  l.job = defaultJobLimits(memoryBytes);
  // 128 MiB at least: the master's own cut-by-cost results (96 MiB) and 1 MiB chunks fit.
  l.maxMessageBytes = std::clamp(memoryBytes / 16, 128 * kMiB, kGiB);
  // 4 GiB at most: the bundle format's cap (BundleLimits).
  l.maxBundleBytes = std::clamp(memoryBytes / 4, 256 * kMiB, 4 * kGiB);
  return l;
}

}  // namespace slabfarm::master
