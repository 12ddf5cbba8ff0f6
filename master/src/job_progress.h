// JobProgress: what the master measured of one job's slabs and frames, beside the scheduler's
// book (job_state.h): each slab's rows, the worker whose result won and its render time, each
// frame's assembly time. The HTTP side shows it (docs/api.md, /api/v1/jobs/ID): while the job
// runs, slab and frame states come from the live book (waiting, running on which worker,
// done); once it ended, the book has dropped its frames and this record is what is left.
//
// Ownership: each JobRecord (master_loop.h) holds its job's JobProgress by value.
// Thread contract: not synchronised; the loop records and builds the snapshot's messages.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "job_spec.h"
#include "job_state.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::master {

class JobProgress {
 public:
  // The job's frames and slabs as scheduled (the cut by cost already applied).
  void lay(const JobSpec& spec);
  // A slab's result was accepted (renderSeconds 0: not known, e.g. kept before a restart).
  void slabDone(int32_t frame, uint32_t slab, const std::string& worker, double renderSeconds);
  void frameWritten(int32_t frame, double assemblySeconds);

  // `out.frames`, from the live `book` where it still has the frame, else from this record. A
  // job whose state is DONE shows every slab done and every frame written.
  void fill(v1::JobStatus& out, const JobState* book) const;

 private:
  struct Slab {
    uint32_t y0 = 0, y1 = 0;
    bool done = false;
    std::string worker;
    double seconds = 0;
  };
  struct Frame {
    int32_t number = 0;
    std::vector<Slab> slabs;
    bool written = false;
    double assemblySeconds = 0;
  };
  Slab* slab(int32_t frame, uint32_t index);

  std::vector<Frame> frames_;
  std::unordered_map<int32_t, size_t> index_;
};

}  // namespace slabfarm::master
