"""Fixtures for the farm suite (docs/farm.md "Tests"): the slabfarm binary, test scenes (the
render suite's glTF writer), and daemons run as child processes — a master on
tcp://127.0.0.1:<free port> and workers connected to it — whose stderr is read line by line
with the time each line arrived, so a test can wait for a log line and measure latencies.

Every wait has a hard timeout; every daemon is stopped (SIGTERM, then SIGKILL) at teardown.
Environment: SLABFARM_BIN (required: the suite fails, it does not skip, without it).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "render"))

import scenes  # noqa: E402  (the render suite's scenes, imported, not copied)
from gltf_writer import Gltf, box, plane_y  # noqa: E402

TIMEOUT = 60  # seconds: any single command or wait; a hang fails the test instead of the suite


@pytest.fixture(scope="session")
def slabfarm_bin() -> str:
    path = os.environ.get("SLABFARM_BIN")
    if not path:
        pytest.fail("SLABFARM_BIN is not set: the farm suite needs it (see conftest.py)", pytrace=False)
    if not os.access(path, os.X_OK):
        pytest.fail(f"SLABFARM_BIN={path} is not an executable file", pytrace=False)
    return path


def env_without_shader_path() -> dict:
    return {k: v for k, v in os.environ.items() if k not in ("SLABFARM_SHADER_PATH", "SLABFARM_MASTER")}


def run(slabfarm_bin: str, *args, timeout: float = TIMEOUT, cwd=None) -> subprocess.CompletedProcess:
    proc = subprocess.run([slabfarm_bin, *map(str, args)], capture_output=True, text=True,
                          timeout=timeout, env=env_without_shader_path(), cwd=cwd)
    assert proc.returncode >= 0, f"killed by signal {-proc.returncode}: {args}\n{proc.stderr}"
    return proc


def ok(proc: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert proc.returncode == 0, f"exit {proc.returncode}: {proc.args}\n{proc.stderr}"
    return proc


class Daemon:
    """A `slabfarm master` or `slabfarm worker` child; its stderr lines with arrival times."""

    def __init__(self, slabfarm_bin: str, *args, env: dict | None = None):
        self.args = [slabfarm_bin, *map(str, args)]
        self.proc = subprocess.Popen(self.args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, env=env_without_shader_path() if env is None else env)
        self.lines: list[tuple[float, str]] = []
        self.stdout: list[str] = []
        self._cv = threading.Condition()
        self._threads = [threading.Thread(target=self._read, args=(self.proc.stderr, self.lines), daemon=True),
                         threading.Thread(target=self._read, args=(self.proc.stdout, self.stdout), daemon=True)]
        for t in self._threads:
            t.start()

    def _read(self, stream, into):
        for line in stream:
            with self._cv:
                into.append((time.monotonic(), line.rstrip("\n")) if into is self.lines else line.rstrip("\n"))
                self._cv.notify_all()

    def wait_for(self, pred, timeout: float = TIMEOUT, what: str = "a line", after: float = 0.0) -> tuple[float, str]:
        """The first stderr line (arrival time, text) that arrived after `after` (a
        time.monotonic() value) and for which pred(text) holds; fails after timeout seconds,
        or when the daemon has ended and its output is read to the end."""
        end = time.monotonic() + timeout
        seen = 0
        with self._cv:
            while True:
                for t, text in self.lines[seen:]:
                    if t > after and pred(text):
                        return t, text
                seen = len(self.lines)
                if not self._threads[0].is_alive():
                    pytest.fail(f"{self.args[1]} ended ({self.proc.poll()}) before {what}; log:\n{self.log()}")
                left = end - time.monotonic()
                if left <= 0:
                    pytest.fail(f"{what} not seen in {timeout} s from {self.args[1]}; log:\n{self.log()}")
                self._cv.wait(min(left, 0.1))

    def first_stdout_line(self, timeout: float = TIMEOUT) -> str:
        end = time.monotonic() + timeout
        with self._cv:
            while not self.stdout:
                left = end - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    pytest.fail(f"{self.args[1]} printed nothing on stdout; log:\n{self.log()}")
                self._cv.wait(min(left, 0.1))
            return self.stdout[0]

    def log(self) -> str:
        return "\n".join(text for _, text in self.lines)

    def stop(self, sig=signal.SIGTERM, timeout: float = 10) -> int:
        """Sends sig and waits; SIGKILL after timeout. Returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for t in self._threads:
            t.join(5)
        return self.proc.returncode


class Farm:
    """A master and its workers, started by start_master/start_worker, stopped at teardown."""

    def __init__(self, slabfarm_bin: str, tmp: Path):
        self.bin = slabfarm_bin
        self.tmp = tmp
        self.master: Daemon | None = None
        self.endpoint = ""
        self.workers: dict[str, Daemon] = {}

    def start_master(self, *roots) -> Daemon:
        """The master, its output roots `roots` (default: the test's folder, where its jobs write)."""
        given = [a for r in (roots or (self.tmp,)) for a in ("--output-root", r)]
        self.master = Daemon(self.bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", self.tmp / "spool", *given)
        self.endpoint = self.master.first_stdout_line()
        assert self.endpoint.startswith("tcp://127.0.0.1:"), self.endpoint
        return self.master

    def start_worker(self, worker_id: str, threads: int = 1) -> Daemon:
        w = Daemon(self.bin, "worker", "--master", self.endpoint, "--id", worker_id, "--threads", threads,
                   "--cache", self.tmp / f"cache-{worker_id}")
        self.workers[worker_id] = w
        self.master.wait_for(lambda l: f"worker {worker_id} joined" in l, what=f"{worker_id} joining")
        return w

    def client(self, *args, timeout: float = TIMEOUT) -> subprocess.CompletedProcess:
        return run(self.bin, *args, "--master", self.endpoint, timeout=timeout)

    def stop(self) -> dict[str, int]:
        codes = {name: w.stop() for name, w in self.workers.items()}
        if self.master:
            codes["master"] = self.master.stop()
        return codes


@pytest.fixture
def farm(slabfarm_bin, tmp_path):
    f = Farm(slabfarm_bin, tmp_path)
    yield f
    f.stop()


def rich_scene(folder: Path) -> Path:
    return scenes.rich_scene().write(folder / "rich.gltf")


def meshless_scene(folder: Path) -> Path:
    """A scene file that parses (a camera and a light) but has nothing to render."""
    g = Gltf()
    g.node("camera", camera=g.perspective(0.8), translation=(0, 1, 5))
    g.node("light", light=g.light("point", 10.0), translation=(0, 3, 0))
    return g.write(folder / "empty.gltf")


def job_file(folder: Path, name: str, scene: Path, output: str, **render) -> Path:
    lines = [f'scene = "{scene}"', f'output = "{output}"', "[render]"]
    for k, v in render.items():
        lines.append(f"{k} = {v!r}" if isinstance(v, str) else f"{k} = {v}")
    path = folder / name
    path.write_text("\n".join(lines).replace("'", '"') + "\n")
    return path
