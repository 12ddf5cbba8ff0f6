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

std::vector<double> guidedShares(uint32_t slots, double tailShare, uint32_t rows, uint32_t minRows) {
  slots = std::max<uint32_t>(slots, 1);
  const std::vector<double> equal(slots, 1.0 / slots);
  if (!(tailShare > 0 && tailShare < 1) || rows == 0) return equal;
  // A small slab under minRows rows at flat cost would be widened by the row limits anyway.
  const double floorShare = double(std::max<uint32_t>(minRows, 1)) / rows;
  auto roomFor = [&](size_t slabs) { return uint64_t(slabs) * std::max<uint32_t>(minRows, 1) <= rows; };
  std::vector<double> shares(slots, (1 - tailShare) / slots);
  double left = tailShare;
  for (uint32_t batch = 1; batch < kMaxTailBatches; ++batch) {
    const double half = left / 2 / slots;
    if (half < floorShare || !roomFor(shares.size() + 2 * size_t(slots))) break;
    shares.insert(shares.end(), slots, half);
    left /= 2;
  }
  if (left / slots < floorShare || !roomFor(shares.size() + slots)) return equal;
  shares.insert(shares.end(), slots, left / slots);
  return shares;
}

Result<std::vector<SlabSpec>> planSlabs(std::span<const double> rowCosts, const SlabPlanLimits& limits) {
  if (rowCosts.empty()) return Status::invalidArgument("slab plan: no rows");
  if (limits.targetSlabs == 0 || limits.minRows == 0 || limits.maxRows == 0)
    return Status::invalidArgument("slab plan: targetSlabs, minRows and maxRows must be at least 1");
  if (limits.minRows > limits.maxRows)
    return Status::invalidArgument("slab plan: minRows " + std::to_string(limits.minRows) + " > maxRows " +
                                   std::to_string(limits.maxRows));
  if (!(limits.tailShare >= 0 && limits.tailShare < 1))
    return Status::invalidArgument("slab plan: tailShare " + std::to_string(limits.tailShare) + " is not in [0, 1)");
  if (!(limits.flatShare >= 0 && limits.flatShare <= 1))
    return Status::invalidArgument("slab plan: flatShare " + std::to_string(limits.flatShare) + " is not in [0, 1]");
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
  if (limits.flatShare > 0) {  // the same total, flatShare of it spread evenly over the rows
    const double total = prefix[rows], perRow = total / rows;
    for (uint32_t r = 0; r <= rows; ++r) prefix[r] = (1 - limits.flatShare) * prefix[r] + limits.flatShare * perRow * r;
  }

  const uint32_t count = slabCount(rows, limits);
  // A count the row limits changed is kept as equal slabs: they have no room for a tail.
  const std::vector<double> shares = count == limits.targetSlabs
                                         ? guidedShares(count, limits.tailShare, rows, limits.minRows)
                                         : std::vector<double>(count, 1.0 / count);
  const uint32_t n = uint32_t(shares.size());
  const bool minFits = uint64_t(n) * limits.minRows <= rows;
  const uint32_t minRows = minFits ? limits.minRows : 1;
  std::vector<SlabSpec> slabs;
  uint32_t y0 = 0;
  double sharesSoFar = 0;
  for (uint32_t k = 1; k <= n; ++k) {
    sharesSoFar += shares[k - 1];
    uint32_t y1 = rows;
    if (k < n) {
      const uint64_t left = n - k;  // slabs after this one
      const uint64_t lo = std::max<uint64_t>(uint64_t(y0) + minRows,
                                             rows > left * limits.maxRows ? rows - left * limits.maxRows : 0);
      const uint64_t hi = std::min<uint64_t>(uint64_t(y0) + limits.maxRows, rows - left * minRows);
      const double ideal = prefix[rows] * sharesSoFar;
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
