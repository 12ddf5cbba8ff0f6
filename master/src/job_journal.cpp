// JobJournal (see job_journal.h). SQLite's C API, each change one small transaction.
#include "job_journal.h"

#include <sqlite3.h>

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <system_error>

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

const char* kSchema =
    "CREATE TABLE jobs(id TEXT PRIMARY KEY, number INTEGER NOT NULL UNIQUE, submit BLOB NOT NULL,"
    " state TEXT NOT NULL, error TEXT NOT NULL DEFAULT '');"
    "CREATE TABLE frames(job TEXT NOT NULL, frame INTEGER NOT NULL, state TEXT NOT NULL,"
    " output TEXT NOT NULL DEFAULT '', error TEXT NOT NULL DEFAULT '', PRIMARY KEY(job, frame));"
    "CREATE TABLE slabs(job TEXT NOT NULL, frame INTEGER NOT NULL, slab INTEGER NOT NULL, y0 INTEGER NOT NULL,"
    " y1 INTEGER NOT NULL, file TEXT NOT NULL, size INTEGER NOT NULL, sha256 BLOB NOT NULL,"
    " PRIMARY KEY(job, frame, slab));";

// Added beside schema 1 without a new version: an older master ignores the table (it then
// answers unknown for ended jobs, as it did), and this one creates it on any journal.
const char* kEndedTable =
    "CREATE TABLE IF NOT EXISTS ended_jobs(job TEXT PRIMARY KEY, status BLOB NOT NULL);";

// Added beside schema 1 without a new version, like ended_jobs: a journal of an older master
// gets the column (its jobs owned by "", which only an admin may touch on a keyed master), and
// an older master reading this one names its columns and so never sees it.
const char* kOwnerColumn = "ALTER TABLE jobs ADD COLUMN owner TEXT NOT NULL DEFAULT ''";

// A prepared statement, finalised on scope exit.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) { rc_ = sqlite3_prepare_v2(db, sql, -1, &s_, nullptr); }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  Statement& text(int i, std::string_view v) {
    sqlite3_bind_text(s_, i, v.data(), int(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& blob(int i, const void* p, size_t n) {
    sqlite3_bind_blob(s_, i, p, int(n), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& integer(int i, int64_t v) {
    sqlite3_bind_int64(s_, i, v);
    return *this;
  }
  int step() { return sqlite3_step(s_); }
  std::string columnText(int i) const {
    const unsigned char* p = sqlite3_column_text(s_, i);
    return p ? std::string(reinterpret_cast<const char*>(p), size_t(sqlite3_column_bytes(s_, i))) : std::string();
  }
  std::string columnBlob(int i) const {
    const void* p = sqlite3_column_blob(s_, i);
    return p ? std::string(static_cast<const char*>(p), size_t(sqlite3_column_bytes(s_, i))) : std::string();
  }
  int64_t columnInt(int i) const { return sqlite3_column_int64(s_, i); }

 private:
  sqlite3_stmt* s_ = nullptr;
  int rc_ = SQLITE_ERROR;
};

std::optional<JournalJobState> stateFromName(const std::string& s) {
  for (JournalJobState x : {JournalJobState::kActive, JournalJobState::kDone, JournalJobState::kFailed,
                            JournalJobState::kCancelled})
    if (s == journalJobStateName(x)) return x;
  return std::nullopt;
}

}  // namespace

const char* journalJobStateName(JournalJobState s) {
  switch (s) {
    case JournalJobState::kActive: return "active";
    case JournalJobState::kDone: return "done";
    case JournalJobState::kFailed: return "failed";
    case JournalJobState::kCancelled: return "cancelled";
  }
  return "?";
}

JobJournal::JobJournal(fs::path spool, sqlite3* db) : spool_(std::move(spool)), dbPath_(spool_ / "journal.sqlite"), db_(db) {}

JobJournal::~JobJournal() { sqlite3_close(db_); }

Status JobJournal::fail(const std::string& step) const {
  return Status::ioError(dbPath_.string() + ": " + step + ": " + sqlite3_errmsg(db_));
}

Status JobJournal::exec(const char* sql, const std::string& step) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) == SQLITE_OK) return Status::ok();
  const std::string text = error ? error : sqlite3_errmsg(db_);
  sqlite3_free(error);
  return Status::ioError(dbPath_.string() + ": " + step + ": " + text);
}

Result<std::unique_ptr<JobJournal>> JobJournal::open(const fs::path& spool) {
  std::error_code ec;
  fs::create_directories(spool, ec);
  const fs::path path = spool / "journal.sqlite";
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  std::unique_ptr<JobJournal> j(new JobJournal(spool, db));  // closes db on every return
  if (rc != SQLITE_OK) return j->fail("cannot open");
  // Exclusive locking before WAL: no shared-memory index, and a second master on this spool
  // gets "database is locked" here instead of interleaving its writes with ours.
  if (Status st = j->exec("PRAGMA locking_mode=EXCLUSIVE", "locking mode"); !st.isOk()) return st;
  {
    Statement wal(db, "PRAGMA journal_mode=WAL");
    if (!wal.ok() || wal.step() != SQLITE_ROW) return j->fail("cannot switch to WAL (damaged, or another master holds it?)");
    if (wal.columnText(0) != "wal") return Status::ioError(path.string() + ": cannot switch to WAL: mode " + wal.columnText(0));
  }
  // FULL: the WAL is fsynced at every commit, so an acknowledged result survives a power cut,
  // not only a crash of the process (NORMAL would lose the last commits on power loss).
  if (Status st = j->exec("PRAGMA synchronous=FULL", "synchronous"); !st.isOk()) return st;
  {
    Statement check(db, "PRAGMA quick_check");
    if (!check.ok() || check.step() != SQLITE_ROW) return j->fail("integrity check");
    if (check.columnText(0) != "ok") return Status::corrupt(path.string() + ": damaged: " + check.columnText(0));
  }
  int64_t version = 0;
  {
    Statement v(db, "PRAGMA user_version");
    if (!v.ok() || v.step() != SQLITE_ROW) return j->fail("reading the schema version");
    version = v.columnInt(0);
  }
  if (version > kSchemaVersion)
    return Status::unsupported(path.string() + ": schema version " + std::to_string(version) +
                               " was written by a newer master (this one knows " + std::to_string(kSchemaVersion) + ")");
  if (version == 0) {
    if (Status st = j->exec("BEGIN IMMEDIATE", "creating the schema"); !st.isOk()) return st;
    if (Status st = j->exec(kSchema, "creating the schema"); !st.isOk()) return st;
    if (Status st = j->exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str(), "creating the schema"); !st.isOk())
      return st;
    if (Status st = j->exec("COMMIT", "creating the schema"); !st.isOk()) return st;
  }
  if (Status st = j->exec(kEndedTable, "creating the ended jobs' table"); !st.isOk()) return st;
  bool hasOwner = false;
  {
    Statement columns(db, "PRAGMA table_info(jobs)");
    if (!columns.ok()) return j->fail("reading the jobs' columns");
    while (columns.step() == SQLITE_ROW) hasOwner = hasOwner || columns.columnText(1) == "owner";
  }
  if (!hasOwner)
    if (Status st = j->exec(kOwnerColumn, "adding the jobs' owner column"); !st.isOk()) return st;
  return j;
}

fs::path JobJournal::resultPath(const SlabKey& key, uint32_t y0) const {
  return resultsFolder() / key.job / (std::to_string(key.frame) + "_" + std::to_string(y0) + ".slab");
}

fs::path JobJournal::resultPath(const SlabKey& key, uint32_t y0, uint32_t attempt) const {
  return resultsFolder() / key.job /
         (std::to_string(key.frame) + "_" + std::to_string(y0) + ".a" + std::to_string(attempt) + ".slab");
}

Status JobJournal::addJob(const std::string& id, const v1::JobSubmit& submit, const std::string& owner) {
  const std::string step = "insert of job " + id;
  std::string bytes;
  if (!submit.SerializeToString(&bytes)) return Status::ioError(dbPath_.string() + ": " + step + ": cannot serialise");
  const uint64_t number = id.size() > 1 ? std::strtoull(id.c_str() + 1, nullptr, 10) : 0;
  Statement s(db_, "INSERT INTO jobs(id, number, submit, state, owner) VALUES(?, ?, ?, 'active', ?)");
  if (!s.ok()) return fail(step);
  s.text(1, id).integer(2, int64_t(number)).blob(3, bytes.data(), bytes.size()).text(4, owner);
  if (s.step() != SQLITE_DONE) return fail(step);
  return Status::ok();
}

Status JobJournal::slabDone(const SlabKey& key, uint32_t y0, uint32_t y1, const v1::SlabResultHeader& header,
                            const std::vector<zmq::message_t>& payload) {
  const fs::path file = resultPath(key, y0);
  Result<SlabResultFileInfo> info = writeSlabResultFile(file, header, payload);
  if (!info.ok()) return info.status().withContext("journal of " + describe(key));
  return slabKept(key, y0, y1, file, info.value());
}

Status JobJournal::slabKept(const SlabKey& key, uint32_t y0, uint32_t y1, const fs::path& file,
                            const SlabResultFileInfo& info) {
  const std::string step = "insert of " + describe(key);
  Statement s(db_, "INSERT OR REPLACE INTO slabs(job, frame, slab, y0, y1, file, size, sha256) VALUES(?, ?, ?, ?, ?, ?, ?, ?)");
  if (!s.ok()) return fail(step);
  s.text(1, key.job).integer(2, key.frame).integer(3, key.slab).integer(4, y0).integer(5, y1);
  s.text(6, file.string()).integer(7, int64_t(info.size)).blob(8, info.sha256.data(), info.sha256.size());
  if (s.step() != SQLITE_DONE) return fail(step);
  return Status::ok();
}

// Files after rows: a crash between leaves a file no row names, which the restart removes.
void JobJournal::removeResults(const fs::path& folder, const std::string& prefix) const {
  std::error_code ec;
  if (prefix.empty()) {
    fs::remove_all(folder, ec);
    return;
  }
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) fs::remove(e.path(), ec);
}

Status JobJournal::frameWritten(const std::string& job, int32_t frame, const std::string& output) {
  const std::string step = "frame " + std::to_string(frame) + " of job " + job + " written";
  if (Status st = exec("BEGIN IMMEDIATE", step); !st.isOk()) return st;
  Statement f(db_, "INSERT OR REPLACE INTO frames(job, frame, state, output) VALUES(?, ?, 'written', ?)");
  Statement d(db_, "DELETE FROM slabs WHERE job = ? AND frame = ?");
  bool ok = f.ok() && d.ok();
  if (ok) {
    f.text(1, job).integer(2, frame).text(3, output);
    d.text(1, job).integer(2, frame);
    ok = f.step() == SQLITE_DONE && d.step() == SQLITE_DONE;
  }
  if (!ok) {
    Status st = fail(step);
    (void)exec("ROLLBACK", step);
    return st;
  }
  if (Status st = exec("COMMIT", step); !st.isOk()) return st;
  removeResults(resultsFolder() / job, std::to_string(frame) + "_");
  return Status::ok();
}

Status JobJournal::frameFailed(const std::string& job, int32_t frame, std::string_view error) {
  const std::string step = "frame " + std::to_string(frame) + " of job " + job + " failed";
  Statement f(db_, "INSERT OR REPLACE INTO frames(job, frame, state, error) VALUES(?, ?, 'failed', ?)");
  if (!f.ok()) return fail(step);
  f.text(1, job).integer(2, frame).text(3, error);
  if (f.step() != SQLITE_DONE) return fail(step);
  return Status::ok();
}

Status JobJournal::jobEnded(const std::string& job, JournalJobState state, std::string_view error) {
  const std::string step = "job " + job + " " + journalJobStateName(state);
  if (Status st = exec("BEGIN IMMEDIATE", step); !st.isOk()) return st;
  Statement u(db_, "UPDATE jobs SET state = ?, error = ? WHERE id = ?");
  Statement d(db_, "DELETE FROM slabs WHERE job = ?");
  bool ok = u.ok() && d.ok();
  if (ok) {
    u.text(1, journalJobStateName(state)).text(2, error).text(3, job);
    d.text(1, job);
    ok = u.step() == SQLITE_DONE && d.step() == SQLITE_DONE;
  }
  if (!ok) {
    Status st = fail(step);
    (void)exec("ROLLBACK", step);
    return st;
  }
  if (Status st = exec("COMMIT", step); !st.isOk()) return st;
  removeResults(resultsFolder() / job, "");
  return Status::ok();
}

Status JobJournal::keepEnded(const std::string& job, const v1::JobStatus& status, size_t keep) {
  const std::string step = "ended job " + job + " kept";
  std::string bytes;
  if (!status.SerializeToString(&bytes)) return Status::ioError(dbPath_.string() + ": " + step + ": cannot serialise");
  if (Status st = exec("BEGIN IMMEDIATE", step); !st.isOk()) return st;
  Statement put(db_, "INSERT OR REPLACE INTO ended_jobs(job, status) VALUES(?, ?)");
  // The ended jobs past the `keep` most recent, every row of theirs (ids stay taken: the
  // newest job, whose number gives the next id, is never among them).
  const char* older = "(SELECT id FROM jobs WHERE state != 'active' ORDER BY number DESC LIMIT -1 OFFSET ?)";
  Statement dropFrames(db_, (std::string("DELETE FROM frames WHERE job IN ") + older).c_str());
  Statement dropEnded(db_, (std::string("DELETE FROM ended_jobs WHERE job IN ") + older).c_str());
  Statement dropJobs(db_, (std::string("DELETE FROM jobs WHERE id IN ") + older).c_str());
  bool ok = put.ok() && dropFrames.ok() && dropEnded.ok() && dropJobs.ok();
  if (ok) {
    put.text(1, job).blob(2, bytes.data(), bytes.size());
    dropFrames.integer(1, int64_t(keep));
    dropEnded.integer(1, int64_t(keep));
    dropJobs.integer(1, int64_t(keep));
    ok = put.step() == SQLITE_DONE && dropFrames.step() == SQLITE_DONE && dropEnded.step() == SQLITE_DONE &&
         dropJobs.step() == SQLITE_DONE;
  }
  if (!ok) {
    Status st = fail(step);
    (void)exec("ROLLBACK", step);
    return st;
  }
  return exec("COMMIT", step);
}

Result<JournalContents> JobJournal::load() const {
  JournalContents out;
  {
    Statement s(db_, "SELECT id, number, submit, state, error, owner FROM jobs ORDER BY number");
    if (!s.ok()) return fail("reading the jobs");
    int rc;
    while ((rc = s.step()) == SQLITE_ROW) {
      JournalJob j;
      j.id = s.columnText(0);
      j.number = uint64_t(s.columnInt(1));
      const std::string bytes = s.columnBlob(2);
      if (!j.submit.ParseFromString(bytes)) return Status::corrupt(dbPath_.string() + ": job " + j.id + ": bad submit bytes");
      std::optional<JournalJobState> st = stateFromName(s.columnText(3));
      if (!st) return Status::corrupt(dbPath_.string() + ": job " + j.id + ": unknown state '" + s.columnText(3) + "'");
      j.state = *st;
      j.error = s.columnText(4);
      j.owner = s.columnText(5);
      out.jobs.push_back(std::move(j));
    }
    if (rc != SQLITE_DONE) return fail("reading the jobs");
  }
  {
    Statement s(db_, "SELECT job, frame, state, output, error FROM frames ORDER BY job, frame");
    if (!s.ok()) return fail("reading the frames");
    int rc;
    while ((rc = s.step()) == SQLITE_ROW) {
      JournalFrame f;
      f.job = s.columnText(0);
      f.frame = int32_t(s.columnInt(1));
      f.written = s.columnText(2) == "written";
      f.output = s.columnText(3);
      f.error = s.columnText(4);
      out.frames.push_back(std::move(f));
    }
    if (rc != SQLITE_DONE) return fail("reading the frames");
  }
  {
    Statement s(db_, "SELECT job, frame, slab, y0, y1, file, size, sha256 FROM slabs ORDER BY job, frame, slab");
    if (!s.ok()) return fail("reading the slabs");
    int rc;
    while ((rc = s.step()) == SQLITE_ROW) {
      JournalSlab x;
      x.key = SlabKey{s.columnText(0), int32_t(s.columnInt(1)), uint32_t(s.columnInt(2))};
      x.y0 = uint32_t(s.columnInt(3));
      x.y1 = uint32_t(s.columnInt(4));
      x.file = s.columnText(5);
      x.info.size = uint64_t(s.columnInt(6));
      const std::string sha = s.columnBlob(7);
      if (sha.size() != x.info.sha256.size()) return Status::corrupt(dbPath_.string() + ": " + describe(x.key) + ": bad SHA-256");
      std::copy(sha.begin(), sha.end(), x.info.sha256.begin());
      out.slabs.push_back(std::move(x));
    }
    if (rc != SQLITE_DONE) return fail("reading the slabs");
  }
  {
    Statement s(db_, "SELECT job, status FROM ended_jobs");
    if (!s.ok()) return fail("reading the ended jobs");
    int rc;
    while ((rc = s.step()) == SQLITE_ROW) {
      v1::JobStatus status;
      if (!status.ParseFromString(s.columnBlob(1)))
        return Status::corrupt(dbPath_.string() + ": ended job " + s.columnText(0) + ": bad status bytes");
      out.endedStatus[s.columnText(0)] = std::move(status);
    }
    if (rc != SQLITE_DONE) return fail("reading the ended jobs");
  }
  return out;
}

}  // namespace slabfarm::master
