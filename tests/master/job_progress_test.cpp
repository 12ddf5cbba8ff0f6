// JobProgress: a job's frames and slabs as the HTTP side shows them — live states from the
// scheduler's book while the job runs, the recorded ones (worker, render seconds, assembly
// seconds) once it ended and the book dropped its frames.
#include "job_progress.h"

#include <gtest/gtest.h>

namespace slabfarm::master {
namespace {

JobSpec twoFrames() {
  JobSpec spec;
  spec.frames = {FrameSpec{1, {{0, 8, 1}, {8, 14, 1}}}, FrameSpec{2, {{0, 8, 1}, {8, 14, 1}}}};
  return spec;
}

TEST(JobProgress, ARunningJobShowsTheBooksStatesAndTheRecordedTimes) {
  const JobSpec spec = twoFrames();
  JobState book = JobState::fromSpec("j1", 1, spec);
  JobProgress progress;
  progress.lay(spec);
  // Frame 1: slab 0 done by w1 in 0.25 s, slab 1 running on w2; frame 2 waiting.
  book.frames[0].slabs[0].done = true;
  progress.slabDone(1, 0, "w1", 0.25);
  book.frames[0].slabs[1].attempts.push_back(Attempt{1, "w2", 7, AttemptState::kRunning});
  v1::JobStatus out;
  out.set_state(v1::JobStatus::RUNNING);
  progress.fill(out, &book);
  ASSERT_EQ(out.frames_size(), 2);
  const v1::FrameProgress& f1 = out.frames(0);
  EXPECT_EQ(f1.frame(), 1);
  EXPECT_EQ(f1.state(), v1::FrameProgress::RENDERING);
  ASSERT_EQ(f1.slabs_size(), 2);
  EXPECT_EQ(f1.slabs(0).state(), v1::SlabProgress::DONE);
  EXPECT_EQ(f1.slabs(0).worker(), "w1");
  EXPECT_DOUBLE_EQ(f1.slabs(0).render_seconds(), 0.25);
  EXPECT_EQ(f1.slabs(1).state(), v1::SlabProgress::RUNNING);
  EXPECT_EQ(f1.slabs(1).worker(), "w2");
  EXPECT_EQ(f1.slabs(1).row0(), 8u);
  EXPECT_EQ(f1.slabs(1).rows(), 6u);
  EXPECT_EQ(out.frames(1).slabs(0).state(), v1::SlabProgress::WAITING);
  EXPECT_EQ(out.frames(1).slabs(0).worker(), "");
}

TEST(JobProgress, AFrameWhoseSlabsAreAllDoneIsAssemblingUntilWritten) {
  const JobSpec spec = twoFrames();
  JobState book = JobState::fromSpec("j1", 1, spec);
  JobProgress progress;
  progress.lay(spec);
  book.frames[0].stage = FrameStage::kComplete;
  v1::JobStatus out;
  progress.fill(out, &book);
  EXPECT_EQ(out.frames(0).state(), v1::FrameProgress::ASSEMBLING);
  progress.frameWritten(1, 1.5);
  v1::JobStatus after;
  progress.fill(after, &book);
  EXPECT_EQ(after.frames(0).state(), v1::FrameProgress::WRITTEN);
  EXPECT_DOUBLE_EQ(after.frames(0).assembly_seconds(), 1.5);
}

TEST(JobProgress, AnEndedJobShowsWhatWasRecorded) {
  JobProgress progress;
  progress.lay(twoFrames());
  progress.slabDone(1, 1, "w3", 2.0);
  progress.slabDone(9, 0, "w3", 2.0);  // no such frame: ignored
  progress.slabDone(1, 5, "w3", 2.0);  // no such slab: ignored
  v1::JobStatus failed;
  failed.set_state(v1::JobStatus::FAILED);
  progress.fill(failed, nullptr);
  EXPECT_EQ(failed.frames(0).slabs(0).state(), v1::SlabProgress::WAITING);
  EXPECT_EQ(failed.frames(0).slabs(1).state(), v1::SlabProgress::DONE);
  EXPECT_EQ(failed.frames(0).slabs(1).worker(), "w3");
  v1::JobStatus done;
  done.set_state(v1::JobStatus::DONE);
  progress.fill(done, nullptr);
  for (const v1::FrameProgress& f : done.frames()) {
    EXPECT_EQ(f.state(), v1::FrameProgress::WRITTEN);
    for (const v1::SlabProgress& s : f.slabs()) EXPECT_EQ(s.state(), v1::SlabProgress::DONE);
  }
}

}  // namespace
}  // namespace slabfarm::master
