// SlabKey: the name of one slab of one frame of one job, as the scheduler, its events and the
// protocol (SlabAssignment / SlabResultHeader: job_id, frame, slab_index) spell it. The slab
// index is the slab's position in its frame's slab list (JobSpec), which is also row order.
//
// Thread contract: a plain value.
#pragma once

#include <compare>
#include <cstdint>
#include <string>

namespace slabfarm::master {

struct SlabKey {
  std::string job;    // "j1", "j2", ... (Scheduler::submit)
  int32_t frame = 0;  // the frame number, not its position in the job
  uint32_t slab = 0;  // index in the frame's slab list

  auto operator<=>(const SlabKey&) const = default;
  bool operator==(const SlabKey&) const = default;
};

// "j1 frame 12 slab 3", for log lines and errors.
inline std::string describe(const SlabKey& k) {
  return k.job + " frame " + std::to_string(k.frame) + " slab " + std::to_string(k.slab);
}

}  // namespace slabfarm::master
