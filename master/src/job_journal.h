// JobJournal: the master's durable book in its spool folder (docs/master.md, "The journal"):
// an SQLite database `<spool>/journal.sqlite` (WAL, synchronous=FULL, schema version in
// PRAGMA user_version) with the jobs as submitted, the frames written or failed and the slabs
// whose result was accepted, and the accepted results themselves as files
// `<spool>/results/<job>/<frame>_<y0>.slab` (slab_result_file.h). A master started again on
// the same spool reads it back with load() and resumes (journal_replay.h).
//
// Durability: every call that changes the book is one transaction, committed (and with
// synchronous=FULL fsynced) before it returns OK; slabDone() writes and fsyncs the result file
// and its folder before the row that says it is there. The database is opened in exclusive
// locking mode: a second master on the same spool is refused at open.
// Ended jobs keep their rows and last status (keepEnded), the most recent kEndedJobsKept.
// Errors: one line naming the database or file and the step ("<spool>/journal.sqlite: insert
// of job j3: disk I/O error"); a damaged database or one of a newer schema fails open().
// Ownership: owns the sqlite3 connection. Thread contract: one thread at a time (the master's
// journal writer thread, journal_writer.h, after bind()'s resume; the connection is opened
// without SQLite's own mutexes). The path functions are pure: any thread.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <zmq.hpp>

#include "slab_key.h"
#include "slab_result_file.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

struct sqlite3;

namespace slabfarm::master {

// A job's state in the journal: active until it ended one way or another.
enum class JournalJobState { kActive, kDone, kFailed, kCancelled };
const char* journalJobStateName(JournalJobState s);  // "active", "done", "failed", "cancelled"

struct JournalJob {
  std::string id;
  uint64_t number = 0;  // the N of "jN": submission order
  v1::JobSubmit submit;
  JournalJobState state = JournalJobState::kActive;
  std::string error;
  std::string owner;  // the submitting key's name (docs/keys.md); "" without keys or from an older journal
};

struct JournalFrame {
  std::string job;
  int32_t frame = 0;
  bool written = false;  // else failed
  std::string output;    // the path written
  std::string error;     // why it failed
};

struct JournalSlab {
  SlabKey key;
  uint32_t y0 = 0, y1 = 0;
  std::filesystem::path file;
  SlabResultFileInfo info;
};

struct JournalContents {
  std::vector<JournalJob> jobs;  // by number
  std::vector<JournalFrame> frames;
  std::vector<JournalSlab> slabs;  // accepted results of frames not yet written
  std::map<std::string, v1::JobStatus> endedStatus;  // job -> its last status (keepEnded)
};

class JobJournal {
 public:
  static constexpr int kSchemaVersion = 1;
  // How many ended jobs a journal keeps for `status` after a restart (docs/master.md).
  static constexpr size_t kEndedJobsKept = 500;

  // Opens (creates) `<spool>/journal.sqlite`. Errors: cannot open or create, damaged, a newer
  // schema, another master holds it.
  static Result<std::unique_ptr<JobJournal>> open(const std::filesystem::path& spool);
  ~JobJournal();
  JobJournal(const JobJournal&) = delete;
  JobJournal& operator=(const JobJournal&) = delete;

  const std::filesystem::path& databasePath() const { return dbPath_; }
  std::filesystem::path resultsFolder() const { return spool_ / "results"; }
  std::filesystem::path resultPath(const SlabKey& key, uint32_t y0) const;
  // The file of one attempt's result (the intake writes it before the scheduler says whether
  // the attempt won, so two attempts of a slab never share a file).
  std::filesystem::path resultPath(const SlabKey& key, uint32_t y0, uint32_t attempt) const;

  // A submitted job, before its id is given to the client. REQUIRES: id "jN", not journaled.
  // `owner`: the key name that submitted it, which a resumed job keeps.
  Status addJob(const std::string& id, const v1::JobSubmit& submit, const std::string& owner = {});
  // An accepted result: the file (durable), then its row. Call before anything else is sent
  // to the worker, so what a worker saw acknowledged is on disk.
  Status slabDone(const SlabKey& key, uint32_t y0, uint32_t y1, const v1::SlabResultHeader& header,
                  const std::vector<zmq::message_t>& payload);
  // The row of an accepted result whose file is already durable (writeSlabResultFile).
  Status slabKept(const SlabKey& key, uint32_t y0, uint32_t y1, const std::filesystem::path& file,
                  const SlabResultFileInfo& info);
  // The frame is on disk under `output`: its row, and its slabs' rows and files go.
  Status frameWritten(const std::string& job, int32_t frame, const std::string& output);
  Status frameFailed(const std::string& job, int32_t frame, std::string_view error);
  // The job ended: its state, and its kept results go (rows and files).
  Status jobEnded(const std::string& job, JournalJobState state, std::string_view error);
  // After jobEnded: the job's last status as the master answers it (state, error, outputs,
  // counters) in `ended_jobs`, so a master started again answers `status` for it. Bounded: the
  // `keep` most recent ended jobs (by number) stay; older ended jobs lose every row (jobs,
  // frames, ended_jobs). Active jobs and the newest job are never dropped, so ids stay unique.
  Status keepEnded(const std::string& job, const v1::JobStatus& status, size_t keep);

  Result<JournalContents> load() const;

 private:
  JobJournal(std::filesystem::path spool, sqlite3* db);
  Status exec(const char* sql, const std::string& step) const;
  Status fail(const std::string& step) const;  // the connection's last error, named
  void removeResults(const std::filesystem::path& folder, const std::string& prefix) const;

  std::filesystem::path spool_, dbPath_;
  sqlite3* db_ = nullptr;
};

}  // namespace slabfarm::master
