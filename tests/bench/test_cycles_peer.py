"""bench/peer/cycles_peer.py through its command line (ctest `bench_peer`, docs/benchmarks.md
"bench/peer"): at 160x90 with one round, where Blender is installed (`scripts/setup --test`),
it prints the ratio line and both images show the model at the same place (with either form
of Cycles' ambient); without Blender on PATH it says it skipped and exits 0; a missing
bench_render is a one-line error.

Environment: BENCH_RENDER_BIN (required: the bench_render binary to measure).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

PEER = Path(__file__).resolve().parents[2] / "bench" / "peer" / "cycles_peer.py"
TIMEOUT = 240  # seconds: Blender's start-up and import are most of a tiny run
RATIO = re.compile(r"^ours / cycles \(render, median of 1\): (\d+\.\d\d)$", re.M)
AGREEMENT = re.compile(r"^  the model's pixels coincide: ([\d.]+) ", re.M)
FRAME_ROW = re.compile(r"^  (ours|cycles)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)%\s+([\d.]+)%$", re.M)


@pytest.fixture(scope="module")
def bench_render() -> str:
    path = os.environ.get("BENCH_RENDER_BIN")
    if not path or not os.access(path, os.X_OK):
        pytest.fail(f"BENCH_RENDER_BIN={path!r}: not an executable (the ctest sets it)", pytrace=False)
    return path


def run_peer(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(PEER), *args], capture_output=True, text=True,
                          timeout=TIMEOUT, env=env)


def alpha_of(png: Path) -> np.ndarray:
    import OpenImageIO as oiio
    image = oiio.ImageInput.open(str(png))
    assert image is not None, f"{png}: {oiio.geterror()}"
    pixels = image.read_image(oiio.FLOAT)
    spec = image.spec()
    image.close()
    assert spec.nchannels == 4, f"{png}: {spec.nchannels} channels, expected RGBA"
    return np.asarray(pixels)[..., 3]


@pytest.mark.skipif(shutil.which("blender") is None, reason="blender not installed (scripts/setup --test)")
@pytest.mark.parametrize("ambient", ["world", "emission"])
def test_a_tiny_frame_prints_the_ratio_and_both_images_frame_the_model(bench_render, tmp_path, ambient):
    proc = run_peer("--bench-render", bench_render, "--width", "160", "--height", "90", "--runs", "1",
                    "--idle-wait", "0", "--ambient", ambient, "--out-dir", str(tmp_path))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert f"ambient 0.1 as {ambient}," in proc.stdout
    ratio = RATIO.search(proc.stdout)
    assert ratio, f"no ratio line in:\n{proc.stdout}"
    assert float(ratio.group(1)) > 0

    rows = {m.group(1): [float(x) for x in m.groups()[1:]] for m in FRAME_ROW.finditer(proc.stdout)}
    assert set(rows) == {"ours", "cycles"}, f"frame table not found in:\n{proc.stdout}"
    (ours_lum, _, ours_model, ours_hit), (cycles_lum, _, cycles_model, cycles_hit) = rows["ours"], rows["cycles"]
    # The model fills about 9 % of this frame in both, the model and ground about 75 %; they
    # agree to 0.05 points when the cameras agree (the fitted camera keeps the model's size
    # whatever its field of view: a 42° instead of a 40° one moves the horizon 1.1 points).
    assert 3 < ours_model < 30 and abs(ours_model - cycles_model) < 0.5, rows
    assert abs(ours_hit - cycles_hit) < 0.5, rows
    agreement = AGREEMENT.search(proc.stdout)
    assert agreement and float(agreement.group(1)) >= 0.97, proc.stdout
    # Same light on the same view: Cycles' occluded ambient and Principled speculars differ a little.
    assert 0.8 < ours_lum / cycles_lum < 1.25, rows

    # The images on disk, read here: the same share of the frame is not background.
    for name in ("ours.psd", "ours.png", "cycles.png", "cycles.exr"):
        assert (tmp_path / name).is_file(), f"no {name} in {tmp_path}"
    ours_alpha, cycles_alpha = alpha_of(tmp_path / "ours.png"), alpha_of(tmp_path / "cycles.png")
    assert ours_alpha.shape == cycles_alpha.shape == (90, 160)
    assert abs(ours_alpha.mean() - cycles_alpha.mean()) < 0.005
    # Top rows are sky in both, the bottom row is ground in both.
    assert ours_alpha[0].max() == cycles_alpha[0].max() == 0
    assert ours_alpha[-1].min() == cycles_alpha[-1].min() == 1


def test_without_blender_on_path_it_says_skipped_and_exits_0(bench_render, tmp_path):
    env = dict(os.environ, PATH=str(tmp_path))  # an empty folder: no blender, nothing else either
    proc = run_peer("--bench-render", bench_render, "--width", "160", "--height", "90", "--runs", "1", env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("cycles_peer: skipped: blender not installed"), proc.stdout
    assert "ours / cycles" not in proc.stdout


def test_a_missing_bench_render_is_a_one_line_error(tmp_path):
    missing = tmp_path / "no-such-bench_render"
    proc = run_peer("--bench-render", str(missing), "--blender", "/bin/true", "--runs", "1")
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and str(missing) in lines[0] and "error" in lines[0], proc.stderr
