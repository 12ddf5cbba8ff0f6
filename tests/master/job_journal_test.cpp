// JobJournal, slab result files and the replay plan in a temporary spool: what is journaled
// comes back after reopening, written frames drop their slabs' files, ended jobs are not
// resumed but keep their ids, and a damaged or newer database, or a changed result file, is
// refused with a line naming it.
#include "job_journal.h"

#include <gtest/gtest.h>

#include <fstream>

#include "journal_replay.h"
#include "journal_test_support.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) { return journalScratch(name); }

v1::SlabResultHeader header(const SlabKey& k, uint32_t y0, uint32_t y1) {
  v1::SlabResultHeader h;
  h.set_job_id(k.job);
  h.set_frame(k.frame);
  h.set_slab_index(k.slab);
  h.set_y0(y0);
  h.set_y1(y1);
  h.set_ok(true);
  return h;
}

std::vector<zmq::message_t> payload(const std::string& a, const std::string& b) {
  std::vector<zmq::message_t> p;
  p.emplace_back(a.data(), a.size());
  p.emplace_back(b.data(), b.size());
  return p;
}

TEST(JobJournal, WhatIsJournaledComesBackAfterReopening) {
  const fs::path spool = scratch("reopen");
  {
    auto j = JobJournal::open(spool);
    ASSERT_TRUE(j.ok()) << j.status().message();
    ASSERT_TRUE(j.value()->addJob("j1", submitTo("/out/a.#.psd")).isOk());
    ASSERT_TRUE(j.value()->addJob("j2", submitTo("/out/b.psd")).isOk());
    ASSERT_TRUE(j.value()->slabDone({"j1", 1, 0}, 0, 5, header({"j1", 1, 0}, 0, 5), payload("rows", "")).isOk());
    ASSERT_TRUE(j.value()->slabDone({"j1", 2, 1}, 5, 10, header({"j1", 2, 1}, 5, 10), payload("x", "yz")).isOk());
    ASSERT_TRUE(j.value()->slabDone({"j1", 2, 0}, 0, 5, header({"j1", 2, 0}, 0, 5), payload("", "")).isOk());
    ASSERT_TRUE(j.value()->frameWritten("j1", 1, "/out/a.1.psd").isOk());
    ASSERT_TRUE(j.value()->jobEnded("j2", JournalJobState::kCancelled, "").isOk());
  }
  auto j = JobJournal::open(spool);
  ASSERT_TRUE(j.ok()) << j.status().message();
  Result<JournalContents> c = j.value()->load();
  ASSERT_TRUE(c.ok()) << c.status().message();
  ASSERT_EQ(c.value().jobs.size(), 2u);
  EXPECT_EQ(c.value().jobs[0].id, "j1");
  EXPECT_EQ(c.value().jobs[0].number, 1u);
  EXPECT_EQ(c.value().jobs[0].submit.output_pattern(), "/out/a.#.psd");
  EXPECT_EQ(c.value().jobs[0].submit.priority(), 3);
  EXPECT_EQ(c.value().jobs[1].state, JournalJobState::kCancelled);
  ASSERT_EQ(c.value().frames.size(), 1u);
  EXPECT_TRUE(c.value().frames[0].written);
  EXPECT_EQ(c.value().frames[0].output, "/out/a.1.psd");
  // Frame 1's slab went with its write; frame 2's are kept, file and all.
  ASSERT_EQ(c.value().slabs.size(), 2u);
  EXPECT_FALSE(fs::exists(j.value()->resultPath({"j1", 1, 0}, 0)));
  const JournalSlab& s = c.value().slabs[1];
  EXPECT_EQ(s.key, (SlabKey{"j1", 2, 1}));
  EXPECT_EQ(s.y0, 5u);
  EXPECT_EQ(s.y1, 10u);
  Result<StoredSlabResult> r = readSlabResultFile(s.file, s.info);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r.value().header.y1(), 10u);
  ASSERT_EQ(r.value().payload.size(), 2u);
  EXPECT_EQ(r.value().payload[1].to_string(), "yz");
  EXPECT_TRUE(strayTemporariesUnder(spool).empty());

  const ResumePlan plan = planResume(c.value());
  ASSERT_EQ(plan.jobs.size(), 1u);
  EXPECT_EQ(plan.jobs[0].id, "j1");
  EXPECT_EQ(plan.jobs[0].written.at(1), "/out/a.1.psd");
  EXPECT_EQ(plan.jobs[0].done.size(), 2u);
  EXPECT_EQ(plan.nextJob, 3u);
  EXPECT_EQ(plan.notResumed, std::vector<std::string>{"j2: cancelled"});
}

TEST(JobJournal, AnEndedJobDropsItsResults) {
  const fs::path spool = scratch("ended");
  auto j = JobJournal::open(spool);
  ASSERT_TRUE(j.ok());
  ASSERT_TRUE(j.value()->addJob("j1", submitTo("/o.psd")).isOk());
  ASSERT_TRUE(j.value()->slabDone({"j1", 1, 0}, 0, 5, header({"j1", 1, 0}, 0, 5), payload("a", "b")).isOk());
  ASSERT_TRUE(j.value()->jobEnded("j1", JournalJobState::kFailed, "frame 1: disk full").isOk());
  EXPECT_FALSE(fs::exists(j.value()->resultsFolder() / "j1"));
  Result<JournalContents> c = j.value()->load();
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c.value().slabs.empty());
  EXPECT_EQ(c.value().jobs[0].error, "frame 1: disk full");
  EXPECT_TRUE(planResume(c.value()).jobs.empty());
}

TEST(JobJournal, AFailedFrameWithoutTheJobsEndIsNotResumed) {
  JournalContents c;
  c.jobs.push_back({"j5", 5, submitTo("/o.psd"), JournalJobState::kActive, "", ""});
  c.frames.push_back({"j5", 2, false, "", "disk full"});
  const ResumePlan plan = planResume(c);
  EXPECT_TRUE(plan.jobs.empty());
  EXPECT_EQ(plan.nextJob, 6u);
  EXPECT_EQ(plan.notResumed, std::vector<std::string>{"j5: a frame failed"});
}

// Ended jobs keep their last status across a reopen (what a restarted master answers for
// `status`), and only the most recent `keep` of them stay: older ended jobs lose every row,
// active ones and the newest id never do.
TEST(JobJournal, EndedJobsKeepTheirLastStatusBoundedToTheMostRecent) {
  const fs::path spool = scratch("kept");
  {
    auto j = JobJournal::open(spool);
    ASSERT_TRUE(j.ok()) << j.status().message();
    ASSERT_TRUE(j.value()->addJob("j1", submitTo("/o1.psd")).isOk());
    ASSERT_TRUE(j.value()->addJob("j2", submitTo("/o2.psd")).isOk());
    for (int n = 3; n <= 5; ++n) {
      const std::string id = "j" + std::to_string(n);
      ASSERT_TRUE(j.value()->addJob(id, submitTo("/o.psd")).isOk());
      ASSERT_TRUE(j.value()->frameWritten(id, 0, "/o" + std::to_string(n) + ".psd").isOk());
      ASSERT_TRUE(j.value()->jobEnded(id, JournalJobState::kDone, "").isOk());
      v1::JobStatus s;
      s.set_job_id(id);
      s.set_state(v1::JobStatus::DONE);
      s.set_frames_done(1);
      s.set_frames_total(1);
      s.set_slabs_done(7);
      s.set_slabs_total(7);
      s.add_outputs("/o" + std::to_string(n) + ".psd");
      ASSERT_TRUE(j.value()->keepEnded(id, s, 2).isOk());
    }
    ASSERT_TRUE(j.value()->jobEnded("j1", JournalJobState::kFailed, "frame 0: boom").isOk());
  }
  auto j = JobJournal::open(spool);
  ASSERT_TRUE(j.ok()) << j.status().message();
  Result<JournalContents> c = j.value()->load();
  ASSERT_TRUE(c.ok()) << c.status().message();
  // j3 was the oldest ended job past the two kept; j1 was still active then.
  std::vector<std::string> ids;
  for (const JournalJob& x : c.value().jobs) ids.push_back(x.id);
  EXPECT_EQ(ids, (std::vector<std::string>{"j1", "j2", "j4", "j5"}));
  EXPECT_EQ(c.value().endedStatus.count("j3"), 0u);
  for (const JournalFrame& f : c.value().frames) EXPECT_NE(f.job, "j3");
  ASSERT_EQ(c.value().endedStatus.count("j5"), 1u);
  EXPECT_EQ(c.value().endedStatus.at("j5").slabs_done(), 7u);
  const ResumePlan plan = planResume(c.value());
  EXPECT_EQ(plan.nextJob, 6u);
  ASSERT_EQ(plan.jobs.size(), 1u);
  EXPECT_EQ(plan.jobs[0].id, "j2");
  ASSERT_EQ(plan.ended.size(), 3u);
  EXPECT_EQ(plan.ended[0].job_id(), "j1");  // ended without a kept status: from its rows
  EXPECT_EQ(plan.ended[0].state(), v1::JobStatus::FAILED);
  EXPECT_EQ(plan.ended[0].error(), "frame 0: boom");
  EXPECT_EQ(plan.ended[2].job_id(), "j5");
  EXPECT_EQ(plan.ended[2].state(), v1::JobStatus::DONE);
  EXPECT_EQ(plan.ended[2].outputs(0), "/o5.psd");
  EXPECT_EQ(plan.ended[2].slabs_total(), 7u);
}

// A job that ended without its status kept (a crash between its end and that row), or whose
// frame failed before its end was journaled, is answered from its rows.
TEST(JournalReplay, AnEndedJobWithoutAKeptStatusIsAnsweredFromItsRows) {
  JournalContents c;
  c.jobs.push_back({"j1", 1, submitTo("/o.#.psd"), JournalJobState::kDone, "", ""});
  c.jobs.push_back({"j2", 2, submitTo("/p.psd"), JournalJobState::kCancelled, "", ""});
  c.jobs.push_back({"j3", 3, submitTo("/q.psd"), JournalJobState::kActive, "", ""});
  c.frames.push_back({"j1", 0, true, "/o.0.psd", ""});
  c.frames.push_back({"j1", 1, true, "/o.1.psd", ""});
  c.frames.push_back({"j3", 4, false, "", "frame 4: disk full"});
  const ResumePlan plan = planResume(c);
  ASSERT_EQ(plan.ended.size(), 3u);
  EXPECT_EQ(plan.ended[0].state(), v1::JobStatus::DONE);
  EXPECT_EQ(plan.ended[0].frames_done(), 2u);
  EXPECT_EQ(plan.ended[0].outputs_size(), 2);
  EXPECT_EQ(plan.ended[0].outputs(1), "/o.1.psd");
  EXPECT_EQ(plan.ended[1].state(), v1::JobStatus::CANCELLED);
  EXPECT_EQ(plan.ended[2].state(), v1::JobStatus::FAILED);
  EXPECT_EQ(plan.ended[2].error(), "frame 4: disk full");
}

TEST(JobJournal, ASecondMasterOnTheSameSpoolIsRefused) {
  const fs::path spool = scratch("locked");
  auto first = JobJournal::open(spool);
  ASSERT_TRUE(first.ok());
  auto second = JobJournal::open(spool);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find((spool / "journal.sqlite").string()), std::string::npos)
      << second.status().message();
}

TEST(JobJournal, ANewerSchemaIsRefused) {
  const fs::path spool = scratch("newer");
  { ASSERT_TRUE(JobJournal::open(spool).ok()); }
  // What a later master would leave: its schema version. Set through a journal connection's
  // file with sqlite3's own tool would need the binary; the header field is at offset 60.
  {
    std::fstream f(spool / "journal.sqlite", std::ios::in | std::ios::out | std::ios::binary);
    ASSERT_TRUE(f);
    f.seekp(60);
    const char v[4] = {0, 0, 0, 9};
    f.write(v, 4);
  }
  auto j = JobJournal::open(spool);
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.status().message(), (spool / "journal.sqlite").string() +
                                      ": schema version 9 was written by a newer master (this one knows 1)");
}

TEST(JobJournal, ADamagedDatabaseIsRefused) {
  const fs::path spool = scratch("damaged");
  {
    std::ofstream f(spool / "journal.sqlite", std::ios::binary);
    f << std::string(8192, 'x');
  }
  auto j = JobJournal::open(spool);
  ASSERT_FALSE(j.ok());
  EXPECT_EQ(j.status().message().rfind((spool / "journal.sqlite").string() + ": ", 0), 0u) << j.status().message();
}

TEST(SlabResultFile, AChangedOrTruncatedFileIsCorrupt) {
  const fs::path dir = scratch("resultfile");
  const fs::path file = dir / "results" / "1_0.slab";
  Result<SlabResultFileInfo> info = writeSlabResultFile(file, header({"j1", 1, 0}, 0, 5), payload("abc", "def"));
  ASSERT_TRUE(info.ok()) << info.status().message();
  EXPECT_EQ(info.value().size, fs::file_size(file));
  EXPECT_TRUE(strayTemporaries(file.parent_path()).empty());
  SlabResultFileInfo wrongSize = info.value();
  ++wrongSize.size;
  EXPECT_EQ(readSlabResultFile(file, wrongSize).status().code(), StatusCode::kCorrupt);
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-1, std::ios::end);
    f.put('X');
  }
  Result<StoredSlabResult> r = readSlabResultFile(file, info.value());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), file.string() + ": SHA-256 differs from the journal's");
}

TEST(JournalReplay, StrayTemporariesAreFoundByAtomicFilesPattern) {
  const fs::path dir = scratch("strays");
  for (const char* n : {".a.psd.tmp-Ab12Cd", "a.psd", ".hidden", "b.tmp-1"}) std::ofstream(dir / n) << "x";
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / ".1_0.slab.tmp-XYZ123") << "x";
  EXPECT_EQ(strayTemporaries(dir), std::vector<fs::path>{dir / ".a.psd.tmp-Ab12Cd"});
  EXPECT_EQ(strayTemporariesUnder(dir), (std::vector<fs::path>{dir / ".a.psd.tmp-Ab12Cd", dir / "sub" / ".1_0.slab.tmp-XYZ123"}));
}

}  // namespace
}  // namespace slabfarm::master
