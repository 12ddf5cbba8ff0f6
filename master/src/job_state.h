// JobState: the scheduler's book of one job — per frame its slabs, each slab's attempts, the
// queue of slabs waiting for a worker (costliest first, re-queued ones in front), and the
// counters that job status shows. The rules (who gets what, when a frame fails) live in the
// Scheduler; this file only keeps the book straight.
//
// Ownership: the Scheduler owns every JobState. Once a job ends (done, failed, cancelled) its
// frames are dropped and only the counters stay: status queries still answer, results for it
// are unknown.
// Thread contract: not synchronised; used by the Scheduler's one thread.
#pragma once

#include <cstdint>
#include <deque>
#include <set>
#include <string>
#include <unordered_map>
#include <vector>

#include "job_spec.h"
#include "slab_key.h"

namespace slabfarm::master {

enum class AttemptState {
  kRunning,    // assigned, no word yet
  kWon,        // its result was accepted
  kFailed,     // the worker reported an error
  kRefused,    // the worker refused the job
  kLost,       // the worker died or restarted; a late result may still win
  kCancelled,  // another attempt won, or the job ended
};

struct Attempt {
  uint32_t number = 0;   // 1, 2, ... per slab
  std::string worker;
  uint64_t order = 0;    // global assignment order: "oldest in flight" = smallest
  AttemptState state = AttemptState::kRunning;
};

struct SlabState {
  SlabSpec spec;
  bool done = false;
  bool queued = false;
  std::vector<Attempt> attempts;   // attempt n at index n-1
  std::set<std::string> failedOn;  // workers that reported a failure: never given it again
  std::string lastError;

  uint32_t running() const;
  Attempt* attempt(uint32_t number);
  const Attempt* attempt(uint32_t number) const;
  const Attempt* oldestRunning() const;
};

enum class FrameStage {
  kRendering,  // some slab not accepted yet
  kComplete,   // every slab accepted, FrameComplete sent: the caller assembles it
  kWritten,    // frameWritten
};

struct FrameState {
  int32_t number = 0;
  std::vector<SlabState> slabs;
  std::deque<uint32_t> queue;  // slab indices waiting for a worker
  uint32_t slabsDone = 0;
  FrameStage stage = FrameStage::kRendering;

  // Puts slabs at the front of the queue, the costliest of them first, and returns those it
  // queued in queue order. Skips done, queued and running slabs (a slab with a live attempt
  // needs no second copy in the queue).
  std::vector<uint32_t> requeueFront(std::vector<uint32_t> indices);
  // Takes a slab out of the queue (it was assigned, or a late result made it done).
  void unqueue(uint32_t index);
};

enum class JobPhase { kQueued, kRunning, kDone, kFailed, kCancelled };
const char* jobPhaseName(JobPhase p);  // "queued", "running", "done", "failed", "cancelled"

struct JobState {
  std::string id;
  uint64_t order = 0;  // submission order: FIFO among equal priorities
  int32_t priority = 0;
  std::vector<ShaderIdentity> shaders;
  std::vector<FrameState> frames;  // in the spec's order
  std::unordered_map<int32_t, size_t> frameIndex;
  std::set<std::string> refusedBy;
  JobPhase phase = JobPhase::kQueued;
  std::string error;
  uint64_t slabsTotal = 0, slabsDone = 0;
  uint32_t framesTotal = 0, framesWritten = 0;

  // Builds the book of a validated spec: every slab queued, costliest first (then row order).
  static JobState fromSpec(std::string id, uint64_t order, const JobSpec& spec);

  bool finished() const { return phase == JobPhase::kDone || phase == JobPhase::kFailed || phase == JobPhase::kCancelled; }
  FrameState* frame(int32_t number);
  const FrameState* frame(int32_t number) const;
  SlabState* slab(const SlabKey& key);
  const SlabState* slab(const SlabKey& key) const;
  // Drops the frames (after the job ended): the counters stay.
  void dropFrames();
};

}  // namespace slabfarm::master
