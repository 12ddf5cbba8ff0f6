// HeldSlab: the slab this worker holds (one at a time: max_slabs_in_flight 1), from its
// assignment through the bundle fetch to its render on the task thread.
//
// Ownership: a plain value owned by the socket loop; `cancelled` is shared with the render
// task, which polls it. Thread contract: the loop's thread only, but for `cancelled` (atomic).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "bundle_fetch.h"
#include "scene_fetch.h"
#include "slab_assignment.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::worker {

struct HeldSlab {
  enum class Phase { kFetching, kReady, kRendering };
  v1::SlabAssignment assignment;
  AssignedSlab assigned;
  std::string name;  // "job j1 frame 0 slab 3 (rows 48-64)", for log lines
  Phase phase = Phase::kReady;
  std::optional<BundleFetch> fetch;
  std::set<uint64_t> requestIds;     // its bundle requests: an error answering one ends the fetch
  std::vector<uint8_t> bundleBytes;  // fetched, for the render thread to put into the cache
  std::optional<SceneFetch> sceneFetch;  // a manifest bundle's blobs being fetched
  std::optional<FetchLock> fetchLock;    // held while this worker fetches them (blob_cache.h)
  bool waitingForFetch = false;          // another worker on this cache fetches them
  std::optional<BundleManifest> manifest;  // a manifest bundle's, once known
  std::vector<FetchedBlob> blobs;        // fetched, for the render thread to put into the cache
  bool refetched = false;
  std::chrono::steady_clock::time_point started;
  std::shared_ptr<std::atomic<bool>> cancelled = std::make_shared<std::atomic<bool>>(false);
};

// How log lines name an assigned slab: "job j1 frame 0 slab 3 (rows 48-64)".
inline std::string slabName(const v1::SlabAssignment& a) {
  return "job " + a.job_id() + " frame " + std::to_string(a.frame()) + " slab " + std::to_string(a.slab_index()) +
         " (rows " + std::to_string(a.y0()) + "-" + std::to_string(a.y1()) + ")";
}

}  // namespace slabfarm::worker
