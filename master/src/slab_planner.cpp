// SlabPlanner (slab_planner.h): equal-cost cuts of a frame's rows.
#include "slab_planner.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace slabfarm::master {

namespace {

// The slab count the limits allow: targetSlabs, at least enough for maxRows, at most what
// leaves every slab minRows (unless maxRows needs more).
uint32_t slabCount(uint64_t rows, const SlabPlanLimits& l) {
  const uint64_t fewest = (rows + l.maxRows - 1) / l.maxRows;
  const uint64_t most = std::max<uint64_t>(1, rows / l.minRows);
  const uint64_t n = std::clamp<uint64_t>(l.targetSlabs, std::min(fewest, most), most);
  return uint32_t(std::clamp<uint64_t>(std::max(n, fewest), 1, rows));
}

}  // namespace

Result<std::vector<SlabSpec>> planSlabs(std::span<const double> rowCosts, const SlabPlanLimits& limits) {
  if (rowCosts.empty()) return Status::invalidArgument("slab plan: no rows");
  if (limits.targetSlabs == 0 || limits.minRows == 0 || limits.maxRows == 0)
    return Status::invalidArgument("slab plan: targetSlabs, minRows and maxRows must be at least 1");
  if (limits.minRows > limits.maxRows)
    return Status::invalidArgument("slab plan: minRows " + std::to_string(limits.minRows) + " > maxRows " +
                                   std::to_string(limits.maxRows));
  if (rowCosts.size() > std::numeric_limits<uint32_t>::max()) return Status::invalidArgument("slab plan: too many rows");
  const uint32_t rows = uint32_t(rowCosts.size());
  // prefix[r]: the cost of rows [0, r).
  std::vector<double> prefix(rows + 1, 0.0);
  for (uint32_t r = 0; r < rows; ++r) {
    const double c = rowCosts[r];
    if (!std::isfinite(c) || c < 0)
      return Status::invalidArgument("slab plan: row " + std::to_string(r) + ": cost " + std::to_string(c) +
                                     " is not finite and >= 0");
    prefix[r + 1] = prefix[r] + c;
  }
  if (!(prefix[rows] > 0) || !std::isfinite(prefix[rows]))  // nothing measured: every row alike
    for (uint32_t r = 0; r <= rows; ++r) prefix[r] = r;

  const uint32_t n = slabCount(rows, limits);
  const bool minFits = uint64_t(n) * limits.minRows <= rows;
  const uint32_t minRows = minFits ? limits.minRows : 1;
  std::vector<SlabSpec> slabs;
  uint32_t y0 = 0;
  for (uint32_t k = 1; k <= n; ++k) {
    uint32_t y1 = rows;
    if (k < n) {
      const uint64_t left = n - k;  // slabs after this one
      const uint64_t lo = std::max<uint64_t>(uint64_t(y0) + minRows,
                                             rows > left * limits.maxRows ? rows - left * limits.maxRows : 0);
      const uint64_t hi = std::min<uint64_t>(uint64_t(y0) + limits.maxRows, rows - left * minRows);
      const double ideal = prefix[rows] * double(k) / double(n);
      // The first boundary whose cost so far reaches the ideal, or the one before it if nearer.
      uint64_t r = uint64_t(std::lower_bound(prefix.begin(), prefix.end(), ideal) - prefix.begin());
      if (r > 0 && ideal - prefix[r - 1] <= prefix[r] - ideal) r = r - 1;
      y1 = uint32_t(std::clamp(r, lo, std::max(lo, hi)));
    }
    slabs.push_back(SlabSpec{y0, y1, prefix[y1] - prefix[y0]});
    y0 = y1;
  }
  return slabs;
}

uint32_t slabsForFarm(std::span<const FarmWorker> workers) {
  if (workers.empty()) return 1;
  uint64_t fewest = std::numeric_limits<uint64_t>::max(), total = 0;
  for (const FarmWorker& w : workers) {
    const uint64_t threads = std::max<uint32_t>(w.threads, 1);
    fewest = std::min(fewest, threads);
    total += threads * std::max<uint32_t>(w.maxSlabsInFlight, 1);
  }
  return uint32_t(std::clamp<uint64_t>((total + fewest / 2) / fewest, 1, 4096));
}

}  // namespace slabfarm::master
