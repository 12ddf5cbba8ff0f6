"""Status dicts: a job's status and a worker's as plain dicts with the keys of
`slabfarm status --json` and `slabfarm workers --json`, in the same order: the one schema the
CLI and the master's HTTP API share (farm/src/status_json.cpp, docs/api.md), so a script can
switch between the CLI, the API and this package. Pure functions; thread-safe.
"""

from __future__ import annotations

from .v1 import farm_pb2 as pb

FINAL_STATES = ("done", "failed", "cancelled")

_STATE_NAMES = {pb.JobStatus.QUEUED: "queued", pb.JobStatus.RUNNING: "running", pb.JobStatus.DONE: "done",
                pb.JobStatus.FAILED: "failed", pb.JobStatus.CANCELLED: "cancelled"}


def job_status_dict(s: pb.JobStatus) -> dict:
    return {"id": s.job_id,
            "state": _STATE_NAMES.get(s.state, "unknown"),
            "frames_done": s.frames_done,
            "frames_total": s.frames_total,
            "slabs_done": s.slabs_done,
            "slabs_total": s.slabs_total,
            "error": s.error,
            "outputs": list(s.outputs),
            "owner": s.owner}


def worker_dict(w: pb.WorkerStatus) -> dict:
    h = w.hello
    slabs = list(w.slabs)
    return {"id": h.worker_id,
            "hostname": h.hostname,
            "alive": w.alive,
            "threads": h.threads,
            "slabs_in_flight": w.slabs_in_flight,
            "slab": slabs[0] if slabs else None,
            "slabs": slabs,
            "milliseconds_since_heartbeat": w.milliseconds_since_heartbeat,
            "memory_bytes": h.memory_bytes,
            "isa": h.isa,
            # An older worker's hello has no version: its build id stands in.
            "version": h.version or h.build_id,
            "commit": h.git_commit,
            "build_id": h.build_id,
            "max_slabs_in_flight": h.max_slabs_in_flight,
            # A hash that is not 32 bytes shows as "", as the CLI shows it.
            "shaders": [{"name": s.name, "sha256": s.sha256.hex() if len(s.sha256) == 32 else ""} for s in h.shaders]}
