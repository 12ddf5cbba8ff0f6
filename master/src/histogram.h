// Histogram: observations counted into fixed buckets (upper bounds, ascending), with their sum
// and count: what a Prometheus histogram exposes (prometheus_text.h). The master keeps one per
// measured time (slab render, frame assembly: master_metrics.h); the loop observes, and the HTTP
// side reads a copy in the published snapshot.
// Thread contract: a plain value; not synchronised.
#pragma once

#include <cstdint>
#include <vector>

namespace slabfarm::master {

class Histogram {
 public:
  // `upperBounds` ascending, finite; the +Inf bucket is implicit (it is the count).
  explicit Histogram(std::vector<double> upperBounds);

  void observe(double value);

  const std::vector<double>& upperBounds() const { return bounds_; }
  // Observations <= upperBounds()[i], cumulative as the exposition format wants them.
  std::vector<uint64_t> cumulativeCounts() const;
  uint64_t count() const { return count_; }
  double sum() const { return sum_; }

 private:
  std::vector<double> bounds_;
  std::vector<uint64_t> inBucket_;  // per bucket, not cumulative (the last: above every bound)
  uint64_t count_ = 0;
  double sum_ = 0;
};

}  // namespace slabfarm::master
