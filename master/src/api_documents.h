// The JSON documents of the master's HTTP API (docs/api.md), each a pure function of a published
// MasterSnapshot: /api/v1/status, /api/v1/jobs, /api/v1/jobs/ID, /api/v1/workers. The job and
// worker objects are slabfarm/status_json.h's, the ones the CLI's --json prints. The HTTP side
// is admin-only read (a token off loopback): every job is shown, whoever owns it.
// Thread contract: pure functions; called on the HTTP server's threads.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "master_snapshot.h"

namespace slabfarm::master {

// {"version", "uptime_seconds", "endpoint", "keyed", "master_run", "jobs_total",
// "jobs_by_state": {"queued", "running", "done", "failed", "cancelled"}, "workers_total",
// "workers_alive", "queue_depth", "slabs_completed"}.
nlohmann::ordered_json statusDocument(const MasterSnapshot& s);
// {"jobs": [jobJson...]}, in id order.
nlohmann::ordered_json jobsDocument(const MasterSnapshot& s);
// jobDetailJson of the job `id`; none when the snapshot has no such job.
std::optional<nlohmann::ordered_json> jobDocument(const MasterSnapshot& s, const std::string& id);
// {"workers": [workerJson...]}, in id order.
nlohmann::ordered_json workersDocument(const MasterSnapshot& s);

}  // namespace slabfarm::master
