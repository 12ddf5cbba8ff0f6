"""The farm's daemons and clients as separate processes on loopback: `slabfarm master`, two
`slabfarm worker`s, and `submit` / `status` / `workers` / `cancel` against them.

1. submit --wait renders a two-frame job over two workers, byte-identical (PSDs and idfile's
   PGMs) to `render --workers 0` of the same job file; status and workers, as tables and JSON;
   SIGTERM stops the master and the workers with exit code 0.
2. cancel: a long job is cancelled mid-frame, its worker drops it and renders the next job.
3. a job that fails on the workers (its camera is not in its scene) fails on both with one
   error line while a good job submitted beside it completes; the clients' own errors (a scene
   with nothing to render or missing, no master, an unknown job, a bad job file) are one line
   with exit codes 1 and 2, and nothing is sent for them.
4. a worker SIGKILLed mid-frame: the master declares it dead after 3 s of silence, re-queues
   its slab, and the frame completes byte-identical; the re-queue latency is printed.
"""

from __future__ import annotations

import json
import re
import signal
import subprocess
import time

import pytest

from conftest import TIMEOUT, job_file, meshless_scene, ok, rich_scene, run

SMALL = dict(size="96x54", slab_rows=8, frames="0-1", subpixels=3, filter="gaussian", layers="all")


def same_files(folder, stem_a, stem_b):
    a = {p.name[len(stem_a):]: p.read_bytes() for p in folder.glob(stem_a + "*")}
    b = {p.name[len(stem_b):]: p.read_bytes() for p in folder.glob(stem_b + "*")}
    assert sorted(a) == sorted(b), f"{stem_a}* and {stem_b}* differ in names: {sorted(a)} vs {sorted(b)}"
    for name in a:
        assert a[name] == b[name], f"{stem_a}{name} differs from {stem_b}{name}"
    return len(a)


def wait_state(farm, job, states, timeout=TIMEOUT):
    end = time.monotonic() + timeout
    while True:
        s = json.loads(ok(farm.client("status", job, "--json")).stdout)
        if s["state"] in states:
            return s
        assert time.monotonic() < end, f"job {job} still {s['state']} after {timeout} s: {s}"
        time.sleep(0.1)


def test_submit_wait_with_two_workers_matches_in_process(slabfarm_bin, farm, tmp_path):
    scene = rich_scene(tmp_path)
    job = job_file(tmp_path, "job.toml", scene, str(tmp_path / "farm_####.psd"), **SMALL)
    with open(job, "a") as f:
        f.write('\n[[shader]]\nname = "idfile"\n')
    ok(run(slabfarm_bin, "render", "--job", job, "-o", tmp_path / "ref_####.psd", "--workers", "0"))
    farm.start_master()
    farm.start_worker("w1")
    farm.start_worker("w2")

    proc = ok(farm.client("submit", job, "--wait"))
    lines = proc.stdout.splitlines()
    assert lines == ["j1", str(tmp_path / "farm_0000.psd"), str(tmp_path / "farm_0001.psd")], proc.stdout
    assert "slabfarm: job j1 done: 2 frames in" in proc.stderr, proc.stderr
    assert same_files(tmp_path, "farm", "ref") == 2 + 2 * 7  # two PSDs, a PGM per slab
    for w in ("w1", "w2"):
        assert "rendered in" in farm.workers[w].log(), f"{w} rendered nothing:\n{farm.workers[w].log()}"

    table = ok(farm.client("status")).stdout.splitlines()
    assert table[0].split() == ["JOB", "STATE", "FRAMES", "SLABS", "ERROR"]
    assert table[1].split() == ["j1", "done", "2/2", "14/14"]
    everything = json.loads(ok(farm.client("status", "--json")).stdout)
    assert [j["id"] for j in everything["jobs"]] == ["j1"]
    one = json.loads(ok(farm.client("status", "j1", "--json")).stdout)
    assert one["state"] == "done" and one["frames_done"] == 2 and one["slabs_done"] == 14
    assert one["outputs"] == lines[1:] and one["error"] == ""
    workers = json.loads(ok(farm.client("workers", "--json")).stdout)["workers"]
    assert sorted(w["id"] for w in workers) == ["w1", "w2"]
    assert all(w["alive"] and w["threads"] == 1 and w["slabs_in_flight"] == 0 for w in workers), workers
    wtable = ok(farm.client("workers")).stdout.splitlines()
    assert wtable[0].split() == ["WORKER", "ALIVE", "THREADS", "SLABS", "HEARD", "VERSION"] and len(wtable) == 3

    # SIGTERM stops every daemon cleanly.
    assert farm.stop() == {"w1": 0, "w2": 0, "master": 0}
    assert "worker w1: stopped" in farm.workers["w1"].log()


def test_cancel_mid_frame_then_the_next_job_runs(slabfarm_bin, farm, tmp_path):
    scene = rich_scene(tmp_path)
    long_job = job_file(tmp_path, "long.toml", scene, str(tmp_path / "long_####.psd"),
                        size="480x270", subpixels=8, slab_rows=4, frames="0-3")
    small = job_file(tmp_path, "small.toml", scene, str(tmp_path / "small_####.psd"), size="48x27")
    farm.start_master()
    w = farm.start_worker("w1")
    assert ok(farm.client("submit", long_job)).stdout == "j1\n"
    w.wait_for(lambda l: "rendered in" in l, what="a slab of j1")
    cancelled = ok(farm.client("cancel", "j1"))
    assert cancelled.stdout == "j1 cancelled\n"
    assert wait_state(farm, "j1", {"cancelled"})["frames_done"] == 0
    again = farm.client("cancel", "j1")
    assert again.returncode == 1
    assert again.stderr == f"slabfarm: error: master {farm.endpoint}: job j1: already cancelled\n"
    # The worker gets the next job (it finishes or drops the slab it had, then asks again).
    proc = ok(farm.client("submit", small, "--wait", timeout=30))
    assert proc.stdout.splitlines() == ["j2", str(tmp_path / "small_0000.psd")]
    assert not list(tmp_path.glob("long_*.psd")), "the cancelled job wrote a frame"


def test_a_failing_job_fails_in_one_line_while_another_completes(slabfarm_bin, farm, tmp_path):
    good = job_file(tmp_path, "good.toml", rich_scene(tmp_path), str(tmp_path / "good.psd"), size="64x36", slab_rows=6)
    bad = job_file(tmp_path, "bad.toml", rich_scene(tmp_path), str(tmp_path / "bad.psd"), size="64x36",
                   camera="Camera 2")
    farm.start_master()
    farm.start_worker("w1")
    farm.start_worker("w2")
    cmd = [farm.bin, "submit", "--wait", "--master", farm.endpoint]
    procs = [subprocess.Popen(cmd + [str(j)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for j in (bad, good)]
    (bad_out, bad_err), (good_out, good_err) = (p.communicate(timeout=TIMEOUT) for p in procs)
    assert procs[1].returncode == 0, good_err
    assert good_out.splitlines()[1:] == [str(tmp_path / "good.psd")]
    assert procs[0].returncode == 1, bad_err
    errors = [l for l in bad_err.splitlines() if "error" in l]
    assert len(errors) == 1, bad_err
    # Which job is j1 and which slab failed first are races between the two submits and the
    # two workers.
    assert re.fullmatch(r"slabfarm: error: job j[12] failed: frame 0 slab \d+ \(rows \d+-\d+\) failed on 2 "
                        r"workers: job j[12], frame 0, rows \d+\.\.\d+: camera 'Camera 2': no camera of that "
                        r"name in the scene", errors[0]), errors[0]
    assert not (tmp_path / "bad.psd").exists()

    # The clients' own errors: one line each, found before anything reaches the master.
    empty = job_file(tmp_path, "empty.toml", meshless_scene(tmp_path), str(tmp_path / "e.psd"))
    e = farm.client("submit", empty)
    assert (e.returncode, e.stderr) == (1, f"slabfarm: error: {tmp_path / 'empty.gltf'}: no triangles to render\n")
    unknown = farm.client("status", "j9")
    assert (unknown.returncode, unknown.stderr) == (1, f"slabfarm: error: master {farm.endpoint}: job j9: unknown\n")
    missing = job_file(tmp_path, "missing.toml", tmp_path / "nope.gltf", str(tmp_path / "x.psd"))
    m = farm.client("submit", missing)
    assert m.returncode == 1 and len(m.stderr.splitlines()) == 1 and "nope.gltf" in m.stderr, m.stderr
    (tmp_path / "broken.toml").write_text('scene = "a.gltf"\n[render]\nsubpixels = 9\n')
    b = farm.client("submit", tmp_path / "broken.toml")
    assert (b.returncode, b.stderr) == (2, f"slabfarm: error: {tmp_path / 'broken.toml'}:3: render.subpixels = 9: must be 1..8\n")
    silent = run(slabfarm_bin, "workers", "--master", "tcp://127.0.0.1:1", "--timeout", "0.3")
    assert (silent.returncode, silent.stderr) == (1, "slabfarm: error: master tcp://127.0.0.1:1: no answer in 0.3 s\n")


def test_a_worker_killed_mid_frame_is_replaced_and_the_frame_is_identical(slabfarm_bin, farm, tmp_path):
    scene = rich_scene(tmp_path)
    # About 7 s of one core's work: after the kill w1 alone has more than the 3 s dead time
    # left, so w2's slab goes back to the queue (no end-of-frame copy of it runs yet).
    settings = dict(size="480x270", subpixels=8, slab_rows=4, layers="all")
    job = job_file(tmp_path, "job.toml", scene, str(tmp_path / "farm.psd"), **settings)
    ref = subprocess.Popen([slabfarm_bin, "render", "--job", str(job), "-o", str(tmp_path / "ref.psd"), "--threads", "1"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    farm.start_master()
    farm.start_worker("w1")
    victim = farm.start_worker("w2")
    assert ok(farm.client("submit", job)).stdout == "j1\n"
    # Mid-frame: w2 has rendered one slab and has just been assigned the next.
    rendered_at, _ = victim.wait_for(lambda l: "rendered in" in l, what="w2's first slab")
    victim.wait_for(lambda l: ": assigned" in l, after=rendered_at, what="w2's second slab")
    in_flight = {w["id"]: w["slabs_in_flight"] for w in json.loads(ok(farm.client("workers", "--json")).stdout)["workers"]}
    killed_at = time.monotonic()
    victim.proc.send_signal(signal.SIGKILL)
    dead_at, line = farm.master.wait_for(lambda l: "worker w2 is silent: dead" in l, timeout=15, what="w2's death")
    latency = dead_at - killed_at
    print(f"\nre-queue latency after SIGKILL: {latency:.2f} s (w2 had {in_flight.get('w2')} slab(s) in flight; "
          f"master: {line.split('slabfarm: ')[-1]})")
    # Heartbeats every second, dead after 3 s of silence: 2..3 s after the last one heard.
    assert 1.9 <= latency <= 4.5, latency
    assert line.endswith("dead, 1 slabs re-queued"), line
    s = wait_state(farm, "j1", {"done", "failed"})
    assert s["state"] == "done", s
    assert ref.wait(TIMEOUT) == 0, ref.communicate()[1]
    assert (tmp_path / "farm.psd").read_bytes() == (tmp_path / "ref.psd").read_bytes(), "the farm's PSD differs"
