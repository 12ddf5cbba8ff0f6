// SlabCutFile: a job's cut by cost kept beside its results in the spool
// (`<spool>/results/<job>/cut`, docs/slab-planning.md), so that a master started again on its
// journal cuts the job's frames where the first run did and keeps the slabs it had accepted
// (a new probe would cut elsewhere, and the farm it sees at a restart is empty). The journal
// removes the folder, and so the file, when the job ends or is not resumed.
//
// Format: the line "slabfarm slab cut 1", then one line "y0 y1 cost" per slab, top to bottom.
// Errors: one line naming the file and what is wrong ("...cut: line 3: rows 40-30: ...").
// Thread contract: pure functions of their arguments and the file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "job_spec.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

// Written through AtomicFile (temporary name, fsync, rename); the folder is created.
Status writeSlabCut(const std::filesystem::path& file, const std::vector<SlabSpec>& slabs);

// The cut, checked: slabs non-empty, contiguous from row 0 to `height`, costs finite and >= 0,
// at most `height` of them (so the file's size is bounded before it is read).
Result<std::vector<SlabSpec>> readSlabCut(const std::filesystem::path& file, uint32_t height);

}  // namespace slabfarm::master
