// FrameWriterQueue: the master's background frame writer — one dedicated thread that runs the
// frame writes the socket loop hands it (shader files, Proc phase, PSD/EXR: seconds for a big
// frame), one at a time in the order given, so the loop keeps answering requests and
// heartbeats meanwhile (docs/master.md, "The socket loop"). A write is a self-contained
// closure: the loop has already taken the frame's slabs out of the job's assembler, so the
// writer shares nothing with the loop but the job's shaders, which only writes touch until the
// job ends. Finished writes come back as values the loop drains without blocking.
//
// Why one thread of its own, not the shared ThreadPool: ThreadPool::Task::wait() runs a task
// not yet started on the waiting thread, which would put a write back on the loop; and one
// thread makes the bound and the per-job serial order of Proc calls (ShaderSet is not
// thread-safe) hold by construction. The writes themselves still use the shared pool for
// their parallel steps.
//
// Bound: one write in flight. Further writes wait in the queue; they hold only the slabs the
// assembler held before, so the extra memory is that of the one frame being assembled.
//
// Ownership: owns the writer thread and the queued closures (and whatever they capture).
// Thread contract: every member from one thread (the socket loop's); the closures run on the
// writer thread. The destructor does what stop() does.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "slabfarm/status.h"

namespace slabfarm::master {

struct FrameWrite {
  std::string job;
  int32_t frame = 0;
  std::function<Result<std::string>()> write;  // on the writer thread: the written path
};

struct FrameWritten {
  std::string job;
  int32_t frame = 0;
  Result<std::string> path = Status::cancelled("not written");
  double seconds = 0;  // the write's own time (wire_traffic.h's assemblySeconds)
};

class FrameWriterQueue {
 public:
  FrameWriterQueue() = default;
  ~FrameWriterQueue();
  FrameWriterQueue(const FrameWriterQueue&) = delete;
  FrameWriterQueue& operator=(const FrameWriterQueue&) = delete;

  // Queues a write behind the others (the thread starts on the first).
  void submit(FrameWrite w);
  // The writes finished since the last call, in the order they ran; never blocks.
  std::vector<FrameWritten> takeFinished();
  // Writes queued, running or finished but not taken: the loop polls briefly while any are.
  std::size_t pending() const;
  // Waits for the write in flight (a frame is never left half-written), drops the queued ones
  // not started and returns them; the finished stay for takeFinished(). No submit() after.
  std::vector<FrameWrite> stop();

 private:
  void serve();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<FrameWrite> queue_;
  std::vector<FrameWritten> finished_;
  bool running_ = false;  // a write is in flight
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace slabfarm::master
