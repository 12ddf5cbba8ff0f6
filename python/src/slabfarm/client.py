"""Client: a connection to a slabfarm master for Python programs (docs/python-client.md) —
what `slabfarm submit / status / cancel / workers` do, over the same protocol
(docs/protocol.md, "Client <-> master"), with the same bundles and keys.

    c = slabfarm.Client("tcp://127.0.0.1:7450", key="alice.key", master_key="master.pub")
    job = c.submit("shot.toml")          # a job file's path or its TOML text
    final = job.wait()                   # {"id", "state": "done", "outputs": [...], ...}
    c.workers()                          # [{"id", "alive", "isa", ...}, ...]

submit, as client/src/farm_client.cpp's: reads the job (job_file.py), asks the master whether
it takes such a job (a check_only submit: a job over its limits costs no upload), makes the
scene's manifest (scene_manifest.py, the CLI's bytes), offers it (bundle_offer), uploads the
blobs the master answers it lacks (blob_chunk, 1 MiB each, in offset order), then submits
(JobSubmit: the settings as (key, text) pairs, the shaders, the bundle reference, output
pattern, priority). An unchanged scene submitted again, by this package or by the CLI, uploads
nothing. submit and cancel are sent once; status and workers again while unanswered.

Errors are FarmError (one line; the master's refusals after its endpoint). Ownership: owns its
Connection (close() or `with`). Thread contract: one thread at a time (a ZeroMQ socket).
"""

from __future__ import annotations

import os
import time
from typing import Optional, Union

from . import scene_manifest as manifests
from .connection import Connection
from .curve_keys import KeyArgument, client_keys
from .errors import FarmError
from .job import Job
from .job_file import JobFile, read_job
from .status_dicts import job_status_dict, worker_dict
from .v1 import farm_pb2 as pb

DEFAULT_ENDPOINT = "tcp://127.0.0.1:7450"
DEFAULT_TIMEOUT = 10.0
BLOB_CHUNK_BYTES = 1 << 20
# What a master that reads only JobSubmit.job_toml finds: a key it refuses by name
# (farm/src/job_settings_wire.cpp, kJobTomlForOldMasters).
JOB_TOML_FOR_OLD_MASTERS = ('# this job\'s settings are in JobSubmit.settings (docs/protocol.md, "Job settings")\n'
                            "requires_a_master_that_reads_JobSubmit_settings = true\n")


class Client:
    def __init__(self, endpoint: Optional[str] = None, key: KeyArgument = None,
                 master_key: Union[None, str, os.PathLike] = None, timeout: float = DEFAULT_TIMEOUT):
        self.endpoint = endpoint or os.environ.get("SLABFARM_MASTER") or DEFAULT_ENDPOINT
        self.timeout = float(timeout)
        self.connection = Connection(self.endpoint, self.timeout, client_keys(key, master_key))

    def close(self) -> None:
        self.connection.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ---- jobs

    def submit(self, job: Union[str, os.PathLike], output: Optional[str] = None, priority: int = 0) -> Job:
        """Submits a job file (its path, or its TOML text). `output` overrides the job's output
        pattern: a path on the master's disk, under one of its output roots or relative to the
        first (docs/output-roots.md)."""
        if not -2**31 <= priority < 2**31:
            raise FarmError(f"priority {priority}: must be a 32-bit integer")
        spec = read_job(job)
        pattern = output if output is not None else spec.output
        if not pattern:
            raise FarmError(f"{spec.name}: no output: give output= or output in the job file")
        if not spec.demo and spec.scene is None:
            raise FarmError(f"{spec.name}: no scene: a farm job names its scene file")
        self._check(spec)  # before the scene is read or uploaded
        scene = manifests.demo_manifest() if spec.demo else manifests.scene_manifest(spec.scene)
        c = self.connection
        first_id = c.next_request_id

        offer = pb.Envelope()
        offer.bundle_offer.manifest_sha256 = scene.sha256
        wanted = c.request(offer, "blobs_wanted", [(pb.PayloadFrame.MANIFEST, scene.bytes)])
        blobs = uploaded = 0
        for entry in wanted.blobs_wanted.entries:
            if entry >= len(scene.files):
                raise c.fail(f"blobs_wanted names entry {entry}, past the manifest")
            data = manifests.read_blob(scene, entry)
            self._send_blob(scene.files[entry].sha256, data)
            blobs += 1
            uploaded += len(data)

        m = pb.Envelope()
        s = m.submit
        self._fill_settings(s, spec)
        s.bundle.sha256 = scene.archive_sha256
        s.bundle.size = scene.archive_size
        s.bundle.scene_path = scene.scene_name
        s.bundle.manifest_sha256 = scene.sha256
        s.bundle.manifest_size = len(scene.bytes)
        s.output_pattern = pattern
        s.priority = priority
        request_id = c.send(m)
        # A refused blob chunk is answered with an error echoing its id: it fails the submit.
        e = c.reply(range(first_id, request_id + 1), "submitted", time.monotonic() + self.timeout)
        if not e.submitted.job_id:
            raise c.fail("submitted, but no job id in the reply")
        return Job(self, e.submitted.job_id, len(scene.files), blobs, uploaded, scene.sha256.hex(), scene.warnings)

    def jobs(self, job_id: str = "", silence: Optional[float] = None) -> list[dict]:
        """The status of one job (its id) or of every job the master knows (empty)."""
        ask = pb.Envelope()
        ask.status_request.job_id = job_id
        reply = self.connection.request_following(ask, "status", silence)
        return [job_status_dict(j) for j in reply.status.jobs]

    def job(self, job_id: str) -> Job:
        """A handle on a job submitted earlier (by this client, the CLI or another)."""
        return Job(self, job_id)

    def cancel(self, job_id: str) -> dict:
        m = pb.Envelope()
        m.job_cancel.job_id = job_id
        reply = self.connection.request(m, "status")
        for j in reply.status.jobs:
            if j.job_id == job_id:
                return job_status_dict(j)
        raise self.connection.fail(f"job {job_id}: the cancel's reply does not list the job")

    def workers(self) -> list[dict]:
        ask = pb.Envelope()
        ask.list_workers.SetInParent()
        reply = self.connection.request_following(ask, "workers")
        return [worker_dict(w) for w in reply.workers.workers]

    # ---- submit's parts

    @staticmethod
    def _fill_settings(s: pb.JobSubmit, spec: JobFile) -> None:
        for key, value in spec.settings:
            s.settings.settings.add(key=key, value=value)
        for shader in spec.shaders:
            use = s.settings.shaders.add(name=shader.name)
            for key, value in shader.params:
                use.params.add(key=key, value=value)
        s.settings.SetInParent()  # present even when the job sets nothing: the master reads it
        s.job_toml = JOB_TOML_FOR_OLD_MASTERS

    def _check(self, spec: JobFile) -> None:
        """A check_only submit (docs/limits.md). Only LIMIT_EXCEEDED refuses: an older master
        refuses any check (the bundle is missing), and the submit itself then gets the answer."""
        m = pb.Envelope()
        self._fill_settings(m.submit, spec)
        m.submit.check_only = True
        c = self.connection
        request_id = c.send(m)
        e = c.first_matching(lambda e: e.request_id == request_id and e.WhichOneof("body") in ("submitted", "error"),
                             time.monotonic() + self.timeout)
        if e.WhichOneof("body") == "error" and e.error.code == pb.ErrorReply.LIMIT_EXCEEDED:
            raise c.fail(e.error.message)

    def _send_blob(self, sha256: bytes, data: bytes) -> None:
        offset = 0
        while True:  # an empty file is one empty chunk
            chunk = pb.Envelope()
            chunk.blob_chunk.sha256 = sha256
            chunk.blob_chunk.offset = offset
            chunk.blob_chunk.total_size = len(data)
            piece = data[offset:offset + BLOB_CHUNK_BYTES]
            self.connection.send(chunk, [(pb.PayloadFrame.BLOB_BYTES, piece)])
            offset += len(piece)
            if offset >= len(data):
                return
