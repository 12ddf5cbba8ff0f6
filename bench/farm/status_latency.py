#!/usr/bin/env python3
"""bench/farm/status_latency.py: is the master deaf while it writes a huge frame? (issue 12)

A master and two workers on loopback render one big frame (default 3840x2160, 32-bit, every
standard layer, S = 1: the render is short, the frame written by the master is ~1.3 GB), while
this script asks `slabfarm status JOB --json` over and over. Printed: the status command's wall
time, p50 / p99 / max, over the whole job and over the master's frame write (the answers that
say every slab is in and the job still running), next to the same command against the idle
master (process start-up included in both); the workers' "reconnecting" lines; the master's
peak RSS (VmHWM from /proc).

With --status-client build/bin/bench_status_client the requests go over one connected client
instead (bench/status_client.cpp): each time is then one round trip, the master's answer time
without a process start-up in it (the figure of issue 12's goal, p99 <= 50 ms).

  python3 bench/farm/status_latency.py --slabfarm build/bin/slabfarm [--size 3840x2160]
                                       [--status-client build/bin/bench_status_client] [--layers default]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import threading
import time
from pathlib import Path

MODEL = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"


def pct(xs: list[float], p: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(p / 100 * (len(xs) - 1))))]


def summary(xs: list[float]) -> str:
    if not xs:
        return "no samples"
    return (f"n {len(xs)}, p50 {1000 * statistics.median(xs):.1f} ms, p99 {1000 * pct(xs, 99):.1f} ms, "
            f"max {1000 * max(xs):.1f} ms")


def rss_kib(pid: int) -> int:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--slabfarm", default=os.environ.get("SLABFARM_BIN", "build/bin/slabfarm"))
    ap.add_argument("--size", default="3840x2160")
    ap.add_argument("--subpixels", type=int, default=1)
    ap.add_argument("--status-client", help="bench_status_client: time requests over one connection")
    ap.add_argument("--layers", default="all", help='the job\'s layers ("all", "default", ...): does RSS grow with them?')
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="slabfarm-status-latency-") as d:
        tmp = Path(d)
        master = subprocess.Popen([a.slabfarm, "master", "--bind", "tcp://127.0.0.1:0", "--spool", str(tmp / "spool"),
                                   "--output-root", str(tmp)],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        endpoint = master.stdout.readline().strip()
        threading.Thread(target=lambda: [None for _ in master.stderr], daemon=True).start()  # drain its log
        worker_logs = [tmp / f"w{i}.log" for i in range(2)]
        workers = [subprocess.Popen([a.slabfarm, "worker", "--master", endpoint, "--threads", "1",
                                     "--cache", str(tmp / f"cache{i}"), "--id", f"w{i}"],
                                    stdout=subprocess.DEVNULL, stderr=open(worker_logs[i], "w")) for i in range(2)]
        status = lambda *args: subprocess.run([a.slabfarm, "status", *args, "--master", endpoint],
                                              capture_output=True, text=True, timeout=120)
        persistent = lambda *args: subprocess.Popen([a.status_client, "--master", endpoint, *args],
                                                    stdout=subprocess.PIPE, text=True)
        idle = []
        if a.status_client:
            idle = [json.loads(line)["ms"] / 1000 for line in persistent("--count", "200").stdout]
        for _ in range(0 if a.status_client else 20):
            t0 = time.monotonic()
            status()
            idle.append(time.monotonic() - t0)
        job = tmp / "job.toml"
        job.write_text(f'scene = "{MODEL}"\noutput = "{tmp / "big.psd"}"\n[render]\nsize = "{a.size}"\n'
                       f'subpixels = {a.subpixels}\ndepth = 32\nlayers = "{a.layers}"\n')
        sub = subprocess.run([a.slabfarm, "submit", str(job), "--master", endpoint], capture_output=True, text=True)
        job_id = sub.stdout.strip()
        samples: list[tuple[float, bool]] = []  # (seconds, answered while the frame is written)
        peak = 0
        try:
            if a.status_client:  # one connection, back to back, until the job ends
                client = persistent("--job", job_id)
                for line in client.stdout:
                    js = json.loads(line)
                    peak = max(peak, rss_kib(master.pid))
                    samples.append((js["ms"] / 1000, js.get("state") == "running" and js.get("slabs_total", 0) > 0
                                    and js.get("slabs_done") == js.get("slabs_total")))
                client.wait()
            deadline = time.monotonic() + (0 if a.status_client else 1800)
            while time.monotonic() < deadline:
                t0 = time.monotonic()
                out = status(job_id, "--json").stdout
                dt = time.monotonic() - t0
                peak = max(peak, rss_kib(master.pid))
                try:
                    js = json.loads(out)
                    js = js[0] if isinstance(js, list) else js
                except ValueError:
                    js = {}
                writing = js.get("state") == "running" and js.get("slabs_total", 0) > 0 and \
                    js.get("slabs_done") == js.get("slabs_total")
                samples.append((dt, writing))
                if js.get("state") in ("done", "failed", "cancelled"):
                    break
                time.sleep(0.05)
        finally:
            for p in [*workers, master]:
                p.kill()
                p.wait()
        during = [s for s, writing in samples if writing]
        reconnects = sum(p.read_text().count("reconnecting") for p in worker_logs)
        print("over one connection (bench_status_client)" if a.status_client else "`slabfarm status` processes")
        print(f"status, idle master: {summary(idle)}")
        print(f"status, whole job:   {summary([s for s, _ in samples])}")
        print(f"status, frame write: {summary(during)}")
        print(f"workers' reconnecting lines: {reconnects}; master peak RSS {peak / 1024:.0f} MiB; "
              f"frame {(tmp / 'big.psd').stat().st_size if (tmp / 'big.psd').exists() else 0} bytes")


if __name__ == "__main__":
    main()
