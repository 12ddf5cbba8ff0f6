// A job's owner in the journal (docs/keys.md, "Job ownership"): journaled with the job and read
// back; a journal written before the column existed opens (the column is added, its jobs owned
// by "") and keeps working.
#include <sqlite3.h>

#include <gtest/gtest.h>

#include "job_journal.h"
#include "journal_test_support.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

TEST(JobOwnerJournal, AJobKeepsItsOwnerAcrossAReopen) {
  const fs::path spool = journalScratch("owner");
  {
    auto j = JobJournal::open(spool);
    ASSERT_TRUE(j.ok()) << j.status().message();
    ASSERT_TRUE(j.value()->addJob("j1", submitTo("/o1.psd"), "alice").isOk());
    ASSERT_TRUE(j.value()->addJob("j2", submitTo("/o2.psd")).isOk());
  }
  auto j = JobJournal::open(spool);
  ASSERT_TRUE(j.ok()) << j.status().message();
  Result<JournalContents> c = j.value()->load();
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c.value().jobs.size(), 2u);
  EXPECT_EQ(c.value().jobs[0].owner, "alice");
  EXPECT_EQ(c.value().jobs[1].owner, "");
}

TEST(JobOwnerJournal, AJournalFromBeforeOwnersOpensAndItsJobsAreOwnedByNobody) {
  const fs::path spool = journalScratch("owner-old");
  fs::create_directories(spool);
  {
    // Schema 1 as the master before owners wrote it.
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open((spool / "journal.sqlite").c_str(), &db), SQLITE_OK);
    std::string bytes;
    ASSERT_TRUE(submitTo("/old.psd").SerializeToString(&bytes));
    const std::string sql =
        "CREATE TABLE jobs(id TEXT PRIMARY KEY, number INTEGER NOT NULL UNIQUE, submit BLOB NOT NULL,"
        " state TEXT NOT NULL, error TEXT NOT NULL DEFAULT '');"
        "CREATE TABLE frames(job TEXT NOT NULL, frame INTEGER NOT NULL, state TEXT NOT NULL,"
        " output TEXT NOT NULL DEFAULT '', error TEXT NOT NULL DEFAULT '', PRIMARY KEY(job, frame));"
        "CREATE TABLE slabs(job TEXT NOT NULL, frame INTEGER NOT NULL, slab INTEGER NOT NULL, y0 INTEGER NOT NULL,"
        " y1 INTEGER NOT NULL, file TEXT NOT NULL, size INTEGER NOT NULL, sha256 BLOB NOT NULL,"
        " PRIMARY KEY(job, frame, slab)); PRAGMA user_version=1;";
    ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_stmt* s = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db, "INSERT INTO jobs(id, number, submit, state) VALUES('j1', 1, ?, 'active')", -1, &s,
                                 nullptr),
              SQLITE_OK);
    sqlite3_bind_blob(s, 1, bytes.data(), int(bytes.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(s), SQLITE_DONE);
    sqlite3_finalize(s);
    sqlite3_close(db);
  }
  auto j = JobJournal::open(spool);
  ASSERT_TRUE(j.ok()) << j.status().message();
  ASSERT_TRUE(j.value()->addJob("j2", submitTo("/new.psd"), "bob").isOk());
  Result<JournalContents> c = j.value()->load();
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c.value().jobs.size(), 2u);
  EXPECT_EQ(c.value().jobs[0].submit.output_pattern(), "/old.psd");
  EXPECT_EQ(c.value().jobs[0].owner, "");
  EXPECT_EQ(c.value().jobs[1].owner, "bob");
}

}  // namespace
}  // namespace slabfarm::master
