"""Test scenes for the render suite, built with gltf_writer. Each builder returns the Gltf
and whatever the test needs to compute its expectation (cameras, geometry, constants).
"""

from __future__ import annotations

import math

import numpy as np

from gltf_writer import Gltf, box, look_rotation, plane_y, quad, quat_axis_angle
from render_tools import OrthoDown


def lambert_plane(h: float, intensity: float, base=(0.8, 0.5, 0.25)):
    """A large Lambert plane (y = 0) under a white point light at (0, h, 0), seen from
    straight above with 0.1 units per pixel; 81 x 45 pixels put pixel centres exactly over
    x = 0, +-h (h a multiple of 0.1) in row 22 (z = 0)."""
    g = Gltf()
    mat = g.material("lambert", base=(*base, 1.0), metallic=0.0, roughness=1.0)
    g.node("plane", mesh=g.mesh(plane_y(-20, 20, -20, 20), mat))
    g.node("light", light=g.light("point", intensity), translation=(0, h, 0))
    cam = OrthoDown(81, 45, 0.1, height=10.0)
    cam.add_to(g)
    g.ambient((0, 0, 0))
    return g, cam


# Edge offsets inside column EDGE_COLUMN, one per row: none lies within 0.012 px of a
# sub-pixel centre (k + 0.5) / S for S in COVERAGE_S, so float error cannot move a centre
# across the edge.
EDGE_OFFSETS = [0.02, 0.22, 0.27, 0.45, 0.52, 0.66, 0.8, 0.97]
EDGE_COLUMN = 6
COVERAGE_S = [1, 2, 3, 4, 5, 8]


def edge_strips():
    """Eight one-pixel-high strips (rows 0..7 of a 16 x 8 image, 1 unit per pixel, world x =
    column, z = row), strip j covering x >= EDGE_COLUMN + EDGE_OFFSETS[j] past the right
    border. The strips are nodes 0..7, so their Group ID is j + 1."""
    g = Gltf()
    mat = g.emitter("white", (1, 1, 1))
    for j, e in enumerate(EDGE_OFFSETS):
        g.node(f"strip {j}", mesh=g.mesh(plane_y(EDGE_COLUMN + e, 40, j, j + 1), mat))
    cam = OrthoDown(16, 8, 1.0, center=(8.0, 4.0), height=5.0)
    cam.add_to(g)
    return g, cam


TRIANGLE = [(2.3, 1.7), (21.6, 4.1), (9.2, 14.8)]   # (x, z), pixel units of a 24 x 16 image


def slanted_triangle():
    """One triangle with edges at unremarkable angles over a 24 x 16 image (1 unit/px)."""
    g = Gltf()
    mat = g.emitter("white", (1, 1, 1), double_sided=True)
    (ax, az), (bx, bz), (cx, cz) = TRIANGLE
    tri = (np.array([(ax, 0, az), (bx, 0, bz), (cx, 0, cz)], np.float64),
           np.tile([0.0, 1.0, 0.0], (3, 1)), None, np.array([0, 1, 2], np.uint32))
    g.node("triangle", mesh=g.mesh(tri, mat))
    cam = OrthoDown(24, 16, 1.0, center=(12.0, 8.0), height=5.0)
    cam.add_to(g)
    return g, cam


SLAB_TILT_DEG = 30.0
SLAB_IOR = 1.5
SLAB_THICKNESS = 1.0


def glass_slab():
    """A bright/dark edge on the ground (bright for x < 0) seen from straight above, 0.01
    units per pixel over x in [-1, 1]. Rows with z < -0.05 look through a glass slab
    (thickness 1, n = 1.5, volume) tilted 30 degrees about Z; rows with z > 0 see the edge
    directly. Environment black, no fog."""
    g = Gltf()
    bright = g.emitter("bright", (1, 1, 1))
    dark = g.emitter("dark", (0, 0, 0))
    g.node("bright ground", mesh=g.mesh(plane_y(-5, 0, -5, 5), bright))
    g.node("dark ground", mesh=g.mesh(plane_y(0, 5, -5, 5), dark))
    glass = g.material("glass", base=(1, 1, 1, 1), metallic=0.0, roughness=0.0,
                       transmission=1.0, ior=SLAB_IOR, volume_thickness=SLAB_THICKNESS)
    g.node("slab", mesh=g.mesh(box(10.0, SLAB_THICKNESS, 5.0), glass),
           translation=(0.0, 2.0, -2.55),
           rotation=quat_axis_angle((0, 0, 1), math.radians(SLAB_TILT_DEG)))
    cam = OrthoDown(200, 60, 0.01, height=10.0)
    cam.add_to(g)
    g.environment((0, 0, 0))
    g.ambient((0, 0, 0))
    return g, cam


def slab_shift_x() -> float:
    """Where the ground under a vertical ray through the tilted slab lands, minus where the
    ray entered (x), from Snell's law in 3-D (not from the closed form, which the test
    compares it with)."""
    th = math.radians(SLAB_TILT_DEG)
    n = np.array([-math.sin(th), math.cos(th), 0.0])   # the top face normal (+Y rotated)
    d = np.array([0.0, -1.0, 0.0])

    def refract(d, n, eta):
        cos_i = -np.dot(n, d)
        k = 1 - eta * eta * (1 - cos_i * cos_i)
        return eta * d + (eta * cos_i - math.sqrt(k)) * n

    inside = refract(d, n, 1 / SLAB_IOR)
    # Through the slab: from the top plane to the bottom plane, SLAB_THICKNESS apart along n.
    travel = SLAB_THICKNESS / -np.dot(inside, n)
    offset = inside * travel
    out = refract(inside, n, SLAB_IOR)   # n faces the ray coming down to the bottom face
    assert np.allclose(out, d), out
    # The exit ray is vertical again, so the ground point is the exit point's x.
    return float(offset[0])


FOG_COLOUR = (0.2, 0.4, 0.8)
FOG_SURFACE = (0.9, 0.2, 0.1)           # emissive (0.36, 0.08, 0.04) x strength 2.5
FOG_ENVIRONMENT = (0.1, 0.2, 0.3)       # color (0.05, 0.1, 0.15) x intensity 2
FOG_MODES = {"exponential": {"density": 0.15},
             "exponential2": {"density": 0.08},
             "linear": {"near": 8.0, "far": 12.0}}


def fog_factor(mode: str, d, density=0.0, near=0.0, far=100.0):
    d = np.asarray(d, np.float64)
    if mode == "exponential":
        return 1 - np.exp(-density * d)
    if mode == "exponential2":
        return 1 - np.exp(-(density * d) ** 2)
    return np.clip((d - near) / (far - near), 0, 1)


def _fog_materials(g: Gltf) -> int:
    return g.emitter("fogged", (0.36, 0.08, 0.04), strength=2.5, double_sided=True)


def fog_tilted_plane(mode: str):
    """Orthographic, looking down from y = 10 at a plane y = 1 + 0.3 x (x in [-9, 9], z in
    [-1.5, 1.5]) over a 64 x 16 image of 0.25 units/px (x in [-8, 8]): distance 10 - y(x)
    from 6.6 to 11.4 along the image; rows with |z| > 1.5 see the environment."""
    g = Gltf()
    mat = _fog_materials(g)
    y = lambda x: 1 + 0.3 * x  # noqa: E731
    corners = [(-9, y(-9), -1.5), (-9, y(-9), 1.5), (9, y(9), 1.5), (9, y(9), -1.5)]
    g.node("tilted", mesh=g.mesh(quad(corners), mat))
    cam = OrthoDown(64, 16, 0.25, height=10.0)
    cam.add_to(g)
    g.fog(mode, FOG_COLOUR, **FOG_MODES[mode])
    g.environment((0.05, 0.1, 0.15), 2.0)
    g.ambient((0, 0, 0))
    return g, cam, (lambda x: 10 - y(x)), (lambda z: np.abs(z) < 1.5)


PERSPECTIVE_YFOV = math.radians(60)


def fog_perspective(mode: str, size=(48, 27)):
    """A camera at the origin looking down -Z (yfov 60 deg) at a plane z = -8 facing it,
    x in [-3, 3], y in [-2, 2]: Euclidean distance 8 / cos(angle off axis)."""
    g = Gltf()
    mat = _fog_materials(g)
    g.node("wall", mesh=g.mesh(quad([(-3, -2, -8), (3, -2, -8), (3, 2, -8), (-3, 2, -8)]),
                               mat))
    g.node("camera", camera=g.perspective(PERSPECTIVE_YFOV, znear=0.05))
    g.fog(mode, FOG_COLOUR, **FOG_MODES[mode])
    g.environment((0.05, 0.1, 0.15), 2.0)
    g.ambient((0, 0, 0))
    return g, size


def perspective_pixel_rays(size, yfov=PERSPECTIVE_YFOV):
    """Camera-space unnormalised directions (x, y, -1) through every pixel centre."""
    w, h = size
    half_h = math.tan(yfov / 2)
    half_w = half_h * w / h
    sx = 2 * (np.arange(w) + 0.5) / w - 1
    sy = 1 - 2 * (np.arange(h) + 0.5) / h
    X, Y = np.meshgrid(sx * half_w, sy * half_h)
    return X, Y


# (height y, x range, z range, emitted colour, alpha), top first below the camera.
SHEETS = [(2.0, (-0.5, 3.0), (-0.3, 5.0), (0, 1, 0), 0.5),
          (1.0, (-3.0, 0.5), (-5.0, 0.3), (1, 0, 0), 0.5),
          (0.0, (-1.5, 1.5), (-5.0, 5.0), (0, 0, 1), 1.0)]


def transparency_stack():
    """SHEETS as emitters over a black environment: 50 % green over 50 % red over opaque
    blue, overlapping in every combination, 40 x 20 pixels of 0.1 over x in [-2, 2], z in
    [-1, 1] (every sheet edge on a pixel boundary)."""
    g = Gltf()
    for y, (x0, x1), (z0, z1), colour, alpha in SHEETS:
        extra = {} if alpha == 1 else {"alpha": alpha, "alpha_mode": "BLEND"}
        mat = g.emitter(f"{colour} {alpha}", colour, **extra)
        g.node(f"sheet {y}", mesh=g.mesh(plane_y(x0, x1, z0, z1, y=y), mat))
    cam = OrthoDown(40, 20, 0.1, height=10.0)
    cam.add_to(g)
    g.environment((0, 0, 0))
    g.ambient((0, 0, 0))
    return g, cam


def uv_quad():
    g = Gltf()
    mat = g.emitter("uv", (0.5, 0.5, 0.5))
    g.node("quad", mesh=g.mesh(plane_y(-1.5, 1.5, -0.8, 0.8), mat))
    cam = OrthoDown(32, 16, 0.125, height=5.0)
    cam.add_to(g)
    return g, cam


MOTION_FPS = 24.0
MOTION_SPEED = 48.0      # units per second along +x
MOTION_FRAME = 12        # t = 0.5 s: the quad's centre passes x = 0


def moving_quad():
    """A 4 x 2 quad moving along +x at 48 units/s (keys t = 0 .. 1 s, x = -24 .. 24), seen
    from above at 0.25 units/px (48 x 16 pixels over x in [-6, 6])."""
    g = Gltf()
    mat = g.emitter("mover", (1, 1, 1))
    n = g.node("mover", mesh=g.mesh(plane_y(-2, 2, -1, 1), mat))
    g.animate(n, "translation", [0.0, 1.0], [(-24, 0, 0), (24, 0, 0)])
    cam = OrthoDown(48, 16, 0.25, height=5.0)
    cam.add_to(g)
    return g, cam


def rich_scene():
    """Everything that feeds a layer at once, for the layer identity and determinism: a lit
    floor and box (diffuse, specular, shadows, ambient), a mirror (reflection), a glass box
    (refraction), a 50 % and a 30 % BLEND sheet (transparency passes), an emitter
    (luminance), exponential fog, an environment colour, a perspective camera, a point and
    a spot light. Placed so that every colour layer is non-zero somewhere (the lamp and
    the glass box are not behind the sheets; the key light's floor highlight is in view)."""
    g = Gltf()
    floor = g.material("floor", base=(0.7, 0.65, 0.6, 1), roughness=0.6)
    red = g.material("red plastic", base=(0.8, 0.1, 0.1, 1), roughness=0.3)
    mirror = g.material("mirror", base=(0.9, 0.9, 0.95, 1), metallic=1.0, roughness=0.0)
    glass = g.material("glass", base=(0.9, 1.0, 0.95, 1), roughness=0.0, transmission=1.0,
                       ior=1.5, volume_thickness=0.5)
    sheet = g.material("sheet 50%", base=(0.2, 0.4, 0.9, 0.5), alpha_mode="BLEND",
                       roughness=0.5, double_sided=True)
    veil = g.material("veil 30%", base=(0.9, 0.8, 0.2, 0.3), alpha_mode="BLEND",
                      roughness=0.8, double_sided=True)
    lamp = g.material("lamp", base=(0.1, 0.1, 0.1, 1), emissive=(1.0, 0.6, 0.2),
                      emissive_strength=3.0)
    g.node("floor", mesh=g.mesh(plane_y(-6, 6, -8, 4), floor))
    g.node("red box", mesh=g.mesh(box(1.0, 1.0, 1.0, center=(-1.2, 0.5, -1.0)), red))
    g.node("mirror", mesh=g.mesh(quad([(1.0, 0, -3.0), (3.0, 0, -2.0), (3.0, 2.0, -2.0),
                                       (1.0, 2.0, -3.0)]), mirror))
    g.node("glass box", mesh=g.mesh(box(0.8, 0.8, 0.8, center=(1.5, 0.4, 1.0)), glass))
    g.node("sheet", mesh=g.mesh(quad([(-2.5, 0.2, 1.2), (-0.5, 0.2, 1.2), (-0.5, 2.0, 1.2),
                                      (-2.5, 2.0, 1.2)]), sheet))
    g.node("veil", mesh=g.mesh(quad([(-2.0, 0.5, 2.0), (0.0, 0.5, 2.0), (0.0, 1.6, 2.0),
                                     (-2.0, 1.6, 2.0)]), veil))
    g.node("lamp", mesh=g.mesh(box(0.3, 0.3, 0.3, center=(-2.2, 2.6, -2.5)), lamp))
    g.node("key", light=g.light("point", 30.0, color=(1.0, 0.95, 0.9)),
           translation=(0.5, 3.5, -3.5))
    g.node("spot", light=g.light("spot", 40.0, color=(0.6, 0.7, 1.0), inner=0.2, outer=0.5),
           translation=(-3.0, 5.0, 1.0), rotation=look_rotation((0.5, -1.0, -0.4)))
    eye = np.array([0.5, 2.2, 6.0])
    g.node("camera", camera=g.perspective(math.radians(45), znear=0.05),
           translation=eye, rotation=look_rotation(np.array([0.0, 0.6, -1.0]) - eye))
    g.fog("exponential", (0.5, 0.55, 0.6), density=0.04)
    g.ambient((0.08, 0.08, 0.1))
    g.environment((0.15, 0.2, 0.3), 1.0)
    return g
