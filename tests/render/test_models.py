"""Every Assimp sample glTF 2.0 model, a dozen OBJ/FBX/DAE (and a few other) files and the
known-bad files under invalid/ either render (exit 0, a PSD whose Coverage layer shows the
model) or fail with exactly one stderr line `slabfarm: error: <file>: ...` and exit 1 —
never a signal, another exit code or a hang (docs/bad-input.md).

The renders are tiny (64 x 36, S = 1, one thread each) and run two at a time in a module
fixture, so the whole set takes about a minute on two cores; each has its own timeout.
"""

from __future__ import annotations

import re
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from render_tools import RenderedPsd

MODELS = Path("/usr/share/assimp/models")
TIMEOUT = 60       # seconds per file: a 64 x 36 render of these models takes well under 5 s
PARALLEL = 2
OPTIONS = ["--size", "64x36", "--subpixels", "1", "--threads", "1", "--workers", "0"]

# Files that must render: well-formed models (most are the importer's own test set in
# tests/unit/scene_models_test.cpp) with triangles in view of the default or their own camera.
OTHER_FORMATS = ["OBJ/spider.obj", "OBJ/box.obj", "OBJ/cube_usemtl.obj", "OBJ/WusonOBJ.obj",
                 "FBX/box.fbx", "FBX/phong_cube.fbx", "FBX/spider.fbx",
                 "FBX/global_settings.fbx", "FBX/cubes_with_names.fbx", "Collada/duck.dae",
                 "Collada/teapot_instancenodes.DAE", "Collada/sphere.dae", "PLY/cube.ply",
                 "STL/Spider_binary.stl", "3DS/fels.3ds"]
MUST_RENDER_GLTF = ["BoxTextured-glTF/BoxTextured.gltf", "BoxTextured-glTF-Binary/BoxTextured.glb",
                    "BoxTextured-glTF-Embedded/BoxTextured.gltf",
                    "2CylinderEngine-glTF-Binary/2CylinderEngine.glb", "cameras/Cameras.gltf"]
# Either way is fine for these (Assimp salvages some broken files, tests/unit/
# scene_models_test.cpp says so): FBX that Assimp 5.2.5 cannot tokenize, a Collada file of
# lights only, and everything under invalid/ that is not empty.
EITHER = ["FBX/transparentTest.fbx", "Collada/lights.dae"]
# invalid/empty.* have no triangles at all: they must fail (scene.h: a file without any
# triangle is an error). invalid/OutOfMemory.off claims 353535235358 vertices in 309
# bytes; the importer refuses such OFF headers before Assimp allocates for them (Assimp
# alone takes 15-60 s), so it keeps the normal limit. Files listed here would get their own.
SLOW: dict[str, int] = {}


def _id(p: Path) -> str:
    return str(p.relative_to(MODELS))


def _model_files() -> list[Path]:
    gltf = sorted(p for p in (MODELS / "glTF2").rglob("*")
                  if p.suffix.lower() in (".gltf", ".glb") and p.is_file())
    others = [MODELS / f for f in OTHER_FORMATS + EITHER]
    invalid = sorted(p for p in (MODELS / "invalid").glob("*")
                     if p.is_file() and p.suffix.lower() != ".txt")
    files = gltf + others + invalid
    return sorted(files, key=lambda p: _id(p) not in SLOW)   # slow ones first (stable)


FILES = _model_files() if MODELS.is_dir() else []


@dataclass
class Outcome:
    file: Path
    returncode: int | None     # None: timed out
    stderr: str
    out: Path
    seconds: float


def _timeout(file: Path) -> float:
    return SLOW.get(_id(file), TIMEOUT)


def _run(slabfarm_bin: str, file: Path, out: Path) -> Outcome:
    t0 = time.monotonic()
    try:
        proc = subprocess.run([slabfarm_bin, "render", str(file), "-o", str(out), *OPTIONS],
                              capture_output=True, text=True, timeout=_timeout(file))
        return Outcome(file, proc.returncode, proc.stderr, out, time.monotonic() - t0)
    except subprocess.TimeoutExpired as e:
        err = e.stderr.decode(errors="replace") if isinstance(e.stderr, bytes) else (e.stderr or "")
        return Outcome(file, None, err, out, time.monotonic() - t0)


@pytest.fixture(scope="module")
def outcomes(slabfarm_bin, tmp_path_factory) -> dict[Path, Outcome]:
    if not FILES:
        pytest.fail(f"{MODELS} has no models: install assimp-testmodels", pytrace=False)
    tmp = tmp_path_factory.mktemp("models")
    with ThreadPoolExecutor(PARALLEL) as pool:
        futures = {f: pool.submit(_run, slabfarm_bin, f, tmp / f"{i:03d}_{f.stem}.psd")
                   for i, f in enumerate(FILES)}
        return {f: fut.result() for f, fut in futures.items()}


def _check_error_line(o: Outcome):
    lines = o.stderr.splitlines()
    assert len(lines) == 1 and o.stderr.endswith("\n"), \
        f"{_id(o.file)}: exit 1 needs exactly one stderr line, got {o.stderr!r}"
    m = re.fullmatch(r"slabfarm: error: (.+?): (\S.*)", lines[0])
    assert m and m[1] == str(o.file), \
        f"{_id(o.file)}: error line must be 'slabfarm: error: {o.file}: ...', got {lines[0]!r}"
    assert not o.out.exists(), f"{_id(o.file)}: failed but left {o.out}"


def _check_rendered(o: Outcome):
    assert o.out.is_file(), f"{_id(o.file)}: exit 0 but no {o.out}"
    psd = RenderedPsd(o.out)
    assert (psd.width, psd.height) == (64, 36)
    cov = psd.layer("Coverage")[..., 0]
    assert cov.max() > 0, f"{_id(o.file)}: rendered, but the Coverage layer is empty"


@pytest.mark.parametrize("file", FILES, ids=[_id(f) for f in FILES])
def test_model_renders_or_fails_cleanly(outcomes, file):
    o = outcomes[file]
    assert o.returncode is not None, f"{_id(file)}: no answer after {_timeout(file)} s (a hang)"
    assert o.returncode >= 0, f"{_id(file)}: killed by signal {-o.returncode}\n{o.stderr}"
    assert o.returncode in (0, 1), f"{_id(file)}: exit {o.returncode}\n{o.stderr}"
    rel = _id(file)
    must_render = rel in OTHER_FORMATS or rel.removeprefix("glTF2/") in MUST_RENDER_GLTF
    must_fail = rel.startswith("invalid/empty.")
    if must_render:
        assert o.returncode == 0, f"{rel} must render:\n{o.stderr}"
    if must_fail:
        assert o.returncode == 1, f"{rel} must fail with exit 1 (got {o.returncode})"
    if o.returncode == 0:
        _check_rendered(o)
    else:
        _check_error_line(o)


def test_model_set_is_complete_and_fast(outcomes):
    gltf = [f for f in FILES if f.suffix.lower() in (".gltf", ".glb")]
    assert len(gltf) >= 40, f"only {len(gltf)} glTF2 models found"
    rendered = sum(o.returncode == 0 for o in outcomes.values())
    assert rendered >= 20, f"only {rendered} of {len(outcomes)} models rendered"
    slowest = max(outcomes.values(), key=lambda o: o.seconds)
    total = sum(o.seconds for o in outcomes.values())
    # Not a correctness limit: keeps the suite under its ctest timeout with a margin.
    assert total / PARALLEL < 240, (f"models took {total:.0f} s of render time (slowest "
                                    f"{_id(slowest.file)}: {slowest.seconds:.1f} s)")
