#!/usr/bin/env python3
"""bench/farm/chaos.py: the farm under chaos (issue 12, item 6; docs/testing.md, "The chaos test").

During one many-frame job followed by `slabfarm submit --wait`, a random worker is SIGKILLed
every few seconds (and a fresh one started in its place, so the farm keeps going) and the
master is SIGKILLed once, mid-job, and started again on the same --spool and endpoint. Checked
at the end: `submit --wait` exited 0 (it followed the job across the restart), every frame is
byte-identical to the in-process render (`render --workers 0`), no AtomicFile temporary
(".NAME.tmp-XXXXXX") is left beside the outputs or in the spool. The randomness (which worker,
when, after which frame the master goes) comes from one seed, printed first, so a failure can
be replayed with --seed.

The short variant runs in `make test` (tests/farm/test_chaos.py imports run_chaos); this
script is the long one: `bench/farm/chaos.py --minutes 5` (frames calibrated so the job lasts
about that long; --master-kills K kills the master K times).
"""
from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path


def _env() -> dict:
    return {k: v for k, v in os.environ.items() if k not in ("SLABFARM_SHADER_PATH", "SLABFARM_MASTER")}


class _Proc:
    """A child whose stderr lines are collected (with arrival times) by a thread."""

    def __init__(self, args: list[str]):
        self.args = args
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
        self.lines: list[tuple[float, str]] = []
        self.out: list[str] = []
        self._threads = [threading.Thread(target=self._read, args=(self.proc.stderr, True), daemon=True),
                         threading.Thread(target=self._read, args=(self.proc.stdout, False), daemon=True)]
        for t in self._threads:
            t.start()

    def _read(self, stream, is_err: bool):
        for line in stream:
            (self.lines.append((time.monotonic(), line.rstrip("\n"))) if is_err else self.out.append(line.rstrip("\n")))

    def first_stdout(self, timeout: float) -> str:
        end = time.monotonic() + timeout
        while not self.out:
            if time.monotonic() > end or self.proc.poll() is not None:
                raise RuntimeError(f"{self.args[1]} printed nothing on stdout:\n" + self.log())
            time.sleep(0.01)
        return self.out[0]

    def log(self) -> str:
        for t in self._threads:
            t.join(0.2 if self.proc.poll() is None else 5)
        return "\n".join(l for _, l in self.lines)

    def kill(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.kill()


@dataclass
class ChaosReport:
    seed: int
    frames: int
    wait_exit: int = -1
    wait_stderr: str = ""
    worker_kills: int = 0
    master_kills: int = 0
    seconds: float = 0.0
    mismatched: list[int] = field(default_factory=list)
    missing: list[int] = field(default_factory=list)
    strays: list[str] = field(default_factory=list)
    master_log: str = ""

    def ok(self) -> bool:
        return self.wait_exit == 0 and not self.mismatched and not self.missing and not self.strays

    def summary(self) -> str:
        return (f"seed {self.seed}: {self.frames} frames in {self.seconds:.1f} s, {self.worker_kills} worker kills, "
                f"{self.master_kills} master kills; submit --wait exit {self.wait_exit}; "
                f"frames differing {self.mismatched or 'none'}, missing {self.missing or 'none'}, "
                f"temporaries {self.strays or 'none'}")


def run_chaos(slabfarm: str, tmp: Path, job: Path, pattern: str, reference: str, frames: int, seed: int,
              workers: int = 3, kill_every: tuple[float, float] = (1.5, 3.0), master_kills: int = 1,
              timeout: float = 240.0, log=print) -> ChaosReport:
    """Runs the job `job` (its output `pattern`, frames 0..frames-1 named with #### like the
    in-process `reference` pattern, already rendered) on a fresh farm under chaos; returns what
    was seen. `log` gets one line per kill."""
    rng = random.Random(seed)
    report = ChaosReport(seed=seed, frames=frames)
    spool = tmp / "spool"
    # When the master goes: after a random frame of the first half (never before the first).
    kill_after = sorted(rng.sample(range(1, max(2, frames // 2 + 1)), k=min(master_kills, max(1, frames // 2))))
    roots = ["--output-root", str(Path(pattern).parent)]  # where the job's frames go
    master = _Proc([slabfarm, "master", "--bind", "tcp://127.0.0.1:0", "--spool", str(spool), *roots])
    endpoint = master.first_stdout(60)
    generation = 0

    def start_worker(n: int) -> _Proc:
        nonlocal generation
        generation += 1
        return _Proc([slabfarm, "worker", "--master", endpoint, "--id", f"w{n}-{generation}", "--threads", "1",
                      "--cache", str(tmp / f"cache-{n}"), "--staging", str(tmp / f"staging-{n}-{generation}")])

    crew = {n: start_worker(n) for n in range(workers)}
    t0 = time.monotonic()
    waiting = _Proc([slabfarm, "submit", str(job), "--master", endpoint, "--wait"])
    logs = []
    written_before = 0  # "wrote" lines of the masters already killed
    try:
        next_kill = time.monotonic() + rng.uniform(*kill_every)
        while waiting.proc.poll() is None:
            if time.monotonic() - t0 > timeout:
                raise RuntimeError(f"the job did not end in {timeout} s")
            written = written_before + sum(": wrote " in l for _, l in master.lines)
            if kill_after and written >= kill_after[0]:
                kill_after.pop(0)
                master.kill()
                report.master_kills += 1
                logs.append(master.log())
                written_before += sum(": wrote " in l for _, l in master.lines)
                log(f"  {time.monotonic() - t0:5.1f} s: master killed after {written} frames; started again")
                master = _Proc([slabfarm, "master", "--bind", endpoint, "--spool", str(spool), *roots])
                if master.first_stdout(60) != endpoint:
                    raise RuntimeError("the restarted master is not on " + endpoint)
            if time.monotonic() >= next_kill:
                n = rng.randrange(workers)
                crew[n].kill()
                report.worker_kills += 1
                crew[n] = start_worker(n)
                log(f"  {time.monotonic() - t0:5.1f} s: worker {n} killed, w{n}-{generation} started")
                next_kill = time.monotonic() + rng.uniform(*kill_every)
            time.sleep(0.02)
        report.seconds = time.monotonic() - t0
        report.wait_exit = waiting.proc.returncode
        report.wait_stderr = waiting.log()
    finally:
        for p in [waiting, *crew.values()]:
            p.kill()
        master.stop()
        logs.append(master.log())
        report.master_log = "\n--- master started again ---\n".join(logs)
    for f in range(frames):
        got = Path(pattern.replace("####", f"{f:04d}"))
        want = Path(reference.replace("####", f"{f:04d}"))
        if not got.exists():
            report.missing.append(f)
        elif got.read_bytes() != want.read_bytes():
            report.mismatched.append(f)
    for folder in {Path(pattern).parent, spool}:
        report.strays += sorted(str(p) for p in folder.rglob("*") if ".tmp-" in p.name)
    return report


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--slabfarm", default=os.environ.get("SLABFARM_BIN", "build/bin/slabfarm"))
    ap.add_argument("--minutes", type=float, default=2.0, help="about how long the job lasts")
    ap.add_argument("--seed", type=int, default=None)
    ap.add_argument("--workers", type=int, default=3)
    ap.add_argument("--master-kills", type=int, default=1)
    ap.add_argument("--size", default="96x54")
    a = ap.parse_args()
    seed = a.seed if a.seed is not None else random.SystemRandom().randrange(1 << 31)
    print(f"chaos: seed {seed} (replay with --seed {seed})", flush=True)
    with tempfile.TemporaryDirectory(prefix="slabfarm-chaos-") as d:
        tmp = Path(d)
        settings = f'size = "{a.size}"\nsubpixels = 2\nslab_rows = 8\nlayers = "all"\nthreads = 1\n'
        # Calibration: 4 frames in-process, one thread, give the frames the job needs.
        probe = tmp / "probe.toml"
        probe.write_text(f'demo = true\noutput = "{tmp / "probe_####.psd"}"\n[render]\n{settings}frames = "0-3"\n')
        t = time.monotonic()
        subprocess.run([a.slabfarm, "render", "--job", str(probe), "--workers", "0"], check=True, env=_env(),
                       capture_output=True)
        per_frame = (time.monotonic() - t) / 4
        frames = max(12, int(a.minutes * 60 / per_frame))
        pattern, reference = str(tmp / "farm_####.psd"), str(tmp / "ref_####.psd")
        job = tmp / "job.toml"
        job.write_text(f'demo = true\noutput = "{pattern}"\n[render]\n{settings}frames = "0-{frames - 1}"\n')
        print(f"chaos: {frames} frames of {a.size} ({per_frame:.2f} s each in-process); rendering the reference",
              flush=True)
        subprocess.run([a.slabfarm, "render", "--job", str(job), "-o", reference, "--workers", "0"], check=True,
                       env=_env(), capture_output=True)
        report = run_chaos(a.slabfarm, tmp, job, pattern, reference, frames, seed, workers=a.workers,
                           master_kills=a.master_kills, timeout=max(240.0, a.minutes * 60 * 4))
        print("chaos: " + report.summary())
        if not report.ok():
            print("submit --wait said:\n" + report.wait_stderr[-3000:], file=sys.stderr)
            sys.exit(1)


if __name__ == "__main__":
    main()
