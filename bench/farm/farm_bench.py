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
     dead, N slabs re-queued" line.
  4. the tail of a frame (issue 12): a master and two one-thread workers render one frame of
     the demo (its defaults, as `render --demo`) and of the model; tail = (last slab's end - the median slab's end) / the frame's
     wall time (first assignment to last slab end), from the workers' log lines ("assigned",
     "rendered in") as they arrive, so any master can be measured; with --before BIN, that
     binary (e.g. a build of main) side by side with --slabfarm, alternating. The master's own
     per-frame line ("frame N: K slabs, wall ..., tail ... %"), when it prints one, is shown too;
  5. bundles sent once (bundle_uploads): the same job submitted twice to one master and two
     workers: scene bytes uploaded and the job's wire / payload, per submit.
Goals (issue 5): -j 2 <= 1.10 x in-process; wire / payload <= 1.01; master share <= 2 %;
re-queue <= 3 s. Issue 12: tail <= 5 % on the demo and on the model.
--parts picks what runs (wall,kill,tail; all by default).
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
MASTER_TAIL = re.compile(r"frame (-?\d+): (\d+) slabs, wall ([\d.]+) s, median slab end ([\d.]+) s, tail ([\d.]+) %")
WORKER_SLAB = re.compile(r"job (\S+) frame (-?\d+) slab (\d+) \(rows (\d+)-(\d+)\): (assigned|rendered in)( [\d.]+)?")
TRAFFIC = re.compile(r"traffic: wire (\d+) bytes, slab payload (\d+) bytes \(x([\d.]+)\), "
                     r"results alone x([\d.]+); assembly ([\d.]+) s of ([\d.]+) s")


def timed(cmd: list[str]) -> tuple[float, str]:
    t0 = time.monotonic()
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    dt = time.monotonic() - t0
    if proc.returncode != 0:
        sys.exit(f"bench_farm: {' '.join(cmd)} failed ({proc.returncode}):\n{proc.stderr[-2000:]}")
    return dt, proc.stderr


def curve_keys(slabfarm: str, tmp: Path) -> tuple[list[str], list[str], list[str]]:
    """Keys for a keyed farm (docs/keys.md): the master's, the workers' and the client's options."""
    pubs = {}
    for who in ("master", "worker", "client"):
        subprocess.run([slabfarm, "keygen", str(tmp / who)], check=True, capture_output=True)
        pubs[who] = [l for l in (tmp / f"{who}.pub").read_text().splitlines() if not l.startswith("#")][0]
    (tmp / "authorized").write_text(f"worker {pubs['worker']} w\nclient {pubs['client']} c\n")
    peer = lambda who: ["--key", str(tmp / f"{who}.key"), "--master-key", str(tmp / "master.pub")]
    return ["--key", str(tmp / "master.key"), "--authorized", str(tmp / "authorized")], peer("worker"), peer("client")


def requeue_latency(slabfarm: str, tmp: Path, size: str, subpixels: int, keys: bool = False) -> float:
    """One kill: seconds from SIGKILL of a busy worker to the master's re-queue line; with
    `keys`, the farm runs with CURVE keys."""
    spool, out = tmp / "spool", tmp / "kill.psd"
    master_keys, worker_keys, client_keys = curve_keys(slabfarm, tmp) if keys else ([], [], [])
    master = subprocess.Popen([slabfarm, "master", "--bind", "tcp://127.0.0.1:0", "--spool", str(spool),
                               "--output-root", str(tmp), *master_keys],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    endpoint = master.stdout.readline().strip()
    lines: list[tuple[float, str]] = []

    def read():
        for line in master.stderr:
            lines.append((time.monotonic(), line))
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    workers = [subprocess.Popen([slabfarm, "worker", "--master", endpoint, "--threads", "1",
                                 "--cache", str(tmp / f"cache{i}"), "--id", f"w{i}", *worker_keys],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL) for i in range(2)]
    job = tmp / "job.toml"
    job.write_text(f'scene = "{MODEL}"\noutput = "{out}"\n[render]\nsize = "{size}"\n'
                   f'subpixels = {subpixels}\nslab_rows = 64\nlayers = "all"\n')
    submit = subprocess.Popen([slabfarm, "submit", str(job), "--master", endpoint, "--wait", *client_keys],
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
    master = subprocess.Popen([slabfarm, "master", "--bind", "tcp://127.0.0.1:0", "--spool", str(spool),
                               "--output-root", str(tmp)],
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


class Farm:
    """A master and `workers` one-thread workers on loopback, every log line kept with its arrival time."""

    def __init__(self, slabfarm: str, tmp: Path, workers: int = 2):
        self.slabfarm, self.lines = slabfarm, []
        self.master = subprocess.Popen([slabfarm, "master", "--bind", "tcp://127.0.0.1:0", "--spool", str(tmp / "spool"),
                                        "--output-root", str(tmp)],
                                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.endpoint = self.master.stdout.readline().strip()
        self._follow("master", self.master.stderr)
        self.workers = [subprocess.Popen([slabfarm, "worker", "--master", self.endpoint, "--threads", "1",
                                          "--cache", str(tmp / f"cache{i}"), "--id", f"w{i}"],
                                         stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                        for i in range(workers)]
        for i, w in enumerate(self.workers):
            self._follow(f"w{i}", w.stderr)
        deadline = time.monotonic() + 30
        while self.count("master", " joined (") < workers and time.monotonic() < deadline:
            time.sleep(0.01)

    def _follow(self, source: str, stream) -> None:
        def read():
            for line in stream:
                self.lines.append((time.monotonic(), source, line.rstrip("\n")))
        threading.Thread(target=read, daemon=True).start()

    def count(self, source: str, text: str) -> int:
        return sum(1 for _, s, l in list(self.lines) if s == source and text in l)

    def stop(self) -> None:
        for p in [*self.workers, self.master]:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in [*self.workers, self.master]:
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def farm_tail(slabfarm: str, tmp: Path, job: str) -> dict:
    """One single-frame job through Farm: its tail from the workers' lines, and the master's own line."""
    tmp.mkdir(parents=True)
    farm = Farm(slabfarm, tmp)
    try:
        (tmp / "job.toml").write_text(job.format(out=tmp / "out.psd"))
        timed([slabfarm, "submit", str(tmp / "job.toml"), "--master", farm.endpoint, "--wait", "--timeout", "600"])
        assigned, ended = {}, {}
        for t, source, line in list(farm.lines):
            m = WORKER_SLAB.search(line) if source != "master" else None
            if m:
                key = (m.group(2), m.group(3))
                book = assigned if m.group(6) == "assigned" else ended
                book.setdefault(key, (t, int(m.group(4)), int(m.group(5)), float(m.group(7) or 0)))
        start = min(v[0] for v in assigned.values())
        ends = sorted(v[0] for v in ended.values())
        wall = ends[-1] - start
        mine = [MASTER_TAIL.search(l) for _, s, l in farm.lines if s == "master"]
        mine = [m for m in mine if m]
        return {"tail": (ends[-1] - ends[(len(ends) - 1) // 2]) / wall, "wall": wall, "slabs": len(ends),
                "slab_seconds": sorted((y0, y1, s) for _, y0, y1, s in ended.values()),
                "master": float(mine[0].group(5)) / 100 if mine else None,
                "plan": next((l.split("submitted: ", 1)[1] for _, s, l in farm.lines if s == "master" and "submitted: " in l), "")}
    finally:
        farm.stop()


def tail_part(a: argparse.Namespace, tmp: Path) -> None:
    # The demo as `render --demo` renders it by default (640x360, S = 4); the model as above.
    render = f'[render]\nsize = "{a.size}"\nsubpixels = {a.subpixels}\nlayers = "all"\n'
    scenes = {"demo": 'demo = true\noutput = "{out}"\n',
              "model": f'scene = "{MODEL}"\noutput = "{{out}}"\n' + render}
    sides = [("before", a.before)] if a.before else []
    sides.append(("after", a.slabfarm))
    tails: dict[tuple[str, str], list[float]] = {}
    for run in range(a.tail_runs):
        for scene, job in scenes.items():
            for side, binary in sides:
                r = farm_tail(binary, tmp / f"tail-{run}-{scene}-{side}", job)
                tails.setdefault((scene, side), []).append(r["tail"])
                own = f", master's line {100 * r['master']:.1f} %" if r["master"] is not None else ""
                few = ("; rows/render s " + ", ".join(f"{y0}-{y1} {s:.2f}" for y0, y1, s in r["slab_seconds"])
                       if r["slabs"] <= 8 else "")
                print(f"tail run {run + 1} {scene} {side}: {100 * r['tail']:.1f} % of {r['wall']:.3f} s, "
                      f"{r['slabs']} slabs{own}; {r['plan']}{few}", flush=True)
    med = statistics.median
    for scene in scenes:
        row = "  ".join(f"{side} {100 * med(tails[(scene, side)]):.1f} % "
                        f"({100 * min(tails[(scene, side)]):.1f}-{100 * max(tails[(scene, side)]):.1f})" for side, _ in sides)
        print(f"tail, {scene} (median of {a.tail_runs}, range): {row}  goal <= 5 %")


def wall_part(a: argparse.Namespace, tmp: Path) -> None:
    """1 and 2: render -j 2 against in-process, and the master's traffic line."""
    common = [MODEL, "--size", a.size, "--subpixels", str(a.subpixels), "--layers", "all"]
    local, farm, ratio, share, results_only = [], [], [], [], []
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
              (f", results alone {results_only[-1]:.4f}" if m else ""), flush=True)
    med = statistics.median
    if farm:
        print(f"-j 2 / in-process (median {med(farm):.3f} s / {med(local):.3f} s): {med(farm) / med(local):.3f}"
              f"  goal <= 1.10")
    if ratio:
        print(f"wire / payload (median; all traffic, scene bundles included): {med(ratio):.4f}  goal <= 1.01")
        print(f"result messages / payload (median): {med(results_only):.4f}")
        print(f"master share of the wall time (median): {med(share):.2f} %  goal <= 2 %")


def kill_part(a: argparse.Namespace, tmp: Path) -> None:
    """3: re-queue latency after SIGKILL of a busy worker."""
    kills = []
    for k in range(a.kills):
        sub = tmp / f"kill{k}"
        sub.mkdir()
        lat = requeue_latency(a.slabfarm, sub, a.size, a.subpixels, a.keys)
        kills.append(lat)
        print(f"kill {k + 1}: re-queue latency {lat:.3f} s", flush=True)
    good = [k for k in kills if k == k]
    if good:
        print(f"re-queue latency after SIGKILL (median of {len(good)}): {statistics.median(good):.3f} s  goal <= 3 s")


def bundles_part(a: argparse.Namespace, tmp: Path) -> None:
    """5: the same scene submitted twice: scene bytes uploaded, the job's wire / payload."""
    med = statistics.median
    uploads = []
    for r in range(a.bundle_runs):
        sub = tmp / f"bundles{r}"
        sub.mkdir()
        uploads.append(bundle_uploads(a.slabfarm, sub, a.size, a.subpixels))
        print(f"bundles run {r + 1}: " + ", ".join(
            f"submit {i + 1}: client -> master {w} bytes, scene bytes said {b}, job wire/payload {x:.4f}"
            for i, (w, b, x) in enumerate(uploads[-1])), flush=True)
    if uploads:
        for i in range(2):
            print(f"submit {i + 1} of the same scene (median of {len(uploads)}): client -> master "
                  f"{med(u[i][0] for u in uploads)} bytes, job wire / payload {med(u[i][2] for u in uploads):.4f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--slabfarm", default=os.environ.get("SLABFARM_BIN", "build/bin/slabfarm"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--kills", type=int, default=5)
    ap.add_argument("--keys", action="store_true", help="the kill part on a farm with CURVE keys (docs/keys.md)")
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--subpixels", type=int, default=4)
    ap.add_argument("--parts", default="wall,kill,tail,bundles", help="what to measure, of: wall, kill, tail, bundles")
    ap.add_argument("--tail-runs", type=int, default=5)
    ap.add_argument("--bundle-runs", type=int, default=3, help="runs of the bundles part")
    ap.add_argument("--before", help="a second slabfarm binary measured side by side for the tail")
    a = ap.parse_args()
    parts = {"wall": wall_part, "kill": kill_part, "tail": tail_part, "bundles": bundles_part}
    chosen = a.parts.split(",")
    if any(p not in parts for p in chosen):
        sys.exit(f"bench_farm: --parts {a.parts}: each of wall, kill, tail, bundles")
    with tempfile.TemporaryDirectory(prefix="slabfarm-farm-bench-") as d:
        for p in chosen:
            parts[p](a, Path(d))


if __name__ == "__main__":
    main()
