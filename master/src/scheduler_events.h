// Scheduler events: what the scheduler asks its caller (the socket loop) to do or to tell, taken
// in the order they happened with Scheduler::takeEvents().
//
//   CancelSlab     send Cancel{job, frame, slab} to that worker (another attempt won, or the
//                  job was cancelled or failed); its later result is ignored anyway
//   FrameComplete  every slab of the frame has an accepted result: stitch, run Proc, write the
//                  PSD, then call frameWritten or frameFailed
//   JobDone        every frame written
//   JobFailed      the job failed; `error` is one line for the user (job status shows it too)
//   JobCancelled   cancelJob took effect
//   WorkerDied     silent for SchedulerConfig::deadAfter (or said hello again while it had slabs
//                  in flight: it restarted); `requeued` went back to the queue at that moment
//   SlabRequeued   a slab back in the queue after a failure or a refusal; `reason` is one line
//
// Thread contract: plain values.
#pragma once

#include <string>
#include <variant>
#include <vector>

#include "slab_key.h"

namespace slabfarm::master {

struct CancelSlab {
  std::string worker;
  SlabKey slab;
  uint32_t attempt = 0;
};
struct FrameComplete {
  std::string job;
  int32_t frame = 0;
};
struct JobDone {
  std::string job;
};
struct JobFailed {
  std::string job;
  std::string error;
};
struct JobCancelled {
  std::string job;
};
struct WorkerDied {
  std::string worker;
  std::vector<SlabKey> requeued;  // slabs it had in flight that nobody else was rendering
};
struct SlabRequeued {
  SlabKey slab;
  std::string reason;
};

using Event = std::variant<CancelSlab, FrameComplete, JobDone, JobFailed, JobCancelled, WorkerDied, SlabRequeued>;

}  // namespace slabfarm::master
