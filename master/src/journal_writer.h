// JournalWriter: the journal's one writer thread (docs/master.md, "The journal"). The socket
// loop hands it each change of the book (a job submitted, a slab's row, a frame written or
// failed, a job's end) as a closure over the JobJournal, with what the loop does once it is
// committed: reply to the submit, let the worker's next assignment go, say "wrote" and tell the
// scheduler. Changes commit one at a time in the order given, so the journal's own order
// (a job's row before its slabs' rows, a frame's row before its job's end) is the loop's order;
// the loop runs the continuations, in the same order, when it drains the committed ones.
//
// Bound: the queue holds what the loop handed it and has not seen committed. It needs no cap of
// its own: each worker has at most one result row pending (its work requests wait for it), and
// submits, frames and job ends are few; each entry is a few hundred bytes.
//
// Ownership: borrows the JobJournal (it must outlive the writer); owns the thread and the
// queued closures. Thread contract: every member from one thread (the socket loop's); the
// journal is used only on the writer thread once the first change was submitted, and on the
// caller's thread again after stop() (later changes are written inline). JobJournal itself
// stays a plain single-threaded class, testable without threads.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "job_journal.h"

namespace slabfarm::master {

class JournalWriter {
 public:
  using Change = std::function<Status(JobJournal&)>;        // on the writer thread
  using Committed = std::function<void(const Status&)>;     // on the loop, once it committed

  // `beforeEach` (tests only) runs on the writer thread before each change.
  explicit JournalWriter(JobJournal& journal, std::function<void()> beforeEach = {})
      : journal_(journal), beforeEach_(std::move(beforeEach)) {}
  ~JournalWriter() { stop(); }
  JournalWriter(const JournalWriter&) = delete;
  JournalWriter& operator=(const JournalWriter&) = delete;

  // Queues a change behind the others (the thread starts on the first); after stop(), writes it
  // on the caller's thread. `then` runs from drain(), with the change's status.
  void submit(Change change, Committed then = {});
  // Runs the continuations of the changes committed since the last call, in order; never
  // blocks on the disk.
  void drain();
  // Changes queued, being written, or committed and not drained.
  std::size_t pending() const;
  // Writes every queued change (each was promised to someone), then joins the thread; drain()
  // afterwards runs their continuations.
  void stop();

 private:
  void serve();

  JobJournal& journal_;
  const std::function<void()> beforeEach_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::pair<Change, Committed>> queue_;
  std::vector<std::pair<Status, Committed>> committed_;
  bool writing_ = false;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace slabfarm::master
