"""The Blender side of bench/peer: scene B of docs/benchmarks.md rebuilt in Blender, rendered once
with Cycles on the CPU, timed inside Blender.

Run by cycles_peer.py as `blender -b --factory-startup --python cycles_render.py -- ARGS`; not
meant to be run by hand. It mirrors bench/render_scene.cpp and the scene library's
addDefaultsWhereMissing (the fitted camera): every position is computed in glTF's axes (+Y up)
from the imported model's bounds, then turned into Blender's (+Z up), so the two renderers frame
the same view. What it prints: one line `cycles_render: {json}` with the timings, the scene and
the files written; errors go to stderr with exit code 1. Single-threaded Python; Cycles itself
renders on --threads threads.

Choices (docs/benchmarks.md "bench/peer"): direct light only (max bounces 0: our materials cast
no secondary rays on this scene), hard point light, box filter of one pixel, no adaptive
sampling, no denoising, a fixed seed, the "Standard" view transform so the PNG is plain sRGB.
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import sys
import time

import bpy
import numpy as _np

# Debian's Blender 3.4 glTF importer still says np.bool, which numpy 1.24 removed: give it back
# before importing, or every import of a mesh fails.
if "bool" not in _np.__dict__:
    _np.bool = bool

from mathutils import Matrix, Vector  # noqa: E402  (Blender's own module)

# glTF axes (+Y up, +Z to the viewer) to Blender's (+Z up, -Y to the viewer), as the importer
# converts: blender (x, y, z) = gltf (x, -z, y).
GLTF_TO_BLENDER = Matrix(((1, 0, 0, 0), (0, 0, -1, 0), (0, 1, 0, 0), (0, 0, 0, 1)))
BLENDER_TO_GLTF = GLTF_TO_BLENDER.inverted()

MODEL_PASS_INDEX = 1  # IndexOB of every model object; the ground keeps 0


def parse_args(argv: list[str]) -> argparse.Namespace:
    p = argparse.ArgumentParser(prog="cycles_render.py")
    p.add_argument("--model", required=True)
    p.add_argument("--width", type=int, required=True)
    p.add_argument("--height", type=int, required=True)
    p.add_argument("--samples", type=int, required=True)
    p.add_argument("--threads", type=int, required=True)
    p.add_argument("--exr", required=True, help="every pass, multilayer EXR (linear)")
    p.add_argument("--png", required=True, help="the combined pass, 8-bit sRGB RGBA")
    p.add_argument("--ambient", choices=("world", "emission"), default="world")
    return p.parse_args(argv)


def fail(message: str):
    print(f"cycles_render: error: {message}", file=sys.stderr)
    sys.exit(1)


def cpu_seconds() -> float:
    u = resource.getrusage(resource.RUSAGE_SELF)
    return u.ru_utime + u.ru_stime


def import_model(path: str) -> list:
    """Imports the glTF file into an empty scene; returns its mesh objects. The file's own
    cameras and lights are removed, as bench/render_scene.cpp does."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_scene.gltf(filepath=path)
    if "FINISHED" not in result:
        fail(f"{path}: Blender's glTF importer said {sorted(result)}")
    for obj in list(bpy.context.scene.objects):
        if obj.type in ("CAMERA", "LIGHT"):
            bpy.data.objects.remove(obj, do_unlink=True)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if not meshes:
        fail(f"{path}: no mesh after import")
    return meshes


def gltf_bounds(meshes: list) -> tuple[Vector, Vector]:
    """The model's bounds in glTF axes, as sceneBounds computes them: each mesh's local box, its
    8 corners through the object's world matrix."""
    lo = Vector((math.inf,) * 3)
    hi = Vector((-math.inf,) * 3)
    for obj in meshes:
        to_gltf = BLENDER_TO_GLTF @ obj.matrix_world
        for corner in obj.bound_box:
            p = to_gltf @ Vector(corner)
            lo = Vector(map(min, lo, p))
            hi = Vector(map(max, hi, p))
    return lo, hi


def triangle_count(meshes: list) -> int:
    n = 0
    for obj in meshes:
        obj.data.calc_loop_triangles()
        n += len(obj.data.loop_triangles)
    return n


def look_along(position: Vector, forward: Vector, up: Vector) -> Matrix:
    """slabfarm's lookAlong (core/base math.h): a frame whose -Z is `forward`, +Y towards `up`."""
    z = -forward.normalized()
    x = up.cross(z).normalized()
    y = z.cross(x)
    m = Matrix.Identity(4)
    for i in range(3):
        m[i][0], m[i][1], m[i][2], m[i][3] = x[i], y[i], z[i], position[i]
    return m


def add_camera(scene, centre: Vector, radius: float, aspect: float) -> dict:
    """addDefaultsWhereMissing's camera: 40° vertical field of view, the bounding sphere fitted
    to the narrower angle with 10 % margin, seen along (0.35, -0.3, -1); no far plane."""
    yfov = math.radians(40.0)
    half_v = yfov / 2
    half_h = math.atan(math.tan(half_v) * aspect)
    dist = 1.1 * radius / math.sin(min(half_v, half_h))
    view = Vector((0.35, -0.3, -1.0)).normalized()
    position = centre - view * dist
    data = bpy.data.cameras.new("bench camera")
    data.sensor_fit = "VERTICAL"
    data.angle_y = yfov
    data.clip_start = max(dist - radius * 1.5, dist * 1e-3)
    data.clip_end = dist * 1e6  # ours has none; Blender needs a finite one
    cam = bpy.data.objects.new("bench camera", data)
    cam.matrix_world = GLTF_TO_BLENDER @ look_along(position, view, Vector((0, 1, 0)))
    scene.collection.objects.link(cam)
    scene.camera = cam
    return {"position_gltf": list(position), "distance": dist, "yfov_deg": 40.0}


def add_point_light(scene, centre: Vector, radius: float) -> float:
    """One point light above, left and in front, irradiance 1 at the model's centre.

    Ours has intensity d^2 cd and shades a Lambert surface as rho * I * cos / d^2 (no 1/pi,
    docs/shading.md); Cycles gives rho / pi * P / (4 pi) * cos / d^2 for a power of P watts. The
    same picture needs P = 4 pi^2 * I."""
    offset = Vector((-0.5, 2.5, 1.0)) * radius
    intensity = offset.dot(offset)
    data = bpy.data.lights.new("bench point light", type="POINT")
    data.energy = 4 * math.pi ** 2 * intensity
    data.shadow_soft_size = 0.0  # a point, as ours: hard shadows
    light = bpy.data.objects.new("bench point light", data)
    light.location = (GLTF_TO_BLENDER @ (centre + offset).to_4d()).to_3d()
    scene.collection.objects.link(light)
    return data.energy


def add_ground(scene, centre: Vector, lo: Vector, radius: float):
    """A matte grey plane 20 radii square touching the model's lowest point (ours: diffuse
    0.55, 0.55, 0.5 and a faint Phong specular 0.02; here a pure diffuse)."""
    h = 10 * radius
    y = lo.y
    corners_gltf = [Vector((centre.x + sx * h, y, centre.z + sz * h)) for sx, sz in
                    ((-1, 1), (1, 1), (1, -1), (-1, -1))]  # counter-clockwise seen from above
    verts = [tuple((GLTF_TO_BLENDER @ c.to_4d()).to_3d()) for c in corners_gltf]
    mesh = bpy.data.meshes.new("bench ground")
    mesh.from_pydata(verts, [], [(0, 1, 2, 3)])
    mesh.update()
    material = bpy.data.materials.new("bench ground")
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    diffuse = nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (0.55, 0.55, 0.5, 1.0)
    out = nodes.new("ShaderNodeOutputMaterial")
    material.node_tree.links.new(diffuse.outputs["BSDF"], out.inputs["Surface"])
    mesh.materials.append(material)
    ground = bpy.data.objects.new("bench ground", mesh)
    scene.collection.objects.link(ground)


def add_ambient(scene, level: float, how: str):
    """Ambient 0.1, our term material ambient (= diffuse) times 0.1, unoccluded. "world": a
    uniform world of radiance 0.1, which Cycles samples as a light, so it is occluded (one more
    shadow ray per sample) and an unoccluded Lambert surface shows rho * 0.1, as ours. "emission":
    a black world and every surface emits its base colour times 0.1 (Cycles' Emit pass), which
    is exactly our term and costs no ray. The film is transparent, as our background is."""
    world = bpy.data.worlds.new("bench ambient")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    bg.inputs["Strength"].default_value = level if how == "world" else 0.0
    scene.world = world
    if how == "emission":
        for material in bpy.data.materials:
            if material.use_nodes:
                add_ambient_emission(material, level)


def add_ambient_emission(material, level: float):
    """Surface = the material's shader + emission of its base colour (the same texture if it
    has one) at strength `level`."""
    tree = material.node_tree
    output = next((n for n in tree.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output), None)
    if output is None or not output.inputs["Surface"].links:
        return
    shader_socket = output.inputs["Surface"].links[0].from_socket
    shader = shader_socket.node
    colour = shader.inputs.get("Base Color") or shader.inputs.get("Color")
    emission = tree.nodes.new("ShaderNodeEmission")
    emission.inputs["Strength"].default_value = level
    if colour is not None and colour.links:
        tree.links.new(colour.links[0].from_socket, emission.inputs["Color"])
    elif colour is not None:
        emission.inputs["Color"].default_value = colour.default_value
    add = tree.nodes.new("ShaderNodeAddShader")
    tree.links.new(shader_socket, add.inputs[0])
    tree.links.new(emission.outputs["Emission"], add.inputs[1])
    tree.links.new(add.outputs["Shader"], output.inputs["Surface"])


def configure_cycles(scene, args: argparse.Namespace):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = args.samples
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.seed = 0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    # Direct light only: our frame casts primary and shadow rays only (the engine reflects
    # nothing); transparency up to our pass limit of 4.
    c.max_bounces = 0
    c.diffuse_bounces = c.glossy_bounces = c.transmission_bounces = c.volume_bounces = 0
    c.transparent_max_bounces = 4
    c.caustics_reflective = c.caustics_refractive = False
    scene.render.threads_mode = "FIXED"
    scene.render.threads = args.threads
    scene.render.resolution_x = args.width
    scene.render.resolution_y = args.height
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = True
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0


# Our standard layers and the Cycles pass closest to each (docs/benchmarks.md "bench/peer").
PASSES = {
    "use_pass_combined": "Shade Color (RGB), Coverage (alpha)",
    "use_pass_diffuse_color": "Diffuse",
    "use_pass_diffuse_direct": "Lights (also holds the world's light, our Ambient)",
    "use_pass_glossy_direct": "Specular (times GlossCol)",
    "use_pass_glossy_color": "Specular's colour",
    "use_pass_transmission_direct": "Refraction, Transparency",
    "use_pass_transmission_color": "Refraction, Transparency (colour)",
    "use_pass_emit": "Luminance",
    "use_pass_ambient_occlusion": "Ambient (Cycles' AO factor; ours is unoccluded)",
    "use_pass_object_index": "Group ID (model 1, ground 0)",
    "use_pass_uv": "UV",
    "use_pass_vector": "Motion Blur",
}
CYCLES_PASSES = {"use_pass_volume_direct": "Fog"}


def enable_passes(view_layer):
    for name in PASSES:
        setattr(view_layer, name, True)
    for name in CYCLES_PASSES:
        setattr(view_layer.cycles, name, True)


def save(scene, path: str, file_format: str, depth: str, codec: str | None = None):
    s = scene.render.image_settings
    s.file_format = file_format
    s.color_mode = "RGBA"
    s.color_depth = depth
    if codec:
        s.exr_codec = codec
    bpy.data.images["Render Result"].save_render(filepath=path, scene=scene)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    args = parse_args(argv)
    t0 = time.perf_counter()
    meshes = import_model(args.model)
    import_seconds = time.perf_counter() - t0
    lo, hi = gltf_bounds(meshes)
    centre = (lo + hi) * 0.5
    radius = max((hi - lo).length * 0.5, 1e-3)
    for obj in meshes:
        obj.pass_index = MODEL_PASS_INDEX

    scene = bpy.context.scene
    camera = add_camera(scene, centre, radius, args.width / args.height)
    power = add_point_light(scene, centre, radius)
    add_ground(scene, centre, lo, radius)
    add_ambient(scene, 0.1, args.ambient)
    configure_cycles(scene, args)
    enable_passes(scene.view_layers[0])

    # What Blender itself reports while rendering: the last stats line ("... Time:00:01.23 ...").
    stats: list[str] = []
    bpy.app.handlers.render_stats.append(lambda s: stats.append(str(s)))

    cpu0 = cpu_seconds()
    t0 = time.perf_counter()
    result = bpy.ops.render.render()
    render_seconds = time.perf_counter() - t0
    render_cpu = cpu_seconds() - cpu0
    if "FINISHED" not in result:
        fail(f"render ended {sorted(result)}")

    save(scene, args.exr, "OPEN_EXR_MULTILAYER", "32", "ZIP")
    save(scene, args.png, "PNG", "8")

    import _cycles  # Blender's Cycles module: whether it traces with Embree, as ours does
    print("cycles_render: " + json.dumps({
        "render_seconds": render_seconds,
        "render_cpu_seconds": render_cpu,
        "import_seconds": import_seconds,
        "blender_stats": stats[-1] if stats else "",
        "blender_version": bpy.app.version_string,
        "embree": bool(getattr(_cycles, "with_embree", False)),
        "mesh_objects": len(meshes),
        "triangles": triangle_count(meshes),
        "bounds_gltf": [list(lo), list(hi)],
        "camera": camera,
        "light_power_w": power,
        "ambient": args.ambient,
        "passes": sorted(list(PASSES) + list(CYCLES_PASSES)),
    }), flush=True)


if __name__ == "__main__":
    try:
        main()
    except SystemExit:
        raise
    except Exception as e:  # noqa: BLE001  (Blender would print a traceback and exit 0)
        fail(f"{type(e).__name__}: {e}")
