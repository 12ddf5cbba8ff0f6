// Histogram (histogram.h).
#include "histogram.h"

#include <algorithm>
#include <utility>

namespace slabfarm::master {

Histogram::Histogram(std::vector<double> upperBounds)
    : bounds_(std::move(upperBounds)), inBucket_(bounds_.size() + 1, 0) {}

void Histogram::observe(double value) {
  // The first bucket whose bound is >= value ("le": less or equal).
  const size_t i = size_t(std::lower_bound(bounds_.begin(), bounds_.end(), value) - bounds_.begin());
  ++inBucket_[i];
  ++count_;
  sum_ += value;
}

std::vector<uint64_t> Histogram::cumulativeCounts() const {
  std::vector<uint64_t> out(bounds_.size());
  uint64_t running = 0;
  for (size_t i = 0; i < bounds_.size(); ++i) out[i] = running += inBucket_[i];
  return out;
}

}  // namespace slabfarm::master
