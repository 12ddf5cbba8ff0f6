// Clock: where the master's scheduler reads the time, so that tests and simulations drive it by
// hand. SteadyClock is the real one (std::chrono::steady_clock: never jumps with the wall
// clock); FakeClock only moves when told to.
//
// Ownership: whoever takes a `const Clock&` (the Scheduler) borrows it; it must outlive them.
// Thread contract: SteadyClock is stateless. FakeClock is not synchronised: set and read it from
// one thread.
#pragma once

#include <chrono>

namespace slabfarm::master {

struct Clock {
  using time_point = std::chrono::steady_clock::time_point;
  using duration = std::chrono::steady_clock::duration;
  virtual ~Clock() = default;
  virtual time_point now() const = 0;
};

struct SteadyClock final : Clock {
  time_point now() const override { return std::chrono::steady_clock::now(); }
};

class FakeClock final : public Clock {
 public:
  // Starts an hour past the epoch, so that "now - 3 s" is still a valid, later time point.
  FakeClock() : now_(time_point{} + std::chrono::hours(1)) {}
  time_point now() const override { return now_; }
  void advance(duration d) { now_ += d; }

 private:
  time_point now_;
};

}  // namespace slabfarm::master
