// jobJson, jobDetailJson, workerJson (status_json.h).
#include "slabfarm/status_json.h"

#include <optional>

#include "slabfarm/sha256.h"

namespace slabfarm {
namespace {

using nlohmann::ordered_json;

const char* slabStateText(v1::SlabProgress::State s) {
  switch (s) {
    case v1::SlabProgress::WAITING: return "waiting";
    case v1::SlabProgress::RUNNING: return "running";
    case v1::SlabProgress::DONE: return "done";
    default: return "unknown";
  }
}

const char* frameStateText(v1::FrameProgress::State s) {
  switch (s) {
    case v1::FrameProgress::RENDERING: return "rendering";
    case v1::FrameProgress::ASSEMBLING: return "assembling";
    case v1::FrameProgress::WRITTEN: return "written";
    default: return "unknown";
  }
}

ordered_json stringOrNull(const std::string& s) { return s.empty() ? ordered_json(nullptr) : ordered_json(s); }

}  // namespace

const char* jobStateText(v1::JobStatus::State state) {
  switch (state) {
    case v1::JobStatus::QUEUED: return "queued";
    case v1::JobStatus::RUNNING: return "running";
    case v1::JobStatus::DONE: return "done";
    case v1::JobStatus::FAILED: return "failed";
    case v1::JobStatus::CANCELLED: return "cancelled";
    default: return "unknown";
  }
}

ordered_json jobJson(const v1::JobStatus& job) {
  return ordered_json{{"id", job.job_id()},
                      {"state", jobStateText(job.state())},
                      {"frames_done", job.frames_done()},
                      {"frames_total", job.frames_total()},
                      {"slabs_done", job.slabs_done()},
                      {"slabs_total", job.slabs_total()},
                      {"error", job.error()},
                      {"outputs", std::vector<std::string>(job.outputs().begin(), job.outputs().end())},
                      {"owner", job.owner()}};
}

ordered_json jobDetailJson(const v1::JobStatus& job) {
  ordered_json out = jobJson(job);
  ordered_json frames = ordered_json::array();
  for (const v1::FrameProgress& f : job.frames()) {
    ordered_json slabs = ordered_json::array();
    for (const v1::SlabProgress& s : f.slabs())
      slabs.push_back({{"index", s.index()},
                       {"row0", s.row0()},
                       {"rows", s.rows()},
                       {"state", slabStateText(s.state())},
                       {"worker", stringOrNull(s.worker())},
                       {"render_seconds", s.state() == v1::SlabProgress::DONE ? ordered_json(s.render_seconds())
                                                                             : ordered_json(nullptr)}});
    frames.push_back({{"frame", f.frame()},
                      {"state", frameStateText(f.state())},
                      {"assembly_seconds", f.state() == v1::FrameProgress::WRITTEN ? ordered_json(f.assembly_seconds())
                                                                                  : ordered_json(nullptr)},
                      {"slabs", std::move(slabs)}});
  }
  out["frames"] = std::move(frames);
  return out;
}

ordered_json workerJson(const v1::WorkerStatus& worker) {
  const v1::WorkerHello& h = worker.hello();
  ordered_json shaders = ordered_json::array();
  for (const v1::ShaderIdentity& s : h.shaders()) {
    const std::optional<Sha256> hash = sha256FromBytes(s.sha256());
    shaders.push_back({{"name", s.name()}, {"sha256", hash ? toHex(*hash) : std::string()}});
  }
  const std::vector<std::string> slabs(worker.slabs().begin(), worker.slabs().end());
  return ordered_json{{"id", h.worker_id()},
                      {"hostname", h.hostname()},
                      {"alive", worker.alive()},
                      {"threads", h.threads()},
                      {"slabs_in_flight", worker.slabs_in_flight()},
                      {"slab", slabs.empty() ? ordered_json(nullptr) : ordered_json(slabs.front())},
                      {"slabs", slabs},
                      {"milliseconds_since_heartbeat", worker.milliseconds_since_heartbeat()},
                      {"memory_bytes", h.memory_bytes()},
                      {"isa", h.isa()},
                      // An older worker's hello has no version: its build id stands in.
                      {"version", h.version().empty() ? h.build_id() : h.version()},
                      {"commit", h.git_commit()},
                      {"build_id", h.build_id()},
                      {"max_slabs_in_flight", h.max_slabs_in_flight()},
                      {"shaders", std::move(shaders)}};
}

}  // namespace slabfarm
