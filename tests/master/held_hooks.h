// Test support for the "never deaf" tests: a hook (MasterOptions::before...) that holds its
// thread until the test releases it, the master's log lines, and the checks that the loop still
// answers meanwhile.
// Thread contract: HeldWrites is used from the test's thread and the held thread (locked); the
// rest from the test's thread.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "running_master.h"

namespace slabfarm::master {

using namespace std::chrono_literals;

// Frame writes (MasterOptions::beforeFrameWrite) or results at the intake
// (beforeResultIntake) held on their thread until the test releases them, and the master's
// log lines.
class HeldWrites {
 public:
  void hook(MasterOptions& o) {
    o.beforeFrameWrite = [this](const std::string&, int32_t) { hold(); };
    logTo(o);
  }
  void hookJournal(MasterOptions& o) {
    o.beforeJournalWrite = [this] { hold(); };
    logTo(o);
  }
  void hookIntake(MasterOptions& o) {
    o.beforeResultIntake = [this](const std::string&, int32_t) { hold(); };
    logTo(o);
  }
  // The off-loop lane's steps (off_loop_lane.h): one of the hooks below, `which` names it.
  void hookLane(MasterOptions& o, std::function<void()> MasterOptions::*which) {
    o.*which = [this] { hold(); };
    logTo(o);
  }
  void hold() {
    std::unique_lock<std::mutex> lock(mutex_);
    ++entered_;
    changed_.notify_all();
    changed_.wait(lock, [this] { return released_; });
  }
  void logTo(MasterOptions& o) {
    o.log = [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex_);
      log_.push_back(line);
    };
  }
  bool waitEntered(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(lock, timeout, [this] { return entered_ > 0; });
  }
  void release() {
    std::lock_guard<std::mutex> lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }
  // The index of the first log line containing `text`, or -1.
  int logged(const std::string& text) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (size_t i = 0; i < log_.size(); ++i)
      if (log_[i].find(text) != std::string::npos) return int(i);
    return -1;
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  int entered_ = 0;
  bool released_ = false;
  std::vector<std::string> log_;
};

// Declared after the master: releases the held write before the master's stop waits for it,
// whatever assertion ended the test.
struct ReleaseAtEnd {
  HeldWrites& held;
  ~ReleaseAtEnd() { held.release(); }
};

// The round trip of one request, or -1 ms when no reply of that body came within 1 s.
inline std::chrono::milliseconds roundTrip(Peer& peer, proto::WireMessage&& ask, v1::Envelope::BodyCase body) {
  const auto t0 = std::chrono::steady_clock::now();
  peer.send(std::move(ask));
  if (!peer.next(body)) return -1ms;
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0);
}

// A status request is answered within 200 ms (`during` says while what).
inline void expectStatusAnsweredSoon(Peer& client, const std::string& job, const std::string& during) {
  proto::WireMessage ask;
  ask.envelope.mutable_status_request()->set_job_id(job);
  const auto t = roundTrip(client, std::move(ask), v1::Envelope::kStatus);
  EXPECT_GE(t.count(), 0) << "no status reply while " << during;
  EXPECT_LE(t, 200ms);
}

// While something is held off the loop: `status` is answered within 200 ms five times, and the
// master's heartbeats (MasterOptions::heartbeat 100 ms) keep reaching `worker` (which said
// hello) at most 300 ms apart.
inline void expectServingWhileHeld(Peer& client, Peer& worker, const std::string& during) {
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    expectStatusAnsweredSoon(client, "", during);
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  std::chrono::milliseconds longest{0};
  int beats = 0;
  while (std::chrono::steady_clock::now() - t0 < 600ms) {
    proto::WireMessage beat;  // the worker's own heartbeat: it stays alive
    beat.envelope.mutable_heartbeat();
    worker.send(std::move(beat));
    if (!worker.next(v1::Envelope::kHeartbeat)) break;
    const auto now = std::chrono::steady_clock::now();
    longest = std::max(longest, std::chrono::duration_cast<std::chrono::milliseconds>(now - last));
    last = now;
    ++beats;
  }
  EXPECT_GE(beats, 3) << "the master's heartbeats stopped while " << during;
  EXPECT_LE(longest, 300ms) << during;
}

}  // namespace slabfarm::master
