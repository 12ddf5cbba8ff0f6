"""Fixtures for the end-to-end render suite (docs/testing-render.md).

The suite runs `slabfarm render` on scenes written by gltf_writer.py, on the built-in demo
and on the Assimp sample models, and checks what the PSDs hold:
test_ground_truths (docs/testing-render.md, "Ground truths": Lambert cos^3 falloff,
half-plane coverage, glass-slab lateral shift, fog, transparency passes, UV and motion
vectors), test_layer_identity (the
layers add up to the final image, and Photoshop's composite of the visible layers does too),
test_determinism (slab heights and thread counts give byte-identical files),
test_models (every model renders or fails with one error line, never crashes or hangs),
test_demo_psd (the demo's PSD passes the conformance suite's reader checks).

Environment: SLABFARM_BIN (required: the suite fails, it does not skip, without it).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "conformance"))


@pytest.fixture(scope="session")
def slabfarm_bin() -> str:
    path = os.environ.get("SLABFARM_BIN")
    if not path:
        pytest.fail("SLABFARM_BIN is not set: the render suite needs it (see conftest.py)",
                    pytrace=False)
    if not os.access(path, os.X_OK):
        pytest.fail(f"SLABFARM_BIN={path} is not an executable file", pytrace=False)
    return path
