// FrameWriterQueue (see frame_writer_queue.h).
#include "frame_writer_queue.h"

#include <chrono>
#include <exception>
#include <iterator>

namespace slabfarm::master {

FrameWriterQueue::~FrameWriterQueue() { (void)stop(); }

void FrameWriterQueue::submit(FrameWrite w) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopping_) return;
  queue_.push_back(std::move(w));
  if (!thread_.joinable()) thread_ = std::thread([this] { serve(); });
  wake_.notify_one();
}

std::vector<FrameWritten> FrameWriterQueue::takeFinished() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<FrameWritten> out;
  out.swap(finished_);
  return out;
}

std::size_t FrameWriterQueue::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size() + (running_ ? 1 : 0) + finished_.size();
}

std::vector<FrameWrite> FrameWriterQueue::stop() {
  std::vector<FrameWrite> dropped;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    dropped.assign(std::make_move_iterator(queue_.begin()), std::make_move_iterator(queue_.end()));
    queue_.clear();
    wake_.notify_one();
  }
  if (thread_.joinable()) thread_.join();  // the write in flight ends first
  return dropped;
}

void FrameWriterQueue::serve() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, nothing left to start
    FrameWrite w = std::move(queue_.front());
    queue_.pop_front();
    running_ = true;
    lock.unlock();
    FrameWritten done;
    done.job = w.job;
    done.frame = w.frame;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      done.path = w.write();
    } catch (const std::exception& e) {  // a stray bad_alloc: the frame fails, the master lives
      done.path = Status::ioError(std::string("frame write: ") + e.what());
    } catch (...) {
      done.path = Status::ioError("frame write: unknown exception");
    }
    done.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    w = FrameWrite{};  // what the closure captured (the frame's slabs) goes before the next
    lock.lock();
    running_ = false;
    finished_.push_back(std::move(done));
  }
}

}  // namespace slabfarm::master
