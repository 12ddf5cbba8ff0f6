// SlabPlanner: where a frame is cut into slabs when the cut follows measured cost instead of a
// fixed height (docs/slab-planning.md). planSlabs turns a cost per pixel row (any unit: the
// row-cost probe's thread-seconds) into slabs of about equal cost, so that a farm whose
// workers each take one slab ends them close together; slabsForFarm says how many slabs a
// frame gets for the farm alive at planning time (its threads, not its worker count, so a
// worker with four times the threads takes four slabs). With a tail share, the frame's last
// part is cut into batches of smaller slabs (guided self-scheduling, fixed at planning time):
// the pull hands them to whichever worker is free, so a worker that got less CPU or a cut a
// few per cent off is absorbed at the frame's end instead of becoming its tail.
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
  // The share of the frame's cost (0..1) left after one big slab per slot, cut into batches of
  // targetSlabs smaller slabs, each batch half of what is left, the last the rest; a batch is
  // made only where its slabs can have minRows at flat cost. 0: equal slabs only.
  double tailShare = 0;
  // The share of the cost (0..1) spread evenly over the rows before cutting: a hedge against an
  // estimate that makes cheap rows nearly free (measured: the probe gave the demo's bottom 30 %
  // of rows ~7 % of the cost, their slabs took 28 % of the time). 0: the costs as given.
  double flatShare = 0;
};

// The cost share (summing to 1) of each slab, top to bottom, that planSlabs aims at for
// `slots` slabs at once over `rows` rows: `slots` equal shares when tailShare is 0 or no batch
// of smaller slabs fits, else slots x (1 - tailShare) / slots, then the batches
// (kMaxTailBatches at most).
inline constexpr uint32_t kMaxTailBatches = 4;
std::vector<double> guidedShares(uint32_t slots, double tailShare, uint32_t rows, uint32_t minRows);

// Slabs tiling rows [0, rowCosts.size()) top to bottom, each with the sum of its rows' costs.
// The slab count is targetSlabs, raised until no slab exceeds maxRows and lowered until each
// can have minRows; the costs are first mixed with flat ones by flatShare (a slab's cost is then
// of the mixed costs); when the count stays targetSlabs the slabs follow guidedShares (with tailShare 0:
// equal shares), else they are equal. Boundary k sits at the row where the cost so far is
// nearest the shares of slabs [0, k) of the whole. All-zero costs count as equal costs, so flat costs give equal heights (within a row).
// Errors: no rows, a cost not finite or negative, minRows or maxRows or targetSlabs 0,
// minRows > maxRows, tailShare not in [0, 1).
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
