// JobProgress (job_progress.h).
#include "job_progress.h"

namespace slabfarm::master {

void JobProgress::lay(const JobSpec& spec) {
  frames_.clear();
  index_.clear();
  for (const FrameSpec& f : spec.frames) {
    Frame frame;
    frame.number = f.frame;
    for (const SlabSpec& s : f.slabs) frame.slabs.push_back(Slab{s.y0, s.y1, false, {}, 0});
    index_[f.frame] = frames_.size();
    frames_.push_back(std::move(frame));
  }
}

JobProgress::Slab* JobProgress::slab(int32_t frame, uint32_t index) {
  auto it = index_.find(frame);
  if (it == index_.end() || index >= frames_[it->second].slabs.size()) return nullptr;
  return &frames_[it->second].slabs[index];
}

void JobProgress::slabDone(int32_t frame, uint32_t index, const std::string& worker, double renderSeconds) {
  if (Slab* s = slab(frame, index)) *s = Slab{s->y0, s->y1, true, worker, renderSeconds};
}

void JobProgress::frameWritten(int32_t frame, double assemblySeconds) {
  auto it = index_.find(frame);
  if (it == index_.end()) return;
  frames_[it->second].written = true;
  frames_[it->second].assemblySeconds = assemblySeconds;
}

void JobProgress::fill(v1::JobStatus& out, const JobState* book) const {
  const bool jobDone = out.state() == v1::JobStatus::DONE;
  for (const Frame& f : frames_) {
    v1::FrameProgress* frame = out.add_frames();
    frame->set_frame(f.number);
    const FrameState* live = book ? book->frame(f.number) : nullptr;
    const bool written = f.written || jobDone || (live && live->stage == FrameStage::kWritten);
    frame->set_state(written ? v1::FrameProgress::WRITTEN
                     : live && live->stage == FrameStage::kComplete ? v1::FrameProgress::ASSEMBLING
                                                                     : v1::FrameProgress::RENDERING);
    frame->set_assembly_seconds(f.assemblySeconds);
    for (uint32_t i = 0; i < f.slabs.size(); ++i) {
      const Slab& s = f.slabs[i];
      v1::SlabProgress* p = frame->add_slabs();
      p->set_index(i);
      const SlabState* state = live && i < live->slabs.size() ? &live->slabs[i] : nullptr;
      const uint32_t y0 = state ? state->spec.y0 : s.y0, y1 = state ? state->spec.y1 : s.y1;
      p->set_row0(y0);
      p->set_rows(y1 - y0);
      if (s.done || jobDone || (state && state->done)) {
        p->set_state(v1::SlabProgress::DONE);
        p->set_worker(s.worker);
        p->set_render_seconds(s.seconds);
      } else if (const Attempt* running = state ? state->oldestRunning() : nullptr) {
        p->set_state(v1::SlabProgress::RUNNING);
        p->set_worker(running->worker);
      } else {
        p->set_state(v1::SlabProgress::WAITING);
      }
    }
  }
}

}  // namespace slabfarm::master
