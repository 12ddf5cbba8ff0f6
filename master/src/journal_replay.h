// Journal replay: what a master started again on its spool resumes, computed from the
// journal's contents alone (job_journal.h; docs/master.md, "The journal"). A pure function, so
// a test states every case without a socket: jobs still active come back with their submit,
// the frames already written (never written or touched again) and the accepted slabs of the
// other frames (their result files); the slabs in flight at the crash are simply not there,
// so they are queued again. Jobs that ended, or whose frame failed (the crash came before the
// job's end was journaled), are not resumed; their ids stay taken, and their last status is
// what the restarted master answers for them (endedStatus).
// Also: the stray temporary files (AtomicFile's ".NAME.tmp-XXXXXX") a crash leaves in a folder.
//
// Thread contract: pure functions (strayTemporaries reads folders).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "job_journal.h"

namespace slabfarm::master {

struct ResumedJob {
  std::string id;
  v1::JobSubmit submit;
  std::map<int32_t, std::string> written;  // frame -> output path
  std::vector<JournalSlab> done;           // accepted slabs of frames not written
  std::string owner;                       // the submitting key's name: the job keeps it
};

struct ResumePlan {
  std::vector<ResumedJob> jobs;  // submission order
  uint64_t nextJob = 1;          // the N of the next new job's "jN"
  std::vector<std::string> notResumed;  // "j2: done", ... for the log
  std::vector<v1::JobStatus> ended;     // the jobs not resumed, as `status` answers them
};

ResumePlan planResume(const JournalContents& journal);

// What `status` answers for a journaled job that is not resumed: the status kept at its end
// (JobJournal::keepEnded) or, for one that ended without it (a crash between its end and that
// row, a job that could not be resumed, a failed frame with the job's end not journaled), the
// journal's own rows: its state and error, its written frames as outputs (frame order), the
// number of frames from its settings; slab counters 0 (not known).
v1::JobStatus endedStatus(const JournalJob& job, const std::vector<const JournalFrame*>& frames,
                          const JournalContents& journal);

// The files directly in `folder` named like AtomicFile's temporaries (".NAME.tmp-XXXXXX").
std::vector<std::filesystem::path> strayTemporaries(const std::filesystem::path& folder);
// The same through the whole tree under `folder`.
std::vector<std::filesystem::path> strayTemporariesUnder(const std::filesystem::path& folder);

}  // namespace slabfarm::master
