"""The ground truths of docs/testing-render.md in linear 32-bit renders.

Every scene is written by gltf_writer; most are seen by an orthographic camera looking
straight down, so pixel centres map to known world points and the expectation is a closed
formula per pixel. Renders are S = 1, box, unless the test is about sub-pixels: then a pixel
is exactly its sub-pixel sample, evaluated at the pixel centre.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import scenes
from render_tools import RenderedPsd, linear32, render


def _render(slabfarm_bin, tmp_path, g, size, *more, subpixels=1, name="scene"):
    src = g.write(tmp_path / f"{name}.gltf")
    out = tmp_path / f"{name}.psd"
    render(slabfarm_bin, src, out, *linear32(size, *more, subpixels=subpixels))
    psd = RenderedPsd(out)
    assert (psd.width, psd.height, psd.depth) == (*size, 32)
    return psd


def _where(mask: np.ndarray, n: int = 3):
    return [tuple(int(v) for v in p) for p in np.argwhere(mask)[:n]]


# --- 1. Lambert plane under a point light: cos^3 falloff -----------------------------------

@pytest.mark.parametrize("h", [2.0, 4.0])
def test_lambert_point_light_falloff(slabfarm_bin, tmp_path, h):
    intensity = 10.0
    base = (0.8, 0.5, 0.25)
    g, cam = scenes.lambert_plane(h, intensity, base)
    psd = _render(slabfarm_bin, tmp_path, g, cam.size)
    lights = psd.rgb("Lights")
    X, Z = np.meshgrid(cam.xs(), cam.zs())
    want = intensity * h / (h * h + X * X + Z * Z) ** 1.5     # EIAS Phong: no 1/pi
    # White light: the Lights layer is grey.
    assert np.abs(lights - lights[..., :1]).max() <= 1e-6 * lights.max()
    got = lights[..., 0]
    row, c0 = 22, 40                                          # world (0, 0): under the light
    assert abs(cam.xs()[c0]) < 1e-9 and abs(cam.zs()[row]) < 1e-9
    cs = c0 + int(round(h / cam.pixel_size))                  # offset s = h along x
    ratio = got[row, cs] / got[row, c0]
    assert abs(ratio / 0.35355339 - 1) <= 0.01, f"ratio at s = h: {ratio:.5f}, want 0.3536"
    assert abs(got[row, c0] / (intensity / h ** 2) - 1) <= 0.01, \
        f"peak {got[row, c0]:.5f}, want I/h^2 = {intensity / h ** 2:.5f}"
    rel = np.abs(got / want - 1)
    assert rel.max() <= 1e-3, (f"Lights differs from I h / (h^2 + s^2)^1.5 by "
                               f"{rel.max():.2e} relative at {_where(rel == rel.max())}")
    # Diffuse is the base colour, linear; the final image is diffuse * lights (+ the
    # dielectric highlight, which the Specular layer holds).
    diffuse = psd.rgb("Diffuse")
    assert np.abs(diffuse - np.asarray(base)).max() <= 1e-6, diffuse[row, c0]
    shade = psd.rgb("Shade Color")
    lit = diffuse * lights + psd.rgb("Specular")
    assert np.abs(shade - lit).max() <= 1e-5 * shade.max()


# --- 2. Half-plane coverage on the sub-pixel grid ------------------------------------------

def _grid_coverage(edge: float, s: int) -> float:
    """Covered sub-pixel centres (k + 0.5) / S to the right of `edge`, over S."""
    return sum((k + 0.5) / s > edge for k in range(s)) / s


@pytest.mark.parametrize("s", scenes.COVERAGE_S)
def test_half_plane_edge_coverage(slabfarm_bin, tmp_path, s):
    g, cam = scenes.edge_strips()
    psd = _render(slabfarm_bin, tmp_path, g, cam.size, subpixels=s)
    cov = psd.layer("Coverage")[..., 0]
    c = scenes.EDGE_COLUMN
    for j, e in enumerate(scenes.EDGE_OFFSETS):
        want = _grid_coverage(e, s)
        assert abs(cov[j, c] - want) <= 1e-6, \
            f"S={s}, edge at {e} px in the pixel: coverage {cov[j, c]:.6f}, want {want:.6f}"
        # The box ground truth 0.5 + s (s = offset of the edge from the pixel centre towards
        # the uncovered side) is the grid's limit: within half a sub-pixel of it.
        assert abs(cov[j, c] - (1 - e)) <= 0.5 / s + 1e-6
    assert np.all(np.abs(cov[:, c + 1:] - 1) <= 1e-6), "covered pixels are not 1"
    assert np.all(cov[:, :c] == 0), "uncovered pixels are not 0"
    # Group ID: node index + 1 where a strip covers the pixel, 0 where nothing does.
    gid = psd.layer("Group ID")[..., 0]
    want_gid = np.arange(1, 9, dtype=np.float64)[:, None]
    assert np.all(gid[:, c + 1:] == want_gid), gid[:, c + 1]
    assert np.all(gid[:, :c] == 0), gid[:, :c]


def _point_in_triangle(px, pz, tri):
    (ax, az), (bx, bz), (cx, cz) = tri
    def side(x0, z0, x1, z1):
        return (x1 - x0) * (pz - z0) - (z1 - z0) * (px - x0)
    d1, d2, d3 = side(ax, az, bx, bz), side(bx, bz, cx, cz), side(cx, cz, ax, az)
    return ((d1 >= 0) & (d2 >= 0) & (d3 >= 0)) | ((d1 <= 0) & (d2 <= 0) & (d3 <= 0))


def _edge_distance(px, pz, tri):
    out = np.full(np.shape(px), np.inf)
    for i in range(3):
        (x0, z0), (x1, z1) = tri[i], tri[(i + 1) % 3]
        lx, lz = x1 - x0, z1 - z0
        out = np.minimum(out, np.abs(lx * (pz - z0) - lz * (px - x0)) / math.hypot(lx, lz))
    return out


@pytest.mark.parametrize("s", [4, 8])
def test_slanted_edge_coverage_is_the_sub_pixel_count(slabfarm_bin, tmp_path, s):
    """Any edge angle: coverage = covered sub-pixel centres / S^2 (ground truth 3), counted
    here by a point-in-triangle test of every sub-pixel centre."""
    g, cam = scenes.slanted_triangle()
    psd = _render(slabfarm_bin, tmp_path, g, cam.size, subpixels=s)
    cov = psd.layer("Coverage")[..., 0]
    w, h = cam.size
    k = (np.arange(s) + 0.5) / s
    sx = (np.arange(w)[:, None] + k[None, :]).reshape(-1)          # sub-pixel x centres
    sz = (np.arange(h)[:, None] + k[None, :]).reshape(-1)
    PX, PZ = np.meshgrid(sx, sz)                                   # (h*s, w*s)
    inside = _point_in_triangle(PX, PZ, scenes.TRIANGLE).astype(np.float64)
    want = inside.reshape(h, s, w, s).mean(axis=(1, 3))
    # A centre within 1e-3 px of an edge could go either way in float: skip its pixel.
    near = (_edge_distance(PX, PZ, scenes.TRIANGLE) < 1e-3).reshape(h, s, w, s).any(
        axis=(1, 3))
    bad = (np.abs(cov - want) > 1e-6) & ~near
    assert not bad.any(), (f"S={s}: coverage differs from the sub-pixel count at (row, col) "
                           f"{_where(bad)}: got {cov[bad][:3]}, want {want[bad][:3]}")
    assert (~near).sum() >= 0.9 * w * h
    # Opaque coverage sums to the triangle's area, to the grid's resolution.
    (ax, az), (bx, bz), (cx, cz) = scenes.TRIANGLE
    area = abs((bx - ax) * (cz - az) - (cx - ax) * (bz - az)) / 2
    assert abs(cov.sum() - area) <= 0.02 * area


# --- 3. Glass slab: lateral shift ----------------------------------------------------------

def test_glass_slab_lateral_shift(slabfarm_bin, tmp_path):
    s = 8
    g, cam = scenes.glass_slab()
    psd = _render(slabfarm_bin, tmp_path, g, cam.size, subpixels=s)
    shift = scenes.slab_shift_x()
    th = math.radians(scenes.SLAB_TILT_DEG)
    tt = math.asin(math.sin(th) / scenes.SLAB_IOR)
    assert abs(abs(shift) - scenes.SLAB_THICKNESS * math.sin(th - tt) / math.cos(tt)) < 1e-9
    assert abs(abs(shift) - 0.1938) < 1e-4
    value = psd.rgb("Shade Color").mean(axis=-1)
    xs, zs = cam.xs(), cam.zs()

    def edge_positions(rows):
        """Per row, where the bright region (bright for small x) ends: x_left + p * sum of
        the row normalised between its far-dark and far-bright levels. Box filter at S x S:
        exact up to the 1/S-pixel quantisation of the edge."""
        out = []
        for r in rows:
            v = value[r]
            bright = np.median(v[xs < -0.6])
            dark = np.median(v[xs > 0.6])
            assert bright - dark > 0.2, f"row {r}: no edge visible ({bright:.3f}/{dark:.3f})"
            frac = (v - dark) / (bright - dark)
            out.append(cam.x0 + cam.pixel_size * frac.sum())
        return np.array(out)

    direct = edge_positions(np.nonzero(zs > 0.1)[0])
    through = edge_positions(np.nonzero(zs < -0.1)[0])
    quant = cam.pixel_size / s
    # Direct view: the edge at x = 0, to the sub-pixel quantisation.
    assert np.abs(direct).max() <= quant + 1e-6, f"direct edge at {direct.min()}..{direct.max()}"
    # Through the slab the ground under image x is at x + shift, so the edge shows at -shift.
    # Tolerance: quantisation (p / S) plus rays that bounce twice inside the slab
    # (weight <= R0^2 = 0.0016 of the edge, displaced by under a unit) — 0.003 in all,
    # 1.5 % of the shift, while no refraction (or a thin wall) errs by the whole 0.194.
    err = np.abs(through - (-shift))
    assert err.max() <= 0.003, (f"edge seen through the slab at {np.median(through):.5f} "
                                f"(rows {through.min():.5f}..{through.max():.5f}), "
                                f"want {-shift:.5f}")


# --- 4. Fog -------------------------------------------------------------------------------

def _check_fog(psd, mode, d, surface_mask, what):
    f = scenes.fog_factor(mode, d, **scenes.FOG_MODES[mode])[..., None]
    C = np.asarray(scenes.FOG_SURFACE)
    F = np.asarray(scenes.FOG_COLOUR)
    E = np.asarray(scenes.FOG_ENVIRONMENT)
    want = np.where(surface_mask[..., None], C * (1 - f) + F * f, E)
    shade = psd.rgb("Shade Color")
    err = np.abs(shade - want)
    # Float32 hit distances (~1e-6 relative) and expf: ~1e-6. A wrong formula or planar
    # instead of Euclidean distance errs by > 1e-2, distance measured from the near plane
    # instead of the camera by 3e-4 or more (znear 0.01 / 0.05 here).
    assert err.max() <= 1e-4, (f"{what} {mode}: final differs from C*T + F*(1-T) by "
                               f"{err.max():.2e} at {_where(err.max(axis=-1) == err.max())}")
    fog = psd.rgb("Fog")
    want_fog = np.where(surface_mask[..., None], F * f, 0.0)
    assert np.abs(fog - want_fog).max() <= 1e-4, f"{what} {mode}: Fog layer is not f * fogColor"
    lum = psd.rgb("Luminance")
    want_lum = np.where(surface_mask[..., None], C * (1 - f), 0.0)
    lum_err = np.abs(lum - want_lum)
    assert lum_err[surface_mask].max() <= 1e-4, \
        f"{what} {mode}: Luminance is not the emitted colour attenuated by the fog"
    # Rays that miss see the environment, unfogged (whichever layer holds it).
    assert np.abs(shade[~surface_mask] - E).max() <= 1e-6, f"{what}: environment is fogged"


@pytest.mark.parametrize("mode", list(scenes.FOG_MODES))
def test_fog_orthographic_tilted_plane(slabfarm_bin, tmp_path, mode):
    g, cam, dist, on_plane = scenes.fog_tilted_plane(mode)
    psd = _render(slabfarm_bin, tmp_path, g, cam.size)
    X, Z = np.meshgrid(cam.xs(), cam.zs())
    _check_fog(psd, mode, dist(X), on_plane(Z), "orthographic")


@pytest.mark.parametrize("mode", ["exponential", "linear"])
def test_fog_perspective_uses_euclidean_distance(slabfarm_bin, tmp_path, mode):
    g, size = scenes.fog_perspective(mode)
    psd = _render(slabfarm_bin, tmp_path, g, size)
    X, Y = scenes.perspective_pixel_rays(size)
    # The ray (X, Y, -1) reaches z = -8 at (8X, 8Y): on the wall where |8X| < 3, |8Y| < 2;
    # its Euclidean length is 8 |(X, Y, -1)|, up to 1.7 times the planar depth 8 here.
    on_wall = (np.abs(8 * X) < 3) & (np.abs(8 * Y) < 2)
    # Setup check: no pixel centre within 1e-3 of the wall's border, where float rounding
    # could decide either way.
    assert not ((np.abs(np.abs(8 * X) - 3) < 1e-3) | (np.abs(np.abs(8 * Y) - 2) < 1e-3)).any()
    d = 8 * np.sqrt(X * X + Y * Y + 1)
    _check_fog(psd, mode, d, on_wall, "perspective")


# --- 5. Transparency passes ----------------------------------------------------------------

def _stack_expectation(cam):
    """Front-to-back C = sum c_i a_i prod_{j<i} (1 - a_j) at every pixel centre, plus the
    first pass alone and what passes >= 2 add."""
    X, Z = np.meshgrid(cam.xs(), cam.zs())
    total = np.zeros(X.shape + (3,))
    first = np.zeros_like(total)
    remaining = np.ones(X.shape)
    seen = np.zeros(X.shape, bool)
    for _y, (x0, x1), (z0, z1), colour, alpha in scenes.SHEETS:   # top first
        hit = (X > x0) & (X < x1) & (Z > z0) & (Z < z1)
        w = np.where(hit, remaining * alpha, 0.0)
        total += w[..., None] * np.asarray(colour, np.float64)
        first += np.where((hit & ~seen)[..., None], w[..., None] * np.asarray(colour), 0.0)
        seen |= hit
        remaining = np.where(hit, remaining * (1 - alpha), remaining)
    return total, first, total - first, seen


def test_transparency_passes(slabfarm_bin, tmp_path):
    g, cam = scenes.transparency_stack()
    psd = _render(slabfarm_bin, tmp_path, g, cam.size)
    total, first, later, seen = _stack_expectation(cam)
    shade = psd.rgb("Shade Color")
    # Ground truth 7's own case: 50 % red over opaque blue (x in (-1.5, -0.5), z < -0.3).
    i = np.argmin(np.abs(cam.xs() + 1.0))
    j = np.argmin(np.abs(cam.zs() + 0.7))
    assert np.abs(shade[j, i] - (0.5, 0, 0.5)).max() <= 1e-6, shade[j, i]
    err = np.abs(shade - total).max(axis=-1)
    assert err.max() <= 1e-6, (f"final differs from front-to-back compositing at "
                               f"{_where(err > 1e-6)}: got {shade[err > 1e-6][:3]}, "
                               f"want {total[err > 1e-6][:3]}")
    lum = psd.rgb("Luminance")
    trans = psd.rgb("Transparency")
    assert np.abs(lum - first).max() <= 1e-6, "Luminance is not the first pass (a_1 c_1)"
    assert np.abs(trans - later).max() <= 1e-6, "Transparency is not what passes >= 2 add"
    cov = psd.layer("Coverage")[..., 0]
    assert np.array_equal(cov, seen.astype(np.float64)), "Coverage is not 1 where hit"


# --- 6. Data layers: UV and motion vectors -------------------------------------------------

def test_uv_layer_holds_mesh_uvs(slabfarm_bin, tmp_path):
    g, cam = scenes.uv_quad()
    psd = _render(slabfarm_bin, tmp_path, g, cam.size)
    X, Z = np.meshgrid(cam.xs(), cam.zs())
    inside = (np.abs(X) < 1.5) & (np.abs(Z) < 0.8)
    uv = psd.layer("UV")
    want_u, want_v = (X + 1.5) / 3.0, (Z + 0.8) / 1.6
    assert np.abs(uv[..., 0] - want_u)[inside].max() <= 1e-5
    assert np.abs(uv[..., 1] - want_v)[inside].max() <= 1e-5
    assert np.all(uv[..., 2][inside] == 0) and np.all(uv[..., 3][inside] == 1)


def test_motion_vectors_of_a_moving_quad(slabfarm_bin, tmp_path):
    shutter = 0.5
    g, cam = scenes.moving_quad()
    psd = _render(slabfarm_bin, tmp_path, g, cam.size, "--frames",
                  f"{scenes.MOTION_FRAME}-{scenes.MOTION_FRAME}", "--fps",
                  str(scenes.MOTION_FPS), "--shutter", str(shutter))
    X, Z = np.meshgrid(cam.xs(), cam.zs())
    # Covered during the whole shutter however it is placed around the frame time.
    always = (np.abs(X) < 0.9) & (np.abs(Z) < 0.9)
    motion = psd.layer("Motion Blur")
    want_dx = scenes.MOTION_SPEED * shutter / scenes.MOTION_FPS / cam.pixel_size   # 4 px
    assert np.abs(motion[..., 0][always] - want_dx).max() <= 1e-3, \
        f"dx {motion[..., 0][always].min()}..{motion[..., 0][always].max()}, want {want_dx}"
    assert np.abs(motion[..., 1][always]).max() <= 1e-3
    assert np.all(psd.layer("Coverage")[..., 0][always] == 1)
