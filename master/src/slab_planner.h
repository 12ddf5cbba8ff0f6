// SlabPlanner: where a frame is cut into slabs when the cut follows measured cost instead of a
// fixed height (docs/slab-planning.md). planSlabs turns a cost per pixel row (any unit: the
// row-cost probe's thread-seconds) into slabs of about equal cost, so that a farm whose
// workers each take one slab ends them close together; slabsForFarm says how many slabs a
// frame gets for the farm alive at planning time (its threads, not its worker count, so a
// worker with four times the threads takes four slabs).
//
// Errors: one line naming the input ("slab plan: row 7: cost -1 is not finite and >= 0").
// Thread contract: pure functions of their arguments.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "job_spec.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

struct SlabPlanLimits {
  uint32_t targetSlabs = 1;  // slabs wanted per frame (slabsForFarm)
  uint32_t minRows = 1;      // kept when the frame has room for it (maxRows wins otherwise)
  uint32_t maxRows = std::numeric_limits<uint32_t>::max();  // always kept (a worker's memory)
};

// Slabs tiling rows [0, rowCosts.size()) top to bottom, each with the sum of its rows' costs.
// The slab count is targetSlabs, raised until no slab exceeds maxRows and lowered until each
// can have minRows; boundary k sits at the row where the cost so far is nearest k/n of the
// whole. All-zero costs count as equal costs, so flat costs give equal heights (within a row).
// Errors: no rows, a cost not finite or negative, minRows or maxRows or targetSlabs 0,
// minRows > maxRows.
Result<std::vector<SlabSpec>> planSlabs(std::span<const double> rowCosts, const SlabPlanLimits& limits);

// What planning knows of an alive worker: its render threads and the slabs it takes at once
// (its hello's max_slabs_in_flight; 0 counts as 1).
struct FarmWorker {
  uint32_t threads = 1;
  uint32_t maxSlabsInFlight = 1;
};

// Slabs per frame for this farm: as many slabs as the slowest worker's share of a frame fits,
// i.e. the sum of every worker's threads x slabs in flight over the fewest threads, rounded;
// at least 1 (no worker alive: 1, the job cut again is left for later: docs/slab-planning.md).
uint32_t slabsForFarm(std::span<const FarmWorker> workers);

}  // namespace slabfarm::master
