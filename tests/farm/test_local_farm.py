"""`slabfarm render -j N` (a master thread and N worker processes on loopback) writes the same
bytes as `--workers 0` (in process): the PSD (and the EXR of `--format exr`), and the files the
shaders write beside it
(idfile's per-slab PGMs), with glow's Proc phase run on the master from the workers' temp files;
a job failing on the workers is one error line; Ctrl-C or SIGKILL of the render leaves no
worker process behind.
"""

from __future__ import annotations

import os

import signal
import subprocess
import time
from pathlib import Path

import pytest

from conftest import env_without_shader_path, ok, rich_scene, run

W, H = 96, 54
COMMON = ["--size", f"{W}x{H}", "--subpixels", "3", "--filter", "gaussian", "--slab-rows", "8",
          "--layers", "all", "--shutter", "0.5", "--seed", "5", "--shader", "glow", "--shader", "idfile"]


def outputs(folder, stem):
    """The PSD and the shader files next to it, by name without the output's stem."""
    return {p.name[len(stem):]: p.read_bytes() for p in sorted(folder.glob(stem + "*"))}


@pytest.fixture(scope="module")
def reference(slabfarm_bin, tmp_path_factory):
    folder = tmp_path_factory.mktemp("reference")
    scene = rich_scene(folder)
    ok(run(slabfarm_bin, "render", scene, "-o", folder / "ref.psd", *COMMON, "--workers", "0"))
    files = outputs(folder, "ref")
    assert ".psd" in files and sum(k.endswith(".pgm") for k in files) == (H + 7) // 8, sorted(files)
    return scene, files


@pytest.mark.parametrize("flag, n", [("-j", 1), ("-j", 2), ("--workers", 3), ("-j", None)])
def test_local_farm_is_byte_identical_to_in_process(slabfarm_bin, tmp_path, reference, flag, n):
    scene, expected = reference
    # A bare -j (given last) means one worker process per core.
    given = [flag] if n is None else [flag, n]
    n = os.cpu_count() if n is None else n
    proc = ok(run(slabfarm_bin, "render", scene, "-o", tmp_path / "farm.psd", *COMMON, *given))
    assert proc.stdout.splitlines() == [str(tmp_path / "farm.psd")], proc.stdout
    got = outputs(tmp_path, "farm")
    assert sorted(got) == sorted(expected), "the shader files differ in name or number"
    for name, data in expected.items():
        assert got[name] == data, f"-j {n}: farm{name} differs from the in-process ref{name}"
    assert f"({n} local workers)" in proc.stderr.splitlines()[-1], proc.stderr
    # Nothing of the glow shader's temp files is left beside the output (its Cleanup ran).
    assert not list(tmp_path.glob("*.tmp"))


def test_local_farm_writes_the_in_process_exr(slabfarm_bin, tmp_path, reference):
    """--format exr: the master writes the frame through the same writeFrame, so the bytes agree."""
    scene, _ = reference
    exr = ["--format", "exr", "--depth", "32"]
    ok(run(slabfarm_bin, "render", scene, "-o", tmp_path / "ref.exr", *COMMON, *exr, "--workers", "0"))
    ok(run(slabfarm_bin, "render", scene, "-o", tmp_path / "farm.exr", *COMMON, *exr, "-j", "2"))
    expected, got = outputs(tmp_path, "ref"), outputs(tmp_path, "farm")
    assert ".exr" in expected and sorted(got) == sorted(expected), sorted(got)
    for name, data in expected.items():
        assert got[name] == data, f"-j 2: farm{name} differs from the in-process ref{name}"


def test_the_demo_goes_through_the_farm_and_bad_counts_are_refused(slabfarm_bin, tmp_path):
    """--demo -j 2: the demo travels as a .sfdemo scene file and gives the in-process bytes."""
    (tmp_path / "farm").mkdir()
    args = ["--size", "64x36", "--shader", "glow", "--shader", "idfile", "--slab-rows", "9"]
    ok(run(slabfarm_bin, "render", "--demo", "-o", tmp_path / "d.psd", *args))
    ok(run(slabfarm_bin, "render", "--demo", "-o", tmp_path / "farm" / "d.psd", *args, "-j", "2"))
    assert (tmp_path / "d.psd").read_bytes() == (tmp_path / "farm" / "d.psd").read_bytes()
    pgms = sorted(p.name for p in tmp_path.glob("d.ids.*.pgm"))
    assert len(pgms) == 4 and pgms == sorted(p.name for p in (tmp_path / "farm").glob("d.ids.*.pgm"))
    for name in pgms:
        assert (tmp_path / name).read_bytes() == (tmp_path / "farm" / name).read_bytes(), name
    many = run(slabfarm_bin, "render", "--demo", "-o", tmp_path / "d.psd", "-j", "1000")
    assert many.returncode == 2
    assert many.stderr.startswith("slabfarm: error: --workers 1000: must be a whole number 0..256")


def test_local_farm_cuts_slabs_by_cost_and_keeps_the_bytes(slabfarm_bin, tmp_path):
    """Without --slab-rows the master cuts each frame by measured cost (docs/slab-planning.md):
    two workers, two big slabs of about equal cost and, in the frame's last 10 % of cost, two
    small ones the pull balances (180 rows: room for one batch of 8-row slabs), a tail line per
    frame, the in-process bytes."""
    (tmp_path / "farm").mkdir()
    args = ["--size", "96x180", "--subpixels", "2", "--layers", "all", "--frames", "0-1"]
    ok(run(slabfarm_bin, "render", "--demo", "-o", tmp_path / "d.psd", *args))
    proc = ok(run(slabfarm_bin, "render", "--demo", "-o", tmp_path / "farm" / "d.psd", *args, "-j", "2"))
    assert "2 frames of 4 slabs, cut by cost (probe " in proc.stderr, proc.stderr
    tails = [l for l in proc.stderr.splitlines() if ": 4 slabs, wall " in l and "tail " in l]
    assert len(tails) == 2, proc.stderr
    for frame in ("0000", "0001"):
        assert (tmp_path / f"d_{frame}.psd").read_bytes() == (tmp_path / "farm" / f"d_{frame}.psd").read_bytes()


def test_local_farm_reports_a_failing_job_in_one_line(slabfarm_bin, tmp_path):
    scene = rich_scene(tmp_path)
    proc = run(slabfarm_bin, "render", scene, "-o", tmp_path / "x.psd", "--size", "32x16",
               "--camera", "no such camera", "-j", "2")
    assert proc.returncode == 1, proc.stderr
    errors = [l for l in proc.stderr.splitlines() if l.startswith("slabfarm: error: ")]
    assert len(errors) == 1, proc.stderr
    assert "failed on 2 workers" in errors[0] and "camera 'no such camera'" in errors[0], errors[0]
    assert not (tmp_path / "x.psd").exists()


def workers_of(pid: int) -> list[int]:
    """The processes started with `--parent-pid pid` (the local farm's workers)."""
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            args = (proc / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"worker" in args and b"--parent-pid" in args and args[args.index(b"--parent-pid") + 1] == str(pid).encode():
            found.append(int(proc.name))
    return found


def wait_until(pred, timeout: float, what: str):
    end = time.monotonic() + timeout
    while not pred():
        assert time.monotonic() < end, f"{what} after {timeout} s"
        time.sleep(0.05)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL])
def test_local_farm_leaves_no_worker_behind(slabfarm_bin, tmp_path, sig):
    """Ctrl-C cancels the job, stops the workers and removes the temporary folder; SIGKILL of
    the render leaves the workers to the kernel's parent-death signal."""
    scene = rich_scene(tmp_path)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    proc = subprocess.Popen([slabfarm_bin, "render", str(scene), "-o", str(tmp_path / "c.psd"), "--size", "480x270",
                             "--subpixels", "8", "--slab-rows", "4", "-j", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**env_without_shader_path(), "TMPDIR": str(tmp)})
    try:
        wait_until(lambda: len(workers_of(proc.pid)) == 2, 20, "two workers not started")
        children = workers_of(proc.pid)
        time.sleep(0.5)  # mid-frame: the workers hold slabs
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=20)
        wait_until(lambda: not any(Path(f"/proc/{c}").exists() and b"slabfarm" in Path(f"/proc/{c}/cmdline").read_bytes()
                                   for c in children), 10, "a worker outlived the render")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert not (tmp_path / "c.psd").exists()
    if sig == signal.SIGINT:
        assert proc.returncode == 1
        assert err.endswith("slabfarm: error: cancelled\n"), err
        assert list(tmp.iterdir()) == [], "the temporary folder is left"
    else:
        assert proc.returncode == -signal.SIGKILL
