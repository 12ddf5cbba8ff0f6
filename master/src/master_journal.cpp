// MasterServer::Impl: the journal's side of the loop (master_loop.h; docs/master.md, "The
// journal"): at bind(), the jobs an earlier run left unfinished are resumed under their ids —
// written frames stay as they are, accepted slabs come back from their result files, the rest
// is queued — and the crash's stray temporary files are removed; a job's end is journaled.
#include <filesystem>
#include <set>

#include "journal_replay.h"
#include "master_loop.h"
#include "thumbnail_spool.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

// The slab of `spec` a journaled result is for, if the job is still cut the same way (a
// master restarted with another default slab height cuts it differently: the slab is redone).
const SlabSpec* sameSlab(const JobSpec& spec, const JournalSlab& s) {
  for (const FrameSpec& f : spec.frames) {
    if (f.frame != s.key.frame) continue;
    if (s.key.slab >= f.slabs.size()) return nullptr;
    const SlabSpec& slab = f.slabs[s.key.slab];
    return slab.y0 == s.y0 && slab.y1 == s.y1 ? &slab : nullptr;
  }
  return nullptr;
}

void removeAll(const std::vector<fs::path>& files, const std::function<void(const std::string&)>& log) {
  for (const fs::path& p : files) {
    std::error_code ec;
    fs::remove(p, ec);
    log(ec ? "journal: cannot remove " + p.string() + ": " + ec.message() : "journal: removed " + p.string());
  }
}

}  // namespace

Status MasterServer::Impl::resumeFromJournal() {
  Result<JournalContents> contents = journal->load();
  if (!contents.ok()) return contents.status();
  const ResumePlan plan = planResume(contents.value());
  auto say = [this](const std::string& l) { log(l); };
  for (const std::string& n : plan.notResumed) log("journal: job " + n + ": not resumed");
  for (const v1::JobStatus& e : plan.ended) endedBefore[e.job_id()] = e;
  std::set<std::string> resumed;
  for (const ResumedJob& r : plan.jobs) {
    Result<PreparedJob> prepared = prepareJob(r.submit);
    if (!prepared.ok()) {
      const std::string why = "not resumed: " + prepared.status().message();
      log("journal: job " + r.id + ": " + why);
      if (Status st = journal->jobEnded(r.id, JournalJobState::kFailed, why); !st.isOk()) return st;
      continue;
    }
    PreparedJob& p = prepared.value();
    p.record.owner = r.owner;
    // A job cut by cost is cut again where the first run did (slab_cut_file.h), so that its
    // kept slabs still match; without the file it gets the equal stand-ins.
    if (p.planByCost) {
      const fs::path cutFile = journal->resultsFolder() / r.id / "cut";
      Result<std::vector<SlabSpec>> cut = readSlabCut(cutFile, p.spec.frames[0].slabs.back().y1);
      if (cut.ok()) {
        for (FrameSpec& f : p.spec.frames) f.slabs = cut.value();
      } else if (fs::exists(cutFile)) {
        log("journal: job " + r.id + ": " + cut.status().message() + ": equal slabs");
      }
    }
    // A crash during a frame write leaves the write's temporary beside the outputs.
    removeAll(strayTemporaries(p.record.assembler->outputFolder()), say);
    std::vector<SlabKey> done;
    for (const JournalSlab& s : r.done) {
      const SlabSpec* slab = sameSlab(p.spec, s);
      if (!slab) {
        log("journal: " + describe(s.key) + ": the job's slabs changed: rendered again");
        continue;
      }
      Result<StoredSlabResult> stored = readSlabResultFile(s.file, s.info);
      if (!stored.ok()) {
        log("journal: " + describe(s.key) + ": " + stored.status().message() + ": rendered again");
        continue;
      }
      Result<SlabDelivery> delivery = p.record.assembler->decode(stored.value().header, stored.value().payload, s.y0, s.y1);
      if (!delivery.ok()) {
        log("journal: " + describe(s.key) + ": " + delivery.status().message() + ": rendered again");
        continue;
      }
      streamSlabRowsFrom(delivery.value(), stored.value().header, stored.value().frameOffsets, fileBytesSource(s.file));
      p.record.assembler->keep(std::move(delivery).value());
      done.push_back(s.key);
    }
    std::vector<int32_t> written;
    for (const auto& [frame, output] : r.written) {
      written.push_back(frame);
      p.record.outputs.push_back(output);
    }
    if (Status st = scheduler.resumeJob(r.id, p.spec, done, written); !st.isOk()) {
      log("journal: job " + r.id + ": not resumed: " + st.message());
      if (Status st2 = journal->jobEnded(r.id, JournalJobState::kFailed, "not resumed: " + st.message()); !st2.isOk())
        return st2;
      continue;
    }
    jobs[r.id] = std::move(p.record);
    jobs[r.id].progress.lay(p.spec);  // what it kept: done, render times not known (docs/api.md)
    for (const SlabKey& k : done) jobs[r.id].progress.slabDone(k.frame, k.slab, "", 0);
    for (int32_t frame : written) jobs[r.id].progress.frameWritten(frame, 0);
    resumed.insert(r.id);
    log("journal: job " + r.id + " resumed: " + std::to_string(written.size()) + " frames written, " +
        std::to_string(done.size()) + " slabs kept");
  }
  scheduler.reserveJobIds(plan.nextJob);
  // Results of jobs not resumed, and temporaries of result files a crash interrupted.
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(journal->resultsFolder(), ec))
    if (e.is_directory(ec) && !resumed.count(e.path().filename().string())) fs::remove_all(e.path(), ec);
  removeAll(strayTemporariesUnder(journal->resultsFolder()), say);
  // Thumbnails go with their job's rows (docs/monitor.md).
  std::set<std::string> journaled;
  for (const JournalJob& j : contents.value().jobs) journaled.insert(j.id);
  removeThumbnailsExcept(options.spool, journaled, say);
  return Status::ok();
}

void MasterServer::Impl::journalJobEnd(const std::string& job, JournalJobState state, const std::string& error) {
  journalWriter->submit([job, state, error](JobJournal& j) { return j.jobEnded(job, state, error); },
                        [this](const Status& st) {
                          if (!st.isOk()) log("journal: " + st.message());
                        });
}

// After the job's end and its last frame write: the status `status` answers, kept for a master
// started again (a failure is logged: that master would answer from the job's rows alone).
void MasterServer::Impl::journalEndedStatus(const std::string& job) {
  const std::optional<JobStatus> s = scheduler.jobStatus(job);
  if (!s) return;
  v1::JobStatus kept = statusMessage(*s);
  kept.clear_master_run();
  // On the journal's thread, after the job's end queued before it (one writer, in order).
  journalWriter->submit([job, kept](JobJournal& j) { return j.keepEnded(job, kept, JobJournal::kEndedJobsKept); },
                        [this](const Status& st) {
                          if (!st.isOk()) log("journal: " + st.message());
                        });
}

}  // namespace slabfarm::master
