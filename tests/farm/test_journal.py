"""The master's journal (docs/master.md, "The journal"), with the real daemons: a master
SIGKILLed mid-way through a multi-frame job and started again on the same spool and endpoint
resumes the job under the same id; it finishes with every frame byte-identical to the
in-process render, the frames written before the kill untouched (same mtime), and no
temporary file left beside the outputs or in the spool. The clients follow across the restart
(docs/client-reconnect.md): the `submit --wait` started before the kill ends 0 with every
frame, a `status` asked while the master is down gets its answer from the restarted one; and a
master started once more answers `status` for the job that ended before (ended jobs kept).
"""

from __future__ import annotations

import json
import signal
import subprocess
import time

from conftest import TIMEOUT, Daemon, env_without_shader_path, job_file, ok, rich_scene, run

FRAMES = 12


def test_a_master_killed_mid_job_resumes_it_on_its_spool(slabfarm_bin, farm, tmp_path):
    scene = rich_scene(tmp_path)
    job = job_file(tmp_path, "job.toml", scene, str(tmp_path / "farm_####.psd"),
                   size="96x54", slab_rows=8, frames=f"0-{FRAMES - 1}", subpixels=3, layers="all")
    ok(run(slabfarm_bin, "render", "--job", job, "-o", tmp_path / "ref_####.psd", "--workers", "0"))
    farm.start_master()
    endpoint = farm.endpoint
    farm.start_worker("w1")
    waiting = subprocess.Popen([slabfarm_bin, "submit", job, "--wait", "--master", endpoint],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               env=env_without_shader_path())
    try:
        assert waiting.stdout.readline() == "j1\n"
        farm.master.wait_for(lambda l: "wrote " in l and "farm_0002.psd" in l, what="frame 2 written")
        farm.master.proc.send_signal(signal.SIGKILL)
        farm.master.stop()
        # Asked while no master is there: answered by the one started below.
        asked = subprocess.Popen([slabfarm_bin, "status", "j1", "--json", "--master", endpoint],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                 env=env_without_shader_path())
        _resume_and_finish(slabfarm_bin, farm, tmp_path, job, endpoint, waiting, asked)
    finally:
        if waiting.poll() is None:
            waiting.kill()
            waiting.communicate()


def _resume_and_finish(slabfarm_bin, farm, tmp_path, job, endpoint, waiting, asked):
    said = [l.split("wrote ")[1] for l in farm.master.log().splitlines() if ": wrote " in l]
    assert 3 <= len(said) < FRAMES, said
    before = {p: (tmp_path / p).stat().st_mtime_ns for p in said}

    time.sleep(0.3)  # a rewrite would show in the mtimes; the status above is sent meanwhile
    farm.master = Daemon(slabfarm_bin, "master", "--bind", endpoint, "--spool", tmp_path / "spool",
                         "--output-root", tmp_path)
    assert farm.master.first_stdout_line() == endpoint
    farm.master.wait_for(lambda l: "journal: job j1 resumed" in l, what="j1 resumed")
    out, err = asked.communicate(timeout=TIMEOUT)
    assert asked.returncode == 0, err
    assert json.loads(out)["id"] == "j1"
    end = time.monotonic() + TIMEOUT
    while True:
        s = json.loads(ok(farm.client("status", "j1", "--json")).stdout)
        if s["state"] not in ("queued", "running"):
            break
        assert time.monotonic() < end, s
        time.sleep(0.1)
    assert s["state"] == "done", s
    # The wait that began before the kill followed the job to its end on the new master.
    out, err = waiting.communicate(timeout=TIMEOUT)
    assert waiting.returncode == 0, err
    assert "the master was restarted: watching j1 again" in err, err
    assert sorted(out.splitlines()) == sorted(s["outputs"]), out
    assert s["frames_done"] == FRAMES and len(s["outputs"]) == FRAMES, s
    for f in range(FRAMES):
        assert (tmp_path / f"farm_{f:04d}.psd").read_bytes() == (tmp_path / f"ref_{f:04d}.psd").read_bytes(), f
    assert {p: (tmp_path / p).stat().st_mtime_ns for p in said} == before, "a frame written before the kill changed"
    strays = [p for p in tmp_path.rglob("*") if ".tmp-" in p.name]
    assert not strays, strays
    assert ok(farm.client("submit", job)).stdout == "j2\n"
    # Stopped and started once more: j1 ended before, and is answered from the journal.
    ok(farm.client("cancel", "j2"))
    assert farm.master.stop() == 0
    farm.master = Daemon(slabfarm_bin, "master", "--bind", endpoint, "--spool", tmp_path / "spool",
                         "--output-root", tmp_path)
    assert farm.master.first_stdout_line() == endpoint
    kept = json.loads(ok(farm.client("status", "j1", "--json")).stdout)
    assert {k: kept[k] for k in ("state", "frames_done", "frames_total", "outputs")} == \
        {k: s[k] for k in ("state", "frames_done", "frames_total", "outputs")}, (kept, s)
    assert json.loads(ok(farm.client("status", "j2", "--json")).stdout)["state"] == "cancelled"
