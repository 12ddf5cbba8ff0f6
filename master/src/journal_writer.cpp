// JournalWriter (see journal_writer.h).
#include "journal_writer.h"

#include <exception>
#include <string>

namespace slabfarm::master {
namespace {

// A change that throws (a stray bad_alloc) is a failed change: the master lives.
Status write(const JournalWriter::Change& change, JobJournal& journal) {
  try {
    return change(journal);
  } catch (const std::exception& e) {
    return Status::ioError(std::string("journal: ") + e.what());
  }
}

}  // namespace

void JournalWriter::submit(Change change, Committed then) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopping_) {  // the thread is gone: the journal is this thread's again
    committed_.emplace_back(write(change, journal_), std::move(then));
    return;
  }
  queue_.emplace_back(std::move(change), std::move(then));
  if (!thread_.joinable()) thread_ = std::thread([this] { serve(); });
  wake_.notify_one();
}

void JournalWriter::drain() {
  std::vector<std::pair<Status, Committed>> done;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done.swap(committed_);
  }
  for (auto& [status, then] : done)
    if (then) then(status);
}

std::size_t JournalWriter::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size() + (writing_ ? 1 : 0) + committed_.size();
}

void JournalWriter::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    wake_.notify_one();
  }
  if (thread_.joinable()) thread_.join();  // it empties the queue first
}

void JournalWriter::serve() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, everything written
    std::pair<Change, Committed> next = std::move(queue_.front());
    queue_.pop_front();
    writing_ = true;
    lock.unlock();
    if (beforeEach_) beforeEach_();
    Status st = write(next.first, journal_);
    next.first = nullptr;
    lock.lock();
    writing_ = false;
    committed_.emplace_back(std::move(st), std::move(next.second));
  }
}

}  // namespace slabfarm::master
