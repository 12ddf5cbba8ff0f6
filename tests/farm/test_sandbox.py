"""Shaders in a sandbox (docs/sandbox.md), through the real CLI: a job whose shader crashes
(SIGSEGV), hangs past slab_timeout, or allocates past the worker's --slab-memory fails with the
named reason — `slabfarm submit --wait` exits 1 with that line — while the worker daemon lives on
and then renders another job byte-identical to the in-process render.

The misbehaving shaders are the test-only build of tests/worker/sandbox_test_shader.c, in
build/lib/sandbox-test-shaders (SLABFARM_SANDBOX_SHADER_DIR overrides), given to the master and
the worker with --shader-path. Jobs set slab_rows, so the master's cost probe (which runs the
job's shaders in the master) does not run.
"""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

from conftest import TIMEOUT, Daemon, job_file, ok, rich_scene, run


@pytest.fixture(scope="module")
def shader_dir(slabfarm_bin) -> Path:
    d = Path(os.environ.get("SLABFARM_SANDBOX_SHADER_DIR") or Path(slabfarm_bin).parent.parent / "lib" / "sandbox-test-shaders")
    for name in ("sandbox_crash", "sandbox_hang", "sandbox_hog"):
        assert (d / f"{name}.so").is_file(), f"{d / name}.so: build the worker tests' shaders first"
    return d


CASES = {
    "crash": ("sandbox_crash", {}, {}, r'shader "sandbox_crash" crashed: SIGSEGV \(the slab process may use 1536 MiB\)'),
    "hang": ("sandbox_hang", {}, {"slab_timeout": 2}, r"slab exceeded slab_timeout 2s"),
    "hog": ("sandbox_hog", {"mib": 3072}, {}, r'shader "sandbox_hog" crashed: SIGABRT \(the slab process may use 1536 MiB\)'),
}


def test_misbehaving_shaders_fail_their_jobs_by_name_and_the_worker_renders_on(slabfarm_bin, shader_dir, tmp_path):
    master = Daemon(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / "spool",
                    "--shader-path", shader_dir, "--output-root", tmp_path)
    workers = []
    try:
        endpoint = master.first_stdout_line()
        worker = Daemon(slabfarm_bin, "worker", "--master", endpoint, "--id", "w1", "--threads", 1,
                        "--cache", tmp_path / "cache", "--shader-path", shader_dir, "--slab-memory", 1536)
        workers.append(worker)
        master.wait_for(lambda l: "worker w1 joined" in l, what="w1 joining")
        scene = rich_scene(tmp_path)
        for number, (case, (shader, params, render, reason)) in enumerate(CASES.items(), start=1):
            bad = job_file(tmp_path, f"{case}.toml", scene, str(tmp_path / f"{case}.psd"), size="16x16", slab_rows=8,
                           **render)
            with bad.open("a") as f:
                f.write(f'[[shader]]\nname = "{shader}"\n')
                if params:
                    f.write("params = { " + ", ".join(f"{k} = {v}" for k, v in params.items()) + " }\n")
            proc = run(slabfarm_bin, "submit", bad, "--wait", "--master", endpoint, timeout=TIMEOUT)
            assert proc.returncode == 1, proc.stderr
            errors = [l for l in proc.stderr.splitlines() if "error" in l]
            assert len(errors) == 1, proc.stderr
            assert re.fullmatch(rf"slabfarm: error: job j{number} failed: frame 0 slab \d+ \(rows \d+-\d+\) failed on 1 "
                                rf"workers?: job j{number}, frame 0, rows \d+\.\.\d+: " + reason, errors[0]), errors[0]
            assert not (tmp_path / f"{case}.psd").exists()
            assert worker.proc.poll() is None, f"{case}: the worker daemon died:\n" + worker.log()

        # The same daemon, never reconnected, renders the next job byte-identical to the
        # in-process render.
        good = job_file(tmp_path, "good.toml", scene, str(tmp_path / "good.psd"), size="32x18", slab_rows=6)
        done = ok(run(slabfarm_bin, "submit", good, "--wait", "--master", endpoint, timeout=TIMEOUT))
        assert done.stdout.splitlines() == ["j4", str(tmp_path / "good.psd")]
        ok(run(slabfarm_bin, "render", "--job", good, "-o", tmp_path / "reference.psd"))
        assert (tmp_path / "good.psd").read_bytes() == (tmp_path / "reference.psd").read_bytes()
        assert worker.proc.poll() is None
        assert master.log().count("worker w1 joined") == 1, master.log()
    finally:
        for w in workers:
            w.stop()
        master.stop()
