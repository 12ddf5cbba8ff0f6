"""Output bytes do not depend on how a frame is split or threaded (docs/rendering.md,
ground truth 11 of docs/testing-render.md): slabs of 1, 7, 64 rows and the whole frame, 1
and 2 threads, give byte-identical PSD files. A wide filter (gaussian, width 3: a guard band
of S sub-pixel rows on each side of a slab) at S = 4 with motion blur (shutter 0.5: random
shutter times per sub-pixel) makes every part of the sample addressing matter; 32-bit float
output hides no difference behind quantisation.
"""

from __future__ import annotations

import numpy as np
import pytest

import scenes
from render_tools import RenderedPsd, render

W, H = 96, 54
COMMON = ["--size", f"{W}x{H}", "--subpixels", "4", "--filter", "gaussian", "--shutter", "0.5",
          "--frames", "5-5", "--depth", "32", "--layers", "all", "--seed", "7"]
SPLITS = [("1", "2"), ("7", "2"), ("64", "2"), (str(H), "2"), (str(H), "1"), ("7", "1")]


@pytest.mark.parametrize("scene_name", ["demo", "rich"])
def test_slabs_and_threads_are_byte_identical(slabfarm_bin, tmp_path, scene_name):
    scene = None if scene_name == "demo" else scenes.rich_scene().write(tmp_path / "rich.gltf")
    outputs = {}
    for rows, threads in SPLITS:
        out = tmp_path / f"{scene_name}_rows{rows}_threads{threads}.psd"
        render(slabfarm_bin, scene, out, *COMMON, "--slab-rows", rows, "--threads", threads)
        outputs[(rows, threads)] = out.read_bytes()
    ref_key = (str(H), "1")
    ref = outputs[ref_key]
    for key, data in outputs.items():
        if data != ref:
            first = next((i for i, (a, b) in enumerate(zip(data, ref)) if a != b),
                         min(len(data), len(ref)))
            pytest.fail(f"{scene_name}: --slab-rows {key[0]} --threads {key[1]} differs from "
                        f"--slab-rows {ref_key[0]} --threads {ref_key[1]} ({len(data)} vs "
                        f"{len(ref)} bytes, first difference at byte {first})")
    psd = RenderedPsd(tmp_path / f"{scene_name}_rows{H}_threads1.psd")
    assert psd.rgb("Shade Color").max() > 0.05, "black frame: nothing was compared"
    if scene_name == "demo":
        # The demo moves: otherwise the shutter samples would not be exercised.
        motion = psd.layer("Motion Blur")[..., :2]
        assert np.abs(motion).max() > 0.5, "the demo shows no motion at frame 5"
