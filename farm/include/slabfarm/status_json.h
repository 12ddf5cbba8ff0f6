// The JSON objects of a job and a worker (docs/api.md): ONE definition of their fields, from the
// v1 messages, for both `slabfarm status --json` / `slabfarm workers --json` (through the client
// library, which fills FarmJobStatus::json and FarmWorkerStatus::json with them) and the
// master's HTTP API (/api/v1/jobs, /api/v1/jobs/ID, /api/v1/workers). A field added here shows
// up in both, so the CLI and the API cannot drift apart.
// Thread contract: pure functions.
#pragma once

#include <nlohmann/json.hpp>

#include "slabfarm/v1/farm.pb.h"

namespace slabfarm {

// "queued", "running", "done", "failed", "cancelled" ("unknown" for a state this build lacks).
const char* jobStateText(v1::JobStatus::State state);

// {"id", "state", "frames_done", "frames_total", "slabs_done", "slabs_total", "error",
// "outputs", "owner"}: what a job list shows.
nlohmann::ordered_json jobJson(const v1::JobStatus& job);
// jobJson plus "frames": [{"frame", "state", "assembly_seconds", "slabs": [{"index", "row0",
// "rows", "state", "worker", "render_seconds"}]}]: one job's page.
nlohmann::ordered_json jobDetailJson(const v1::JobStatus& job);
// {"id", "hostname", "alive", "threads", "slabs_in_flight", "slab", "slabs", ...}: "slab" is
// the first slab in flight ("JOB/FRAME/INDEX") or null; "version" is the hello's build id.
nlohmann::ordered_json workerJson(const v1::WorkerStatus& worker);

}  // namespace slabfarm
