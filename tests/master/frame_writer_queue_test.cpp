// FrameWriterQueue: writes run off the caller's thread, one at a time in the order given;
// finished ones come back without blocking; stop() waits for the write in flight and drops the
// queued ones.
#include "frame_writer_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <future>
#include <thread>

namespace slabfarm::master {
namespace {

using namespace std::chrono_literals;

std::vector<FrameWritten> waitFor(FrameWriterQueue& q, size_t n) {
  std::vector<FrameWritten> all;
  for (int i = 0; i < 1000 && all.size() < n; ++i) {
    for (FrameWritten& w : q.takeFinished()) all.push_back(std::move(w));
    if (all.size() < n) std::this_thread::sleep_for(5ms);
  }
  return all;
}

TEST(FrameWriterQueue, RunsWritesOneAtATimeInOrderOffTheCallersThread) {
  FrameWriterQueue q;
  std::atomic<int> running{0}, most{0};
  const std::thread::id caller = std::this_thread::get_id();
  std::atomic<bool> onCaller{false};
  for (int f = 0; f < 5; ++f) {
    q.submit({"j1", f, [&, f]() -> Result<std::string> {
                if (std::this_thread::get_id() == caller) onCaller = true;
                most = std::max(most.load(), ++running);
                std::this_thread::sleep_for(2ms);
                --running;
                if (f == 3) return Status::ioError("disk full");
                return "frame" + std::to_string(f);
              }});
  }
  const std::vector<FrameWritten> done = waitFor(q, 5);
  ASSERT_EQ(done.size(), 5u);
  for (int f = 0; f < 5; ++f) {
    EXPECT_EQ(done[f].frame, f);
    EXPECT_EQ(done[f].path.ok(), f != 3);
  }
  EXPECT_EQ(done[3].path.status().message(), "disk full");
  EXPECT_EQ(most.load(), 1);
  EXPECT_FALSE(onCaller.load());
  EXPECT_EQ(q.pending(), 0u);
}

TEST(FrameWriterQueue, StopWaitsForTheWriteInFlightAndDropsTheQueued) {
  FrameWriterQueue q;
  std::promise<void> entered, release;
  std::shared_future<void> released = release.get_future().share();
  std::atomic<bool> firstFinished{false}, secondRan{false};
  q.submit({"j1", 1, [&]() -> Result<std::string> {
              entered.set_value();
              released.wait();
              firstFinished = true;
              return std::string("one");
            }});
  q.submit({"j1", 2, [&]() -> Result<std::string> {
              secondRan = true;
              return std::string("two");
            }});
  entered.get_future().wait();
  EXPECT_EQ(q.pending(), 2u);
  EXPECT_TRUE(q.takeFinished().empty());  // never blocks on the write in flight
  std::thread releaser([&] {
    std::this_thread::sleep_for(50ms);
    release.set_value();
  });
  const std::vector<FrameWrite> dropped = q.stop();
  releaser.join();
  EXPECT_TRUE(firstFinished.load());  // stop() returned only after it
  ASSERT_EQ(dropped.size(), 1u);
  EXPECT_EQ(dropped[0].frame, 2);
  EXPECT_FALSE(secondRan.load());
  const std::vector<FrameWritten> done = q.takeFinished();
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].path.value(), "one");
}

}  // namespace
}  // namespace slabfarm::master
