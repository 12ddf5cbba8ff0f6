"""Job: a handle on one job of a master, as `Client.submit` returns it (docs/python-client.md).

`id` is the master's job id; `status()` asks for the job's status (a dict with the keys of
`slabfarm status JOB --json`); `wait(timeout=None)` asks every `poll` seconds until the state is
done, failed or cancelled and returns that final status (it does not raise for a failed job:
look at "state" and "error"), calling `on_progress(status)` with each status that differs from
the one before; `cancel()` cancels it and returns the status the master answers.
What the submit sent is kept: `files`, `blobs_uploaded`, `bytes_uploaded`, `manifest_sha256`
(hex), `warnings` (referenced files that do not exist).

Status requests are sent again while unanswered (a master restarted meanwhile answers a copy,
docs/client-reconnect.md); `wait` fails with FarmError when the master stays silent for
`silence` seconds (default: 120 s or the client's timeout, whichever is longer, as
`slabfarm submit --wait`; the master answers nothing while it writes a frame) or when `timeout`
passes before the job ends. Thread contract: the Client's (one thread at a time).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Callable, Optional

from .connection import seconds_text
from .errors import FarmError
from .status_dicts import FINAL_STATES

if TYPE_CHECKING:
    from .client import Client


class Job:
    def __init__(self, client: "Client", job_id: str, files: int = 0, blobs_uploaded: int = 0,
                 bytes_uploaded: int = 0, manifest_sha256: str = "", warnings: Optional[list[str]] = None):
        self._client = client
        self.id = job_id
        self.files = files
        self.blobs_uploaded = blobs_uploaded
        self.bytes_uploaded = bytes_uploaded
        self.manifest_sha256 = manifest_sha256
        self.warnings = list(warnings or [])

    def __repr__(self) -> str:
        return f"Job({self.id!r})"

    def status(self, silence: Optional[float] = None) -> dict:
        for s in self._client.jobs(self.id, silence=silence):
            if s["id"] == self.id:
                return s
        raise self._client.connection.fail(f"job {self.id}: the status does not list the job")

    def wait(self, timeout: Optional[float] = None, poll: float = 0.5, silence: Optional[float] = None,
             on_progress: Optional[Callable[[dict], None]] = None) -> dict:
        silence = max(120.0, self._client.timeout) if silence is None else silence
        end = None if timeout is None else time.monotonic() + timeout
        last = None
        while True:
            s = self.status(silence=silence)
            if on_progress is not None and s != last:
                on_progress(s)
            last = s
            if s["state"] in FINAL_STATES:
                return s
            if end is not None and time.monotonic() >= end:
                raise FarmError(f"master {self._client.endpoint}: job {self.id}: still {s['state']} after "
                                f"{seconds_text(timeout)} (wait's timeout; the job goes on)")
            time.sleep(poll if end is None else max(0.0, min(poll, end - time.monotonic())))

    def cancel(self) -> dict:
        return self._client.cancel(self.id)
