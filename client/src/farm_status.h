// What the master reports, as plain values for the CLI (tables, --json) and for callers of
// FarmClient: a job's state and counters, a worker's hello and liveness. FarmClient fills them
// from the protocol's JobStatus and WorkerStatus messages (farm.proto), so users of the client
// library need neither protobuf nor ZeroMQ.
// Plain copyable data; the functions are pure.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace slabfarm::client {

enum class JobState { kUnknown, kQueued, kRunning, kDone, kFailed, kCancelled };

// "queued", "running", "done", "failed", "cancelled" ("unknown" for a state this build does
// not know).
const char* jobStateName(JobState state);
// Done, failed or cancelled: nothing more will happen to the job.
bool jobStateIsFinal(JobState state);

struct FarmJobStatus {
  std::string jobId;
  JobState state = JobState::kUnknown;
  uint32_t framesDone = 0, framesTotal = 0;
  uint64_t slabsDone = 0, slabsTotal = 0;
  std::string error;                 // one line, when failed (or why a queued job waits)
  std::vector<std::string> outputs;  // the PSDs written so far, on the master's disk
  std::string owner;                 // the key name that submitted it ("" without keys)
  // The job as its JSON object (slabfarm/status_json.h, docs/api.md): what `status --json`
  // prints, the same object as the master's /api/v1/jobs.
  std::string json;
};

struct FarmShader {
  std::string name;
  std::string sha256Hex;  // 64 hex digits ("" when the worker sent none)
};

struct FarmWorkerStatus {
  std::string workerId;
  std::string hostname;
  uint32_t threads = 0;
  uint64_t memoryBytes = 0;
  std::string isa;
  std::string buildId;
  std::string version;    // slabfarm's ("0.1.0"); empty from a worker older than the field
  std::string gitCommit;  // its build's commit, or "unknown"
  std::vector<FarmShader> shaders;
  uint32_t maxSlabsInFlight = 0;
  bool alive = false;
  uint32_t slabsInFlight = 0;
  uint64_t millisecondsSinceHeartbeat = 0;
  std::vector<std::string> slabs;  // in flight, each "JOB/FRAME/INDEX"
  std::string json;  // the worker as its JSON object (slabfarm/status_json.h), as /api/v1/workers shows it
};

// One update while waiting for a job (FarmClient::wait): the job's latest status, and the text
// of the master's progress event when one caused the update (empty otherwise).
struct FarmProgress {
  FarmJobStatus status;
  std::string message;
};

}  // namespace slabfarm::client
