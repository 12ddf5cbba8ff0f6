#!/usr/bin/env python3
"""bench/farm: the farm against the in-process render, in one run (issue 5, docs/benchmarks.md).

Scene: the renderer benchmark's model (assimp-testmodels' 2CylinderEngine.glb) as a scene file
(the farm ships scene files; bench_render's ground plane and lights are added in memory, so here
the importer's defaults light and frame it), 1920x1080, S = 4, every standard layer.

Measured side by side, medians of --runs:
  1. wall time: `render --workers 0 --threads 2` vs `render -j 2` (each worker 1 thread);
  2. bytes on the wire / encoded slab payload, and the master's share of the wall time
     (assembly: shader files, Proc, stitching, PSD), from the master's per-job traffic line;
  3. re-queue latency after SIGKILL of a worker mid-frame: a master and two workers, a job
     submitted, one worker killed while it renders; latency = kill -> the master's "is silent:
     dead, N slabs re-queued" line;
  4. bundles sent once (bundle_uploads): the same job submitted twice to one master and two
     workers: scene bytes uploaded and the job's wire / payload, per submit.
Goals (issue 5): -j 2 <= 1.10 x in-process; wire / payload <= 1.01; master share <= 2 %;
re-queue <= 3 s.
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

MODEL = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"
TRAFFIC = re.compile(r"traffic: wire (\d+) bytes, slab payload (\d+) bytes \(x([\d.]+)\), "
                     r"results alone x([\d.]+); assembly ([\d.]+) s of ([\d.]+) s")


def timed(cmd: list[str]) -> tuple[float, str]:
    t0 = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    dt = time.monotonic() - t0
    if proc.returncode != 0:
        sys.exit(f"bench_farm: {' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return dt, proc.stderr


def requeue_latency(slabfarm: str, tmp: Path, size: str, subpixels: int) -> float:
    """One kill: seconds from SIGKILL of a busy worker to the master's re-queue line."""
    spool, out = tmp / "spool", tmp / "kill.psd"
    master = subprocess.Popen([slabfarm, "master", "--bind", "tcp://127.0.0.1:0", "--spool", str(spool)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    endpoint = master.stdout.readline().strip()
    lines: list[tuple[float, str]] = []

    def read():
        for line in master.stderr:
            lines.append((time.monotonic(), line))
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    workers = [subprocess.Popen([slabfarm, "worker", "--master", endpoint, "--threads", "1",
                                 "--cache", str(tmp / f"cache{i}"), "--id", f"w{i}"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for i in range(2)]
    job = tmp / "job.toml"
    job.write_text(f'scene = "{MODEL}"\noutput = "{out}"\n[render]\nsize = "{size}"\n'
                   f'subpixels = {subpixels}\nslab_rows = 64\nlayers = "all"\n')
    submit = subprocess.Popen([slabfarm, "submit", str(job), "--master", endpoint, "--wait"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        # Wait until both workers are rendering (their first slabs were assigned), then kill one.
        deadline = time.monotonic() + 60
        while not any("submitted" in l for _, l in lines) and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(2.5)
        killed = time.monotonic()
        workers[0].send_signal(signal.SIGKILL)
        while time.monotonic() < killed + 30:
            hit = [(t, l) for t, l in lines if t >= killed and "is silent: dead" in l]
            if hit:
                m = re.search(r"dead, (\d+) slabs re-queued", hit[0][1])
                if m and int(m.group(1)) == 0:
                    print("  (the killed worker had no slab in flight: not a measurement)")
                    return float("nan")
                return hit[0][0] - killed
            time.sleep(0.005)
        print("  (no re-queue line within 30 s of the kill; master log tail: " +
              " | ".join(l.strip() for _, l in lines[-3:]) + ")")
        return float("nan")
    finally:
        for p in [submit, *workers, master]:
            if p.poll() is None:
                p.kill()
            p.wait()


UPLOAD = re.compile(r"slabfarm: scene: (\d+) files, uploaded (\d+) blobs, (\d+) bytes")


class UpstreamCounter:
    """A TCP relay in front of the master: counts the bytes a client sends through it (its whole
    submit as it goes on the wire, ZMTP framing included), whatever the client's build."""

    def __init__(self, master_port: int):
        self.sent = 0
        self.listener = socket.create_server(("127.0.0.1", 0))
        self.port = self.listener.getsockname()[1]
        self.master_port = master_port
        threading.Thread(target=self._accept, daemon=True).start()

    def _accept(self):
        while True:
            try:
                client, _ = self.listener.accept()
            except OSError:
                return
            upstream = socket.create_connection(("127.0.0.1", self.master_port))
            threading.Thread(target=self._pump, args=(client, upstream, True), daemon=True).start()
            threading.Thread(target=self._pump, args=(upstream, client, False), daemon=True).start()

    def _pump(self, src, dst, counted: bool):
        try:
            while data := src.recv(1 << 16):
                if counted:
                    self.sent += len(data)
                dst.sendall(data)
        except OSError:
            pass
        finally:
            for s in (src, dst):
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass


def bundle_uploads(slabfarm: str, tmp: Path, size: str, subpixels: int) -> list[tuple[int, int, float]]:
    """Issue 12, item 4 (docs/bundles.md): a master and two workers (own caches), the same job
    submitted twice. Per submit: the bytes the client sent the master (counted by a relay on
    the wire, the submit alone: no --wait), the scene bytes it says it uploaded (-1 for a build
    that does not say), and the job's wire / payload from the master's traffic line (all its
    traffic, the workers' fetches included)."""
    spool = tmp / "spool"
    master = subprocess.Popen([slabfarm, "master", "--bind", "tcp://127.0.0.1:0", "--spool", str(spool)],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    endpoint = master.stdout.readline().strip()
    relay = UpstreamCounter(int(endpoint.rsplit(":", 1)[1]))
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(master.stderr), daemon=True)
    reader.start()
    workers = [subprocess.Popen([slabfarm, "worker", "--master", endpoint, "--threads", "1",
                                 "--cache", str(tmp / f"cache{i}"), "--id", f"w{i}"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for i in range(2)]
    out = []
    try:
        for k in range(2):
            job = tmp / f"job{k}.toml"
            job.write_text(f'scene = "{MODEL}"\noutput = "{tmp / f"b{k}.psd"}"\n[render]\nsize = "{size}"\n'
                           f'subpixels = {subpixels}\nlayers = "all"\n')
            before = relay.sent
            _, err = timed([slabfarm, "submit", str(job), "--master", f"tcp://127.0.0.1:{relay.port}"])
            time.sleep(0.2)  # the relay's last reads
            wire = relay.sent - before
            m = UPLOAD.search(err)
            deadline = time.monotonic() + 600
            while time.monotonic() < deadline and not any(f"job j{k + 1} traffic" in l for l in lines):
                time.sleep(0.05)
            traffic = [TRAFFIC.search(l) for l in lines if f"job j{k + 1} traffic" in l]
            out.append((wire, int(m.group(3)) if m else -1,
                        float(traffic[0].group(3)) if traffic and traffic[0] else float("nan")))
    finally:
        relay.listener.close()
        for p in [*workers, master]:
            if p.poll() is None:
                p.terminate()
            p.wait()
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--slabfarm", default=os.environ.get("SLABFARM_BIN", "build/bin/slabfarm"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--kills", type=int, default=5)
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--subpixels", type=int, default=4)
    ap.add_argument("--bundle-runs", type=int, default=3, help="runs of bundle_uploads (0: skip)")
    a = ap.parse_args()
    common = [MODEL, "--size", a.size, "--subpixels", str(a.subpixels), "--layers", "all"]
    local, farm, ratio, share, results_only = [], [], [], [], []
    with tempfile.TemporaryDirectory(prefix="slabfarm-farm-bench-") as d:
        tmp = Path(d)
        for run in range(a.runs):
            t_local, _ = timed([a.slabfarm, "render", *common, "-o", str(tmp / "local.psd"),
                                "--workers", "0", "--threads", "2"])
            t_farm, err = timed([a.slabfarm, "render", *common, "-o", str(tmp / "farm.psd"), "-j", "2"])
            local.append(t_local)
            farm.append(t_farm)
            same = (tmp / "local.psd").read_bytes() == (tmp / "farm.psd").read_bytes()
            m = TRAFFIC.search(err)
            if m:
                ratio.append(float(m.group(3)))
                share.append(100 * float(m.group(5)) / t_farm)
                results_only.append(float(m.group(4)))
            print(f"run {run + 1}: in-process {t_local:.3f} s, -j 2 {t_farm:.3f} s, x{t_farm / t_local:.3f}, "
                  f"PSDs identical: {same}" + (f", wire/payload {m.group(3)}, master {share[-1]:.2f} %" if m else
                                                ", no traffic line in the log") +
                  (f", results alone {results_only[-1]:.4f}" if m else ""))
        kills = []
        for k in range(a.kills):
            sub = tmp / f"kill{k}"
            sub.mkdir()
            lat = requeue_latency(a.slabfarm, sub, a.size, a.subpixels)
            kills.append(lat)
            print(f"kill {k + 1}: re-queue latency {lat:.3f} s")
    med = statistics.median
    if farm:
        print(f"-j 2 / in-process (median {med(farm):.3f} s / {med(local):.3f} s): {med(farm) / med(local):.3f}"
              f"  goal <= 1.10")
    if ratio:
        print(f"wire / payload (median; all traffic, scene bundles included): {med(ratio):.4f}  goal <= 1.01")
        print(f"result messages / payload (median): {med(results_only):.4f}")
        print(f"master share of the wall time (median): {med(share):.2f} %  goal <= 2 %")
    good = [k for k in kills if k == k]
    if good:
        print(f"re-queue latency after SIGKILL (median of {len(good)}): {med(good):.3f} s  goal <= 3 s")
    uploads = []
    for r in range(a.bundle_runs):
        with tempfile.TemporaryDirectory(prefix="slabfarm-bundle-bench-") as d:
            uploads.append(bundle_uploads(a.slabfarm, Path(d), a.size, a.subpixels))
        print(f"bundles run {r + 1}: " + ", ".join(
            f"submit {i + 1}: client -> master {w} bytes, scene bytes said {b}, job wire/payload {x:.4f}"
            for i, (w, b, x) in enumerate(uploads[-1])))
    if uploads:
        for i in range(2):
            print(f"submit {i + 1} of the same scene (median of {len(uploads)}): client -> master "
                  f"{med(u[i][0] for u in uploads)} bytes, job wire / payload {med(u[i][2] for u in uploads):.4f}")


if __name__ == "__main__":
    main()
