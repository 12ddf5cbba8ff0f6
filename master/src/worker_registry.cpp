#include "worker_registry.h"

#include <algorithm>

namespace slabfarm::master {

uint32_t WorkerRegistry::Worker::capacity() const {
  if (!alive) return 0;
  if (info.maxSlabsInFlight == 0) return credits;
  const uint32_t busy = uint32_t(inFlight.size());
  const uint32_t room = busy >= info.maxSlabsInFlight ? 0 : info.maxSlabsInFlight - busy;
  return std::min(credits, room);
}

bool WorkerRegistry::Worker::hasShaders(const std::vector<ShaderIdentity>& required) const {
  return std::all_of(required.begin(), required.end(), [&](const ShaderIdentity& r) {
    return std::find(info.shaders.begin(), info.shaders.end(), r) != info.shaders.end();
  });
}

std::vector<InFlightSlab> WorkerRegistry::hello(const WorkerInfo& info, time_point now) {
  Worker& w = workers_[info.id];
  std::vector<InFlightSlab> lost;
  if (w.alive) lost.assign(w.inFlight.begin(), w.inFlight.end());
  w.info = info;
  w.alive = true;
  w.lastHeard = now;
  w.credits = 0;
  w.inFlight.clear();
  return lost;
}

WorkerRegistry::Worker* WorkerRegistry::find(const std::string& id) {
  auto it = workers_.find(id);
  return it == workers_.end() ? nullptr : &it->second;
}

const WorkerRegistry::Worker* WorkerRegistry::find(const std::string& id) const {
  auto it = workers_.find(id);
  return it == workers_.end() ? nullptr : &it->second;
}

bool WorkerRegistry::touch(const std::string& id, time_point now) {
  Worker* w = find(id);
  if (!w) return false;
  w->lastHeard = std::max(w->lastHeard, now);
  return w->alive;
}

bool WorkerRegistry::setCredits(const std::string& id, uint32_t credits, time_point now) {
  if (!touch(id, now)) return false;
  Worker& w = *find(id);
  w.credits = credits;
  w.readyOrder = nextReadyOrder_++;
  return true;
}

std::vector<WorkerRegistry::Death> WorkerRegistry::expire(time_point now, duration deadAfter) {
  std::vector<Death> deaths;
  for (auto& [id, w] : workers_) {
    if (!w.alive || now - w.lastHeard < deadAfter) continue;
    w.alive = false;
    w.credits = 0;
    deaths.push_back({id, std::vector<InFlightSlab>(w.inFlight.begin(), w.inFlight.end())});
    w.inFlight.clear();
  }
  return deaths;
}

std::optional<WorkerRegistry::time_point> WorkerRegistry::nextExpiry(duration deadAfter) const {
  std::optional<time_point> next;
  for (const auto& [id, w] : workers_)
    if (w.alive && (!next || w.lastHeard + deadAfter < *next)) next = w.lastHeard + deadAfter;
  return next;
}

std::vector<WorkerRegistry::Worker*> WorkerRegistry::ready() {
  std::vector<Worker*> out;
  for (auto& [id, w] : workers_)
    if (w.capacity() > 0) out.push_back(&w);
  std::sort(out.begin(), out.end(), [](const Worker* a, const Worker* b) { return a->readyOrder < b->readyOrder; });
  return out;
}

std::vector<const WorkerRegistry::Worker*> WorkerRegistry::alive() const {
  std::vector<const Worker*> out;
  for (const auto& [id, w] : workers_)
    if (w.alive) out.push_back(&w);
  return out;
}

void WorkerRegistry::assign(Worker& w, const InFlightSlab& s) {
  --w.credits;
  w.inFlight.insert(s);
}

void WorkerRegistry::release(const std::string& id, const InFlightSlab& s) {
  if (Worker* w = find(id)) w->inFlight.erase(s);
}

std::vector<WorkerStatus> WorkerRegistry::status(time_point now) const {
  std::vector<WorkerStatus> out;
  for (const auto& [id, w] : workers_) {
    std::vector<SlabKey> slabs;
    for (const InFlightSlab& s : w.inFlight) slabs.push_back(s.slab);
    out.push_back({id, w.alive, w.info.threads, uint32_t(w.inFlight.size()), w.alive ? w.credits : 0,
                   std::chrono::duration_cast<std::chrono::milliseconds>(now - w.lastHeard).count(), std::move(slabs)});
  }
  return out;
}

}  // namespace slabfarm::master
