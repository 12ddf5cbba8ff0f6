// Helpers for the scheduler tests: a scheduler on a fake clock, job specs from slab costs,
// workers that say hello and ask for work, and event filters.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "scheduler.h"

namespace slabfarm::master::testing {

using namespace std::chrono_literals;

constexpr uint32_t kRowsPerSlab = 16;

// One frame per entry: {frame number, slab costs top to bottom}; slabs of kRowsPerSlab rows.
inline JobSpec makeSpec(int32_t priority, const std::vector<std::pair<int32_t, std::vector<double>>>& frames,
                        std::vector<ShaderIdentity> shaders = {}) {
  JobSpec spec;
  spec.priority = priority;
  spec.shaders = std::move(shaders);
  for (const auto& [number, costs] : frames) {
    FrameSpec f;
    f.frame = number;
    for (size_t i = 0; i < costs.size(); ++i)
      f.slabs.push_back({uint32_t(i) * kRowsPerSlab, uint32_t(i + 1) * kRowsPerSlab, costs[i]});
    spec.frames.push_back(std::move(f));
  }
  return spec;
}

inline ShaderIdentity shader(const std::string& name, uint8_t firstByte) {
  ShaderIdentity s{name, {}, {}};
  s.sha256[0] = firstByte;
  return s;
}

template <class T>
std::vector<T> eventsOf(const std::vector<Event>& events) {
  std::vector<T> out;
  for (const Event& e : events)
    if (const T* t = std::get_if<T>(&e)) out.push_back(*t);
  return out;
}

class SchedulerTest : public ::testing::Test {
 protected:
  explicit SchedulerTest(SchedulerConfig config = {}) : sched(clock, config) {}

  std::string submit(const JobSpec& spec) {
    Result<std::string> id = sched.submit(spec);
    EXPECT_TRUE(id.ok()) << id.status().message();
    return id.ok() ? id.value() : std::string();
  }
  // Hello, then a WorkRequest for `credits`.
  void addWorker(const std::string& id, uint32_t credits = 1, std::vector<ShaderIdentity> shaders = {},
                 uint32_t maxInFlight = 0) {
    ASSERT_TRUE(sched.hello({id, 4, maxInFlight, std::move(shaders)}).isOk());
    if (credits) {
      ASSERT_TRUE(sched.requestWork(id, credits));
    }
  }
  // Asks for one slab for `worker` and returns the only assignment dispatch makes.
  Assignment next(const std::string& worker) {
    EXPECT_TRUE(sched.requestWork(worker, 1));
    std::vector<Assignment> a = sched.dispatch();
    EXPECT_EQ(a.size(), 1u);
    return a.empty() ? Assignment{} : a[0];
  }
  void expectConsistent() {
    Status s = sched.checkConsistency();
    EXPECT_TRUE(s.isOk()) << s.message();
  }

  FakeClock clock;
  Scheduler sched;
};

}  // namespace slabfarm::master::testing
