// Journal replay (see journal_replay.h).
#include "journal_replay.h"

#include "slabfarm/job_settings_wire.h"

#include <algorithm>
#include <set>
#include <system_error>

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

bool isTemporary(const fs::path& p) {
  const std::string name = p.filename().string();
  return name.size() > 1 && name[0] == '.' && name.find(".tmp-", 1) != std::string::npos;
}

}  // namespace

v1::JobStatus endedStatus(const JournalJob& job, const std::vector<const JournalFrame*>& frames,
                          const JournalContents& journal) {
  if (auto kept = journal.endedStatus.find(job.id); kept != journal.endedStatus.end()) {
    v1::JobStatus s = kept->second;
    s.set_owner(job.owner);  // the jobs row's: a status kept by an older master has none
    return s;
  }
  v1::JobStatus s;
  s.set_job_id(job.id);
  s.set_owner(job.owner);
  s.set_error(job.error);
  switch (job.state) {
    case JournalJobState::kDone: s.set_state(v1::JobStatus::DONE); break;
    case JournalJobState::kCancelled: s.set_state(v1::JobStatus::CANCELLED); break;
    default: s.set_state(v1::JobStatus::FAILED); break;  // failed, or active with a failed frame
  }
  for (const JournalFrame* f : frames) {
    if (f->written) {
      s.add_outputs(f->output);
      s.set_frames_done(s.frames_done() + 1);
    } else if (s.error().empty()) {
      s.set_error(f->error);
    }
  }
  if (Result<RenderSettings> settings = jobSubmitSettings(job.submit); settings.ok())
    s.set_frames_total(uint32_t(std::max(0, settings.value().frameLast - settings.value().frameFirst + 1)));
  return s;
}

ResumePlan planResume(const JournalContents& journal) {
  ResumePlan plan;
  std::set<std::string> failedFrame;
  std::map<std::string, std::vector<const JournalFrame*>> framesOf;
  for (const JournalFrame& f : journal.frames) {
    if (!f.written) failedFrame.insert(f.job);
    framesOf[f.job].push_back(&f);
  }
  std::map<std::string, size_t> index;
  for (const JournalJob& j : journal.jobs) {
    plan.nextJob = std::max(plan.nextJob, j.number + 1);
    if (j.state != JournalJobState::kActive) {
      plan.notResumed.push_back(j.id + ": " + journalJobStateName(j.state));
      plan.ended.push_back(endedStatus(j, framesOf[j.id], journal));
      continue;
    }
    if (failedFrame.count(j.id)) {
      plan.notResumed.push_back(j.id + ": a frame failed");
      plan.ended.push_back(endedStatus(j, framesOf[j.id], journal));
      continue;
    }
    index[j.id] = plan.jobs.size();
    plan.jobs.push_back(ResumedJob{j.id, j.submit, {}, {}, j.owner});
  }
  for (const JournalFrame& f : journal.frames) {
    auto it = index.find(f.job);
    if (it != index.end() && f.written) plan.jobs[it->second].written[f.frame] = f.output;
  }
  for (const JournalSlab& s : journal.slabs) {
    auto it = index.find(s.key.job);
    if (it == index.end()) continue;
    ResumedJob& job = plan.jobs[it->second];
    if (!job.written.count(s.key.frame)) job.done.push_back(s);
  }
  return plan;
}

std::vector<fs::path> strayTemporaries(const fs::path& folder) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec))
    if (isTemporary(e.path()) && e.is_regular_file(ec)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<fs::path> strayTemporariesUnder(const fs::path& folder) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
    if (isTemporary(it->path()) && it->is_regular_file(ec)) out.push_back(it->path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace slabfarm::master
