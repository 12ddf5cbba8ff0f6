"""Golden outputs: the SHA-256 of every file a fixed set of small renders writes (PSD or PSB,
idfile's PGMs, one PSD per frame), recorded in golden_outputs.json. The cases pin output bytes
across refactors. A change that is meant to change output (new PSD features) re-records the
file in the same commit and says so in the commit message:

    .venv/bin/python tests/render/test_golden_outputs.py --record --slabfarm build-NAME/bin/slabfarm
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import scenes  # noqa: E402

GOLDEN = HERE / "golden_outputs.json"
MODELS = Path("/usr/share/assimp/models")
TIMEOUT = 180  # seconds per render; each takes a few seconds

def small(subpixels: int = 2) -> list[str]:
    return ["--size", "128x72", "--subpixels", str(subpixels), "--threads", "2"]


SMALL = small()
# id, scene (None: --demo; an absolute path: a model file; else a scenes.py builder), the
# options after `-o OUT`, the output name, and optionally a case whose files must be equal.
# --threads is given so that the load does not depend on the machine (the bytes do not).
# The cases above the facet ones shade every sub-pixel (--shading subpixel, the exact
# reference): their bytes are the ones recorded before shading once per facet existed.
REFERENCE = ["--shading", "subpixel"]
CASES = [
    # Demo defaults: every standard layer, motion blur, the bundled glow; 8-bit.
    dict(id="demo_default", scene=None,
         options=["--size", "160x90", "--subpixels", "2", "--threads", "2"] + REFERENCE),
    # One PGM per slab: --slab-rows 24 gives three.
    dict(id="demo_glow_depth_idfile_16bit", scene=None,
         options=SMALL + ["--depth", "16", "--slab-rows", "24", "--shader", "glow",
                          "--shader", "depth", "--shader", "idfile"] + REFERENCE),
    dict(id="demo_all_32bit_gaussian_frames", scene=None,
         options=["--size", "96x54", "--subpixels", "3", "--threads", "2", "--layers", "all",
                  "--depth", "32", "--filter", "gaussian", "--shutter", "0.5",
                  "--frames", "3-4"] + REFERENCE),
    # Not the defaults of the cases above: linear 16-bit samples, another filter and seed.
    dict(id="demo_linear_16bit_mitchell", scene=None,
         options=["--size", "96x54", "--subpixels", "2", "--threads", "2", "--depth", "16",
                  "--transfer", "linear", "--filter", "mitchell:2", "--seed", "3",
                  "--layers", "default"] + REFERENCE),
    dict(id="demo_groups_psb", scene=None,
         options=SMALL + ["--groups", "kind", "--format", "psb", "--depth", "8"] + REFERENCE,
         output="out.psb"),
    dict(id="gltf_boxtextured_all", scene=str(MODELS / "glTF2/BoxTextured-glTF/BoxTextured.gltf"),
         options=SMALL + ["--layers", "all"] + REFERENCE),
    dict(id="glb_2cylinderengine_all",
         scene=str(MODELS / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"),
         options=SMALL + ["--layers", "all"] + REFERENCE),
    dict(id="obj_spider", scene=str(MODELS / "OBJ/spider.obj"), options=SMALL + REFERENCE),
    dict(id="dae_duck", scene=str(MODELS / "Collada/duck.dae"), options=SMALL + REFERENCE),
    dict(id="fbx_phong_cube", scene=str(MODELS / "FBX/phong_cube.fbx"), options=SMALL + REFERENCE),
    dict(id="rich_scene_32bit", scene="rich_scene",
         options=small(3) + ["--depth", "32", "--layers", "all"] + REFERENCE),
    # Two local worker processes through the farm: the same bytes as the in-process render.
    dict(id="demo_default_j2", scene=None,
         options=["--size", "160x90", "--subpixels", "2", "--threads", "1", "-j", "2"] + REFERENCE,
         same_as="demo_default"),
    # The default shading rate, once per facet per pixel (docs/rendering.md "Shading rate"):
    # per-pixel layers, stored sub-pixels under a wide filter with motion blur, layer shaders
    # (shader mode), a model, and the farm.
    dict(id="demo_default_facet", scene=None,
         options=["--size", "160x90", "--subpixels", "4", "--threads", "2"]),
    dict(id="demo_all_32bit_gaussian_frames_facet", scene=None,
         options=["--size", "96x54", "--subpixels", "3", "--threads", "2", "--layers", "all",
                  "--depth", "32", "--filter", "gaussian", "--shutter", "0.5",
                  "--frames", "3-4"]),
    dict(id="demo_glow_depth_idfile_16bit_facet", scene=None,
         options=SMALL + ["--depth", "16", "--slab-rows", "24", "--shader", "glow",
                          "--shader", "depth", "--shader", "idfile"]),
    dict(id="glb_2cylinderengine_all_facet",
         scene=str(MODELS / "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"),
         options=small(4) + ["--layers", "all"]),
    dict(id="demo_default_facet_j2", scene=None,
         options=["--size", "160x90", "--subpixels", "4", "--threads", "1", "-j", "2"],
         same_as="demo_default_facet"),
]
for _c in CASES:
    _c.setdefault("output", "out.psd")


def _definition(case: dict) -> dict:
    """What a case asks for (not what it wrote)."""
    return {k: case[k] for k in ("id", "scene", "options", "output", "same_as") if k in case}


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _scene_file(case: dict, folder: Path) -> Path | None:
    """The scene file to render: None for the demo; a builder's scene is written into folder."""
    scene = case["scene"]
    if scene is None:
        return None
    if scene.startswith("/"):
        path = Path(scene)
        if not path.is_file():
            raise FileNotFoundError(f"{case['id']}: {path} is missing (Debian package "
                                    "assimp-testmodels)")
        return path
    built = getattr(scenes, scene)()
    g = built[0] if isinstance(built, tuple) else built
    folder.mkdir(parents=True, exist_ok=True)
    return g.write(folder / f"{scene}.gltf")


def _command(slabfarm_bin: str, case: dict, scene: Path | None, out_dir: Path) -> list[str]:
    return [slabfarm_bin, "render", *(["--demo"] if scene is None else [str(scene)]),
            "-o", str(out_dir / case["output"]), *case["options"]]


def render_case(slabfarm_bin: str, case: dict, work: Path) -> tuple[dict, str | None, list]:
    """Renders a case into work/out (empty before); returns ({file name: (sha256, bytes)} of
    everything in it, the builder scene's sha256 or None, the command)."""
    scene = _scene_file(case, work / "scene")
    out_dir = work / "out"
    out_dir.mkdir(parents=True)
    cmd = _command(slabfarm_bin, case, scene, out_dir)
    env = {k: v for k, v in os.environ.items() if k != "SLABFARM_SHADER_PATH"}  # bundled only
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, env=env)
    if proc.returncode != 0:
        raise AssertionError(f"{case['id']}: render failed ({proc.returncode}): {' '.join(cmd)}\n"
                             f"{proc.stderr}")
    files = {str(p.relative_to(out_dir)): (_sha256(p), p.stat().st_size)
             for p in sorted(out_dir.rglob("*")) if p.is_file()}
    scene_sha = _sha256(scene) if scene is not None and not case["scene"].startswith("/") else None
    return files, scene_sha, cmd


# --- the test ------------------------------------------------------------------------------

def _load() -> dict:
    return json.loads(GOLDEN.read_text()) if GOLDEN.is_file() else {"cases": []}


RECORDED = _load()


def test_the_recorded_cases_are_the_modules_cases():
    assert GOLDEN.is_file(), f"{GOLDEN} is missing: record it (see the module docstring)"
    recorded = [_definition(c) for c in RECORDED["cases"]]
    wanted = [_definition(c) for c in CASES]
    assert recorded == wanted, (f"{GOLDEN.name} holds other cases than CASES: re-record it "
                                "(see the module docstring)")


@pytest.mark.parametrize("case", RECORDED["cases"], ids=[c["id"] for c in RECORDED["cases"]])
def test_output_bytes_are_the_recorded_ones(slabfarm_bin, tmp_path, case):
    files, scene_sha, cmd = render_case(slabfarm_bin, case, tmp_path)
    want = {f["name"]: (f["sha256"], f["bytes"]) for f in case["files"]}
    problems = []
    if case.get("scene_sha256") and scene_sha != case["scene_sha256"]:
        problems.append(f"the scene scenes.{case['scene']}() writes changed: sha256 {scene_sha}, "
                        f"recorded {case['scene_sha256']} (the test scene, not only the renderer, "
                        "differs)")
    for name in sorted(want.keys() | files.keys()):
        if name not in files:
            problems.append(f"{name}: not written (recorded sha256 {want[name][0]})")
        elif name not in want:
            problems.append(f"{name}: written but not recorded (sha256 {files[name][0]})")
        elif files[name] != want[name]:
            (got, got_n), (rec, rec_n) = files[name], want[name]
            problems.append(f"{name}: sha256 {got} ({got_n} bytes), recorded {rec} "
                            f"({rec_n} bytes)")
    if problems:
        pytest.fail(f"case {case['id']}: output differs from {GOLDEN.name}:\n  "
                    + "\n  ".join(problems) + f"\ncommand: {' '.join(cmd)}", pytrace=False)


# --- record mode ---------------------------------------------------------------------------

def _commit_of(slabfarm_bin: str) -> str:
    """The short commit of the git tree the binary lies in, '+dirty' if tracked files differ."""
    where = str(Path(slabfarm_bin).resolve().parent)
    git = ["git", "-C", where]
    rev = subprocess.run(git + ["rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    if rev.returncode != 0:
        sys.exit(f"cannot tell the commit of {slabfarm_bin}: give --commit")
    dirty = subprocess.run(git + ["status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    return rev.stdout.strip() + ("+dirty" if dirty else "")


def _dump(doc: dict) -> str:
    """JSON with one line per option list and per file."""
    out = ["{", f' "comment": {json.dumps(doc["comment"])},', ' "cases": [']
    for i, c in enumerate(doc["cases"]):
        out.append("  {")
        fields = [f'   "{k}": {json.dumps(c[k])}' for k in c if k != "files"]
        files = ",\n".join(f"    {json.dumps(f)}" for f in c["files"])
        out.append(",\n".join(fields + [f'   "files": [\n{files}\n   ]']))
        out.append("  }" + ("," if i + 1 < len(doc["cases"]) else ""))
    out += [" ]", "}"]
    return "\n".join(out) + "\n"


def record(slabfarm_bin: str, commit: str, runs: int) -> None:
    cases = []
    for case in CASES:
        results = []
        for run in range(runs):
            with tempfile.TemporaryDirectory(prefix=f"golden-{case['id']}-") as tmp:
                results.append(render_case(slabfarm_bin, case, Path(tmp))[:2])
        for run, other in enumerate(results[1:], 1):
            if other != results[0]:
                sys.exit(f"{case['id']}: run {run + 1} differs from run 1 — not deterministic, "
                         f"nothing written:\n{results[0]}\n{other}")
        files, scene_sha = results[0]
        if not files:
            sys.exit(f"{case['id']}: the render wrote no file")
        entry = _definition(case)
        if scene_sha:
            entry["scene_sha256"] = scene_sha
        entry["files"] = [{"name": n, "bytes": b, "sha256": s} for n, (s, b) in files.items()]
        cases.append(entry)
        print(f"{case['id']}: {len(files)} file{'s' if len(files) > 1 else ''}, "
              f"{runs} runs alike", file=sys.stderr)
    by_id = {c["id"]: c for c in cases}
    for c in cases:
        if "same_as" in c and c["files"] != by_id[c["same_as"]]["files"]:
            sys.exit(f"{c['id']}: differs from {c['same_as']}, nothing written")
    doc = {"comment": f"recorded from commit {commit} with "
                      "tests/render/test_golden_outputs.py --record", "cases": cases}
    GOLDEN.write_text(_dump(doc))
    print(f"wrote {GOLDEN}", file=sys.stderr)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=f"Rewrites {GOLDEN.name} from a slabfarm binary.")
    parser.add_argument("--record", action="store_true", required=True,
                        help=f"render every case and rewrite {GOLDEN.name}")
    parser.add_argument("--slabfarm", required=True, help="the slabfarm binary to record from")
    parser.add_argument("--commit", help="the commit it was built from (default: its git tree's)")
    parser.add_argument("--runs", type=int, default=2,
                        help="renders per case that must agree before recording (default 2)")
    a = parser.parse_args()
    record(a.slabfarm, a.commit or _commit_of(a.slabfarm), max(1, a.runs))
