#include "job_state.h"

#include <algorithm>

namespace slabfarm::master {

uint32_t SlabState::running() const {
  return uint32_t(std::count_if(attempts.begin(), attempts.end(),
                                [](const Attempt& a) { return a.state == AttemptState::kRunning; }));
}

Attempt* SlabState::attempt(uint32_t number) {
  return number >= 1 && number <= attempts.size() ? &attempts[number - 1] : nullptr;
}

const Attempt* SlabState::attempt(uint32_t number) const { return const_cast<SlabState*>(this)->attempt(number); }

const Attempt* SlabState::oldestRunning() const {
  const Attempt* best = nullptr;
  for (const Attempt& a : attempts)
    if (a.state == AttemptState::kRunning && (!best || a.order < best->order)) best = &a;
  return best;
}

std::vector<uint32_t> FrameState::requeueFront(std::vector<uint32_t> indices) {
  std::erase_if(indices, [&](uint32_t i) {
    const SlabState& s = slabs[i];
    return s.done || s.queued || s.running() > 0;
  });
  std::sort(indices.begin(), indices.end());
  indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
  // Costliest first among the re-queued; pushing to the front in reverse keeps that order.
  std::stable_sort(indices.begin(), indices.end(),
                   [&](uint32_t a, uint32_t b) { return slabs[a].spec.cost > slabs[b].spec.cost; });
  for (auto it = indices.rbegin(); it != indices.rend(); ++it) {
    queue.push_front(*it);
    slabs[*it].queued = true;
  }
  return indices;
}

void FrameState::unqueue(uint32_t index) {
  auto it = std::find(queue.begin(), queue.end(), index);
  if (it != queue.end()) queue.erase(it);
  slabs[index].queued = false;
}

const char* jobPhaseName(JobPhase p) {
  switch (p) {
    case JobPhase::kQueued: return "queued";
    case JobPhase::kRunning: return "running";
    case JobPhase::kDone: return "done";
    case JobPhase::kFailed: return "failed";
    case JobPhase::kCancelled: return "cancelled";
  }
  return "?";
}

JobState JobState::fromSpec(std::string id, uint64_t order, const JobSpec& spec) {
  JobState job;
  job.id = std::move(id);
  job.order = order;
  job.priority = spec.priority;
  job.shaders = spec.shaders;
  for (const FrameSpec& f : spec.frames) {
    FrameState frame;
    frame.number = f.frame;
    for (const SlabSpec& s : f.slabs) {
      SlabState slab;
      slab.spec = s;
      slab.queued = true;
      frame.slabs.push_back(std::move(slab));
    }
    std::vector<uint32_t> byCost(frame.slabs.size());
    for (uint32_t i = 0; i < byCost.size(); ++i) byCost[i] = i;
    std::stable_sort(byCost.begin(), byCost.end(),
                     [&](uint32_t a, uint32_t b) { return frame.slabs[a].spec.cost > frame.slabs[b].spec.cost; });
    frame.queue.assign(byCost.begin(), byCost.end());
    job.slabsTotal += frame.slabs.size();
    job.frameIndex[f.frame] = job.frames.size();
    job.frames.push_back(std::move(frame));
  }
  job.framesTotal = uint32_t(job.frames.size());
  return job;
}

FrameState* JobState::frame(int32_t number) {
  auto it = frameIndex.find(number);
  return it == frameIndex.end() ? nullptr : &frames[it->second];
}

const FrameState* JobState::frame(int32_t number) const { return const_cast<JobState*>(this)->frame(number); }

SlabState* JobState::slab(const SlabKey& key) {
  FrameState* f = key.job == id ? frame(key.frame) : nullptr;
  return f && key.slab < f->slabs.size() ? &f->slabs[key.slab] : nullptr;
}

const SlabState* JobState::slab(const SlabKey& key) const { return const_cast<JobState*>(this)->slab(key); }

void JobState::dropFrames() {
  frames.clear();
  frames.shrink_to_fit();
  frameIndex.clear();
}

}  // namespace slabfarm::master
