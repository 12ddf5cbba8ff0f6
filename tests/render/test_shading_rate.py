"""The shading rate (docs/rendering.md "Shading rate"): the default shades each facet once per
pixel, `--shading subpixel` shades every sub-pixel exactly. The default must stay close to the
reference: the composite's PSNR against it is at least 40 dB on the demo and on glTF, OBJ and
Collada scenes with textures and thin geometry. The composites are read by psd-tools (the
merged image as an editor shows it), not by our own reader.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from psd_tools import PSDImage

from render_tools import render

MODELS = Path("/usr/share/assimp/models")
MIN_PSNR_DB = 40.0

# (id, scene or None for the demo, what it exercises)
SCENES = [
    ("demo", None),  # textures, reflections, a glass sphere, a ground shadow
    ("gltf_box_textured", MODELS / "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb"),  # a texture
    ("gltf_engine", MODELS / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"),  # thin parts
    ("obj_spider", MODELS / "OBJ/spider.obj"),  # thin legs, a texture
    ("collada_duck", MODELS / "Collada/duck.dae"),  # a texture
]
OPTIONS = ["--size", "240x135", "--subpixels", "4", "--threads", "2"]


def composite(path: Path) -> np.ndarray:
    """The merged image as psd-tools gives it, RGB, 8-bit values as float64."""
    image = PSDImage.open(path).topil().convert("RGB")
    return np.asarray(image, dtype=np.float64)


def psnr(a: np.ndarray, b: np.ndarray) -> float:
    mse = float(np.mean((a - b) ** 2))
    return math.inf if mse == 0 else 10 * math.log10(255.0 ** 2 / mse)


@pytest.mark.parametrize("name,scene", SCENES, ids=[s[0] for s in SCENES])
def test_facet_shading_stays_within_40_db_of_subpixel_shading(slabfarm_bin, tmp_path, name, scene):
    if scene is not None and not scene.is_file():
        pytest.fail(f"{scene} is missing: install assimp-testmodels", pytrace=False)
    facet, exact = tmp_path / "facet.psd", tmp_path / "subpixel.psd"
    render(slabfarm_bin, scene, facet, *OPTIONS)
    render(slabfarm_bin, scene, exact, *OPTIONS, "--shading", "subpixel")
    a, b = composite(facet), composite(exact)
    assert a.shape == b.shape == (135, 240, 3)
    if scene is None:  # the demo's shadows and highlights differ: the rates really differ
        assert facet.read_bytes() != exact.read_bytes(), "the demo gave one file at both shading rates"
    value = psnr(a, b)
    print(f"{name}: composite PSNR facet vs subpixel {value:.2f} dB")
    assert value >= MIN_PSNR_DB, f"{name}: composite PSNR {value:.2f} dB < {MIN_PSNR_DB} dB"


def test_the_job_file_key_sets_the_shading_rate(slabfarm_bin, tmp_path):
    """`shading = "subpixel"` in a job file renders what `--shading subpixel` does; a bad value
    is refused in one line naming the file, the line and the values."""
    flag, keyed, default = tmp_path / "flag.psd", tmp_path / "keyed.psd", tmp_path / "default.psd"
    plain, job = tmp_path / "plain.toml", tmp_path / "job.toml"
    plain.write_text('[render]\nsize = "240x135"\nsubpixels = 4\nthreads = 1\n')
    job.write_text(plain.read_text() + 'shading = "subpixel"\n')
    render(slabfarm_bin, None, flag, "--job", plain, "--shading", "subpixel")
    render(slabfarm_bin, None, keyed, "--job", job)
    render(slabfarm_bin, None, default, "--job", plain)
    assert flag.read_bytes() == keyed.read_bytes()
    assert default.read_bytes() != keyed.read_bytes()
    job.write_text('[render]\nshading = "sometimes"\n')
    proc = render(slabfarm_bin, None, tmp_path / "bad.psd", "--job", job, expect_ok=False)
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "job.toml:2" in lines[0] and "facet or subpixel" in lines[0], proc.stderr
