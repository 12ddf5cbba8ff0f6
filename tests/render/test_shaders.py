"""The bundled layer shaders (docs/bundled-shaders.md) and the CLI's shader options, end to
end through `slabfarm render` (issue 4).

1. The issue's "done when": the demo with glow, depth and idfile writes a PSD with every
   standard layer, then "Glow" and "Depth" (in that order; the shaders' working layers are
   not written), one PGM per slab covering every row, and no glow temp files.
2. idfile: the PGMs (read with PIL) equal the per-pixel majority (ties: the first in scan order) of
   the sub-pixel group ids, which a 2W x 2H, S = 1 render of the same camera gives exactly
   (sub-pixel centres are fixed, docs/anti-aliasing.md: sub-pixel (k, l) of pixel (i, j) at
   S = 2 is the centre of pixel (2i + k, 2j + l) at S = 1). Where no tie decides, the Group
   ID layer's colours and the PGM ids are a bijection, background 0 <-> transparent black.
3. depth: a wall at distance 8 in front of a perspective camera; the Depth layer equals the
   mean of the ray distances 8 |(X, Y, -1)| of each pixel's sub-pixels (box filter), raw at
   32 bits and (d - near) / (far - near) at 16 bits linear; background alpha 0.
4. glow: an emitter whose part above the threshold is (1, 0.6, 0.2) — 255, 153 and 51 at
   8 bits, exact, so the radius-0 reference is not biased by the 8-bit lines; the 20 x 16 px
   square lies 16 px or more (5 sigma) from the borders. radius 3 keeps the layer's sum
   within 1 % per channel and adds radius^2 to its spatial variance.
5. the CLI: a missing shader, a bad parameter, --shader-path and SLABFARM_SHADER_PATH (and
   their order), [[shader]] tables in a job file, --shader before the SCENE argument.
6. Ctrl-C in glow's Proc phase: exit 1, "cancelled", no PSD, no temp files.

Decisions:
- A missing shader and a bad shader parameter exit 1 (cli/render_command.cpp: "the scene or
  the render failed"): they are found when the renderer loads the shaders, after the scene.
- The built-in shader folder is the build's `lib/shaders` next to `bin/` of SLABFARM_BIN
  (the CLI looks there too: SLABFARM_BUILTIN_SHADER_DIR); the copies for the search-path
  tests come from it.
- SIGINT is sent when the log shows the end of the slabs ("frame 0: N slabs in"), not when
  it shows "glow: blurring": the host shows the Proc status string only from
  HostLayersWriteSlabLineProc, i.e. after the blur, when a few milliseconds of line writing
  are left and a signal would race the PSD's writing. After the slabs, glow blurs for about
  2 s (640x480, S = 2, radius 50) without a callback, then its first line is refused.
- A cancel during the slabs never reaches ProcLayers: glow's Cleanup removes the temp files it
  wrote and Proc did not read.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import signal
import subprocess
import threading
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from gltf_writer import Gltf, plane_y, quad
from render_tools import ALL_LAYERS, RENDER_TIMEOUT, OrthoDown, RenderedPsd, render

ERROR = "slabfarm: error: "


# --- helpers -------------------------------------------------------------------------------

def _env(**extra) -> dict:
    """The environment without a shader path of the caller's, plus `extra`."""
    env = {k: v for k, v in os.environ.items() if k != "SLABFARM_SHADER_PATH"}
    env.update(extra)
    return env


def _run(slabfarm_bin, *args, env=None, cwd=None) -> subprocess.CompletedProcess:
    proc = subprocess.run([slabfarm_bin, "render", *map(str, args)], capture_output=True,
                          text=True, timeout=RENDER_TIMEOUT, env=env or _env(), cwd=cwd)
    assert proc.returncode >= 0, f"killed by signal {-proc.returncode}: {args}\n{proc.stderr}"
    return proc


def _ok(proc, out: Path) -> RenderedPsd:
    assert proc.returncode == 0, f"render failed ({proc.returncode}):\n{proc.stderr}"
    return RenderedPsd(out)


def _error_line(proc) -> str:
    """The one error line a failed render prints, without the prefix."""
    errors = [l for l in proc.stderr.splitlines() if l.startswith(ERROR)]
    assert len(errors) == 1, f"want exactly one error line, got:\n{proc.stderr}"
    return errors[0][len(ERROR):]


@pytest.fixture(scope="session")
def shader_dir(slabfarm_bin) -> Path:
    d = Path(slabfarm_bin).resolve().parent.parent / "lib" / "shaders"
    if not all((d / f"{n}.so").is_file() for n in ("standard", "depth", "glow", "idfile")):
        pytest.fail(f"{d}: the bundled shaders are not built (target slabfarm_shaders)",
                    pytrace=False)
    return d


def _leftovers(folder: Path) -> list[str]:
    """glow's temp files and any half-written file (.part) in the folder."""
    return sorted(p.name for p in folder.iterdir()
                  if re.search(r"\.glow\d+\.\d+\.tmp$", p.name) or p.name.endswith(".part"))


PGM_COMMENT = re.compile(rb"# slabfarm idfile: group ids, rows (\d+)\.\.(\d+) of (\d+)x(\d+)\n")


def _id_slabs(psd: Path) -> list[tuple[int, int, np.ndarray, tuple[int, int]]]:
    """(top, bottom, ids, (W, H)) of every `<stem>.ids.NNNNN.pgm` beside the PSD, top first;
    each file checked against its name and its header comment (rows TOP..BOTTOM-1 of WxH)."""
    from PIL import Image
    slabs = []
    for f in sorted(psd.parent.glob(psd.stem + ".ids.*.pgm")):
        m = re.fullmatch(re.escape(psd.stem) + r"\.ids\.(\d{5})\.pgm", f.name)
        assert m, f"{f.name}: not a 5-digit row"
        raw = f.read_bytes()
        assert raw.startswith(b"P5\n"), f"{f.name}: not a binary PGM"
        c = PGM_COMMENT.search(raw[:200])
        assert c, f"{f.name}: no 'rows TOP..BOTTOM of WxH' comment: {raw[:80]!r}"
        top, last, w, h = map(int, c.groups())
        assert int(m.group(1)) == top, f"{f.name}: name row vs first row {top}"
        with Image.open(f) as im:
            assert im.size == (w, last - top + 1), f"{f.name}: {im.size} vs its comment"
            ids = np.array(im, np.int64)
        slabs.append((top, last + 1, ids, (w, h)))
    return slabs


def _assembled_ids(psd: Path, size: tuple[int, int]) -> np.ndarray:
    slabs = _id_slabs(psd)
    assert slabs, f"no {psd.stem}.ids.*.pgm beside {psd}"
    w, h = size
    row = 0
    for top, bottom, _ids, whole in slabs:
        assert whole == size, f"slab {top}: comment says {whole}, the image is {size}"
        assert top == row, f"slab rows do not follow on: {row} expected, {top} found"
        row = bottom
    assert row == h, f"the slabs end at row {row} of {h}"
    return np.concatenate([ids for _t, _b, ids, _w in slabs])


def _slab_count(stderr: str) -> int:
    m = re.search(r"frame 0: (\d+) slabs? in", stderr)
    assert m, f"no slab count in the log:\n{stderr}"
    return int(m.group(1))


# --- scenes --------------------------------------------------------------------------------

WALL_DISTANCE = 8.0
WALL_YFOV = math.radians(60)


def _wall(path: Path) -> Path:
    """A camera at the origin looking down -Z at an emitting wall z = -8, x in [-3, 3], y in
    [-2, 2] (the middle half of a 4:3 image at yfov 60 deg); black environment around it."""
    g = Gltf()
    d = WALL_DISTANCE
    g.node("wall", mesh=g.mesh(quad([(-3, -2, -d), (3, -2, -d), (3, 2, -d), (-3, 2, -d)]),
                               g.emitter("wall", (0.5, 0.5, 0.5))))
    g.node("camera", camera=g.perspective(WALL_YFOV, znear=0.05))
    g.environment((0, 0, 0))
    g.ambient((0, 0, 0))
    return g.write(path)


def _wall_truth(w: int, h: int, s: int):
    """Per pixel of a W x H, S x S render of _wall: (the mean ray distance of its sub-pixels,
    all sub-pixels on the wall, none on it). Sub-pixel centres in camera space are
    (X, Y, -1) through (i + (k + 0.5) / S, j + (l + 0.5) / S)."""
    half_h = math.tan(WALL_YFOV / 2)
    half_w = half_h * w / h
    k = (np.arange(s) + 0.5) / s
    sx = (np.arange(w)[:, None] + k).reshape(-1)
    sy = (np.arange(h)[:, None] + k).reshape(-1)
    X, Y = np.meshgrid((2 * sx / w - 1) * half_w, (1 - 2 * sy / h) * half_h)
    d = WALL_DISTANCE
    on = (np.abs(d * X) < 3) & (np.abs(d * Y) < 2)
    # Setup check: no sub-pixel centre within 0.01 of the wall's border (float rounding).
    assert min(np.abs(np.abs(d * X) - 3).min(), np.abs(np.abs(d * Y) - 2).min()) > 0.01
    dist = (d * np.sqrt(X * X + Y * Y + 1)).reshape(h, s, w, s).mean(axis=(1, 3))
    return (dist, on.reshape(h, s, w, s).all(axis=(1, 3)),
            ~on.reshape(h, s, w, s).any(axis=(1, 3)))


GLOW_SIZE = (64, 48)
GLOW_THRESHOLD = 0.8
GLOW_EMISSION = (1.8, 1.4, 1.0)   # above the threshold: (1, 0.6, 0.2)
GLOW_SQUARE = (-2.5, 2.5, -2.0, 2.0)   # world x0, x1, z0, z1: pixels 22..41 x 16..31


def _hot_square(path: Path, size=GLOW_SIZE, pixel=0.25) -> Path:
    """An emitting rectangle seen from straight above over black, 0.25 units per pixel: at
    64 x 48 its edges lie on pixel boundaries (x = -8 + 0.25 i)."""
    g = Gltf()
    x0, x1, z0, z1 = GLOW_SQUARE
    g.node("hot", mesh=g.mesh(plane_y(x0, x1, z0, z1), g.emitter("hot", GLOW_EMISSION)))
    OrthoDown(size[0], size[1], pixel).add_to(g)
    g.environment((0, 0, 0))
    g.ambient((0, 0, 0))
    return g.write(path)


# --- 1. the "done when" ------------------------------------------------------------

def test_demo_with_glow_depth_and_idfile(slabfarm_bin, tmp_path):
    out = tmp_path / "demo.psd"
    proc = render(slabfarm_bin, None, out, "--size", "64x48", "--subpixels", 2,
                  "--slab-rows", 16, "--shader", "glow", "--shader", "depth",
                  "--shader", "idfile")
    psd = RenderedPsd(out)
    # The standard layers first (the bundled `standard` shader), then the shaders' layers in
    # their order; "Glow source" and "idfile group" (flags 0) are not written.
    assert psd.names == ALL_LAYERS + ["Glow", "Depth"]
    from psd_tools.constants import BlendMode
    assert psd.record("Glow").blend_mode == BlendMode.LINEAR_DODGE
    assert psd.record("Glow").visible and not psd.record("Depth").visible
    glow = psd.rgb("Glow")
    assert glow.max() > 0.1, "the demo's highlights give no glow: the check proves nothing"
    depth = psd.layer("Depth")
    assert depth[..., 3].max() == 1 and depth[..., 3].min() == 0, "sky and surfaces expected"
    # One PGM per slab, their rows covering the image once.
    slabs = _id_slabs(out)
    assert len(slabs) == _slab_count(proc.stderr) == 3
    ids = _assembled_ids(out, (64, 48))
    assert ids.shape == (48, 64) and ids.max() > 1
    # Nothing else beside the PSD: no glow temp files, no .part.
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["demo.psd"] + [f"demo.ids.{t:05d}.pgm" for t, *_ in slabs])


# --- 2. idfile -----------------------------------------------------------------------------

def test_idfile_holds_the_majority_group_id(slabfarm_bin, tmp_path):
    w, h, s = 64, 48, 2
    # No motion blur: the shutter time of a sub-pixel must not differ between the renders.
    out = tmp_path / "ids.psd"
    render(slabfarm_bin, None, out, "--size", f"{w}x{h}", "--subpixels", s, "--shutter", 0,
           "--slab-rows", 16, "--shader", "idfile")
    fine = tmp_path / "fine.psd"
    render(slabfarm_bin, None, fine, "--size", f"{w * s}x{h * s}", "--subpixels", 1,
           "--shutter", 0, "--depth", 32, "--layers", "group_id")
    sub = RenderedPsd(fine).layer("Group ID")[..., 0]
    assert np.all(sub == np.round(sub)) and sub.min() == 0
    blocks = sub.astype(np.int64).reshape(h, s, w, s).transpose(0, 2, 1, 3).reshape(h, w, s * s)
    want = np.zeros((h, w), np.int64)
    tie = np.zeros((h, w), bool)
    for j in range(h):
        for i in range(w):
            seq = blocks[j, i].tolist()  # row-major inside the pixel
            count = Counter(seq)
            top = max(count.values())
            best = [k for k in seq if count[k] == top]  # in scan order: the first wins a tie
            want[j, i], tie[j, i] = best[0], len(set(best)) > 1
    assert len(np.unique(want)) >= 8, "the demo shows its objects"
    assert tie.sum() >= 10, "no 2-2 splits: the tie rule would go unchecked"
    ids = _assembled_ids(out, (w, h))
    bad = ids != want
    assert not bad.any(), (f"{int(bad.sum())} pixels differ from the majority of their "
                           f"sub-pixels, first (row, col) {np.argwhere(bad)[:3].tolist()}: "
                           f"got {ids[bad][:3]}, want {want[bad][:3]}")
    # Against the PSD's own Group ID layer (8-bit hash colours; both give ties to the first id in
    # scan order, so every pixel counts, ties included): a bijection.
    g = np.round(RenderedPsd(out).layer("Group ID") * 255).astype(np.int64)
    colour = ((g[..., 0] * 256 + g[..., 1]) * 256 + g[..., 2]) * 256 + g[..., 3]
    pairs = set(zip(colour.ravel().tolist(), ids.ravel().tolist()))
    by_colour, by_id = Counter(c for c, _ in pairs), Counter(i for _, i in pairs)
    assert all(n == 1 for n in by_colour.values()), f"a colour with several ids: {pairs}"
    assert all(n == 1 for n in by_id.values()), f"an id with several colours: {pairs}"
    background = dict((i, c) for c, i in pairs)[0]
    assert background == 0, "id 0 must be transparent black"


# --- 3. depth ------------------------------------------------------------------------------

@pytest.mark.parametrize("bits,spec,decode", [
    (32, "depth", lambda d: d),
    (16, "depth:near=6,far=14", lambda d: (d - 6.0) / 8.0),
], ids=["raw32", "near-far16"])
def test_depth_is_the_ray_distance(slabfarm_bin, tmp_path, bits, spec, decode):
    w, h, s = 64, 48, 2
    scene = _wall(tmp_path / "wall.gltf")
    out = tmp_path / "wall.psd"
    render(slabfarm_bin, scene, out, "--size", f"{w}x{h}", "--subpixels", s, "--filter", "box",
           "--depth", bits, "--transfer", "linear", "--layers", "coverage", "--shader", spec)
    psd = RenderedPsd(out)
    assert psd.names == ["Coverage", "Depth"]
    depth = psd.layer("Depth")
    dist, full, empty = _wall_truth(w, h, s)
    assert full.sum() > 500 and empty.sum() > 1000
    want = decode(dist)   # linear, so the mean of the decoded values
    assert want[full].max() / want[full].min() > 1.05, "the wall must show the off-axis growth"
    got = depth[..., :3][full]
    rel = np.abs(got / want[full][:, None] - 1)
    assert rel.max() <= 1e-3, (f"Depth differs from d / cos by {rel.max():.2e} relative; "
                               f"centre pixel {depth[h // 2, w // 2]}, want "
                               f"{want[h // 2, w // 2]:.6f}")
    assert np.all(depth[..., 3][full] == 1)
    assert np.all(depth[empty] == 0), "background must stay (0, 0, 0, 0)"
    # Edge pixels: alpha is the hit sub-pixels' share, as Coverage says.
    edge = ~full & ~empty
    cover = psd.layer("Coverage")[..., 0]
    assert np.abs(depth[..., 3][edge] - cover[edge]).max() <= 1e-4
    # ...and their value is the depth of the wall they partly show (straight alpha: the host
    # filters a shader's layer premultiplied and divides by alpha), not coverage x depth.
    assert edge.sum() > 10
    lo, hi = decode(dist[full].min() * 0.98), decode(dist[full].max() * 1.02)  # 2 % in scene units
    edge_values = depth[..., 0][edge]
    assert np.all((edge_values >= lo) & (edge_values <= hi)), (
        f"edge depths {edge_values.min():.4f}..{edge_values.max():.4f} outside the wall's "
        f"{lo:.4f}..{hi:.4f}")


# --- 4. glow -------------------------------------------------------------------------------

def _glow_render(slabfarm_bin, tmp_path, scene, radius) -> np.ndarray:
    out = tmp_path / f"glow_r{radius}.psd"
    w, h = GLOW_SIZE
    render(slabfarm_bin, scene, out, "--size", f"{w}x{h}", "--subpixels", 2, "--filter", "box",
           "--depth", 16, "--transfer", "linear", "--layers", "none",
           "--shader", f"glow:radius={radius},threshold={GLOW_THRESHOLD}")
    psd = RenderedPsd(out)
    assert psd.names == ["Glow"]
    layer = psd.layer("Glow")
    assert np.all(layer[..., 3] == 1), "glow lines are opaque"
    assert _leftovers(tmp_path) == []
    return layer[..., :3]


def _spread(img: np.ndarray) -> tuple[float, float]:
    """Variance (pixels^2) of the image's energy along x and along y."""
    e = img.sum(axis=-1)
    x = np.arange(e.shape[1]) + 0.5
    y = np.arange(e.shape[0]) + 0.5
    col, row = e.sum(axis=0), e.sum(axis=1)
    mx, my = (col * x).sum() / col.sum(), (row * y).sum() / row.sum()
    return (col * (x - mx) ** 2).sum() / col.sum(), (row * (y - my) ** 2).sum() / row.sum()


def test_glow_conserves_energy_and_spreads(slabfarm_bin, tmp_path):
    scene = _hot_square(tmp_path / "hot.gltf")
    sharp = _glow_render(slabfarm_bin, tmp_path, scene, 0)
    blurred = _glow_render(slabfarm_bin, tmp_path, scene, 3)
    # radius 0: the source itself, what the emitter gives above the threshold.
    inside = np.zeros(sharp.shape[:2], bool)
    inside[16:32, 22:42] = True
    bright = np.asarray(GLOW_EMISSION) - GLOW_THRESHOLD
    assert np.abs(sharp[inside] - bright).max() <= 1e-4, sharp[24, 32]
    assert np.all(sharp[~inside] == 0)
    # The blur moves energy, it does not make or lose it (8-bit lines: the tails below
    # 1/510 are lost; measured 0.99977, 0.99977, 0.99796 per channel).
    e0, e3 = sharp.sum(axis=(0, 1)), blurred.sum(axis=(0, 1))
    ratio = e3 / e0
    assert np.all(np.abs(ratio - 1) <= 0.01), f"glow energy ratio radius 3 / radius 0: {ratio}"
    # Wider than its source: a gaussian of sigma = radius adds radius^2 to the variance
    # (measured 8.87 and 8.88; the lost tails make it a little less).
    v0, v3 = np.array(_spread(sharp)), np.array(_spread(blurred))
    assert np.all(np.abs((v3 - v0) / 9.0 - 1) <= 0.05), f"variance {v0} -> {v3}, want +9"
    lit0 = (sharp.sum(-1) > 0).sum()
    lit3 = (blurred.sum(-1) > 0).sum()
    assert lit3 >= 2.5 * lit0, f"glow covers {lit3} pixels, its source {lit0}"
    assert blurred[inside].max() < 1.0, "the blur must lower the square's inside"


# --- 5. the CLI ----------------------------------------------------------------------------

def test_missing_shader_names_the_file_and_the_folders(slabfarm_bin, shader_dir, tmp_path):
    first, env_a, env_b = tmp_path / "first", tmp_path / "env a", tmp_path / "env_b"
    out = tmp_path / "x.psd"
    proc = _run(slabfarm_bin, "--demo", "--size", "16x12", "--shader-path", first,
                "--shader", "nosuch", "-o", out,
                env=_env(SLABFARM_SHADER_PATH=f"{env_a}::{env_b}"))
    assert proc.returncode == 1, f"exit {proc.returncode} (a render failure is 1):\n{proc.stderr}"
    line = _error_line(proc)
    assert "nosuch.so" in line and "'nosuch'" in line, line
    # Searched in this order: --shader-path, SLABFARM_SHADER_PATH's entries, the built-in one.
    where = [line.find(str(d)) for d in (first, env_a, env_b, shader_dir)]
    assert -1 not in where and where == sorted(where), f"folders missing or out of order: {line}"
    assert not out.exists()


def test_bad_shader_parameter_names_initialize(slabfarm_bin, tmp_path):
    out = tmp_path / "x.psd"
    proc = _run(slabfarm_bin, "--demo", "--size", "16x12", "--shader", "glow:radius=abc",
                "-o", out)
    assert proc.returncode == 1, proc.stderr
    line = _error_line(proc)
    assert "EIShaderInitialize returned 2" in line and "'glow'" in line, line
    assert not out.exists()


def test_search_path_order_finds_renamed_copies(slabfarm_bin, shader_dir, tmp_path):
    """A copy of depth under the name `pick` in one folder and of idfile under the same name
    in another: --shader-path comes before SLABFARM_SHADER_PATH, which comes before the
    built-in folder."""
    scene = _wall(tmp_path / "wall.gltf")
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    shutil.copy(shader_dir / "depth.so", a / "pick.so")
    shutil.copy(shader_dir / "idfile.so", b / "pick.so")
    common = ["--size", "32x24", "--subpixels", 2, "--layers", "coverage", "--shader", "pick"]

    out1 = tmp_path / "one.psd"
    psd = _ok(_run(slabfarm_bin, scene, *common, "--shader-path", a, "-o", out1,
                   env=_env(SLABFARM_SHADER_PATH=str(b))), out1)
    assert psd.names == ["Coverage", "Depth"]
    assert not list(tmp_path.glob("one.ids.*.pgm"))

    out2 = tmp_path / "two.psd"
    psd = _ok(_run(slabfarm_bin, scene, *common, "-o", out2,
                   env=_env(SLABFARM_SHADER_PATH=f"{tmp_path / 'none'}:{b}")), out2)
    assert psd.names == ["Coverage"]
    assert _assembled_ids(out2, (32, 24)).max() == 1   # the wall, node 0

    out3 = tmp_path / "three.psd"
    psd = _ok(_run(slabfarm_bin, scene, *common, "--shader-path", a, "-o", out3), out3)
    assert psd.names == ["Coverage", "Depth"]


def test_job_file_shader_tables(slabfarm_bin, shader_dir, tmp_path):
    job_dir = tmp_path / "job"
    (job_dir / "plugins").mkdir(parents=True)
    shutil.copy(shader_dir / "depth.so", job_dir / "plugins" / "my_depth.so")
    _wall(job_dir / "wall.gltf")
    (job_dir / "job.toml").write_text(
        'scene = "wall.gltf"\noutput = "out.psd"\n\n'
        '[render]\nsize = "32x24"\nsubpixels = 2\nfilter = "box"\ndepth = 16\n'
        'transfer = "linear"\nlayers = ["coverage"]\n\n'
        '[[shader]]\nname = "glow"\nparams = { radius = 1, threshold = 0.1 }\n\n'
        '[[shader]]\nname = "plugins/my_depth.so"\nparams = { near = 6, far = 14 }\n')
    # Run from the parent folder: the scene, the output and the shader's path resolve against
    # the job file's folder.
    proc = _run(slabfarm_bin, "--job", job_dir / "job.toml", cwd=tmp_path)
    psd = _ok(proc, job_dir / "out.psd")
    assert psd.names == ["Coverage", "Glow", "Depth"]
    # The parameters reached the shaders: depth normalised by near/far (the wall at 8..8.8:
    # 0.25..0.35), glow from threshold 0.1 (the wall emits 0.5; at the default 0.8: nothing).
    dist, full, _empty = _wall_truth(32, 24, 2)
    depth = psd.layer("Depth")[..., 0]
    assert np.abs(depth[full] - (dist[full] - 6) / 8).max() <= 1e-3, depth[12, 16]
    assert psd.rgb("Glow")[12, 16].max() > 0.3
    assert _leftovers(job_dir) == []


def test_shader_option_before_the_scene_argument(slabfarm_bin, tmp_path):
    scene = _wall(tmp_path / "wall.gltf")
    out = tmp_path / "x.psd"
    psd = _ok(_run(slabfarm_bin, "--shader", "depth", "--shader", "idfile", scene, "--size",
                   "16x12", "--layers", "none", "-o", out), out)
    assert psd.names == ["Depth"]
    assert len(_id_slabs(out)) >= 1


# --- 6. cancellation -----------------------------------------------------------------------

CANCEL_SIZE = "640x480"


def _start(slabfarm_bin, scene, out, *more) -> subprocess.Popen:
    proc = subprocess.Popen([slabfarm_bin, "render", str(scene), "-o", str(out), "--size",
                             CANCEL_SIZE, "--layers", "none", *map(str, more)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=_env())
    watchdog = threading.Timer(RENDER_TIMEOUT, proc.kill)
    watchdog.daemon = True
    watchdog.start()
    proc.watchdog = watchdog
    return proc


def _finish(proc) -> tuple[int, str, str]:
    out, err = proc.communicate()
    proc.watchdog.cancel()
    return proc.returncode, out, err


def test_ctrl_c_in_the_glow_proc_phase(slabfarm_bin, tmp_path):
    scene = _hot_square(tmp_path / "hot.gltf", size=(640, 480), pixel=0.025)
    out = tmp_path / "big.psd"
    proc = _start(slabfarm_bin, scene, out, "--subpixels", 2, "--shader", "glow:radius=50")
    seen = []
    for line in proc.stderr:
        seen.append(line)
        if re.search(r"frame 0: \d+ slabs in", line):   # the slabs are done: glow blurs now
            break
    else:
        pytest.fail(f"the render ended before its slabs were done:\n{''.join(seen)}")
    assert list(tmp_path.glob("big.psd.glow*.*.tmp")), "the slabs wrote no glow temp files"
    proc.send_signal(signal.SIGINT)
    rc, stdout, rest = _finish(proc)
    err = "".join(seen) + rest
    assert rc == 1, f"exit {rc} after Ctrl-C:\n{err}"
    line = _error_line(subprocess.CompletedProcess([], rc, stdout, err))
    assert "cancelled" in line and "EIShaderProcLayers" in line, line
    assert stdout == "" and not out.exists(), "a cancelled frame must not be written"
    assert _leftovers(tmp_path) == [], "glow's temp files must be removed after a cancel"


def test_ctrl_c_during_the_slabs_leaves_no_glow_temp_files(slabfarm_bin, tmp_path):
    scene = _hot_square(tmp_path / "hot.gltf", size=(640, 480), pixel=0.025)
    out = tmp_path / "big.psd"
    # Slabs of 4 rows at S = 4: 120 slabs of a few ms each, so a temp file exists long
    # before the last slab.
    proc = _start(slabfarm_bin, scene, out, "--shader", "glow:radius=1", "--slab-rows", 4,
                  "--subpixels", 4)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob("big.psd.glow*.*.tmp")):
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            pytest.fail("no glow temp file appeared while the slabs rendered")
        time.sleep(0.002)
    proc.send_signal(signal.SIGINT)
    rc, _stdout, err = _finish(proc)
    if not re.search(r"cancelled before slab \d+ of \d+", err):
        pytest.fail(f"the cancel did not land between slabs (exit {rc}):\n{err}")
    assert rc == 1 and not out.exists()
    assert _leftovers(tmp_path) == [], "glow's temp files must be removed after a cancel"
