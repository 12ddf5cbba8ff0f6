"""A small glTF 2.0 writer for the render tests: meshes (planes, boxes, any triangles),
materials (metallic-roughness, BLEND alpha, KHR_materials_transmission / _ior / _volume /
_emissive_strength), cameras, KHR_lights_punctual lights, TRS animation and the scene extras
slabfarm reads for fog, ambient light and the environment (docs/scene-import.md §6).

Files are .gltf with the buffer embedded as a base64 data URI, or .glb (one BIN chunk).
Everything is float32 / uint32 little-endian; accessors carry min/max where the spec asks
(POSITION, animation input). Node indices are the order of node() calls; nodes without a
parent are the scene's roots in that order, so a scene of root nodes only gets
slabfarm's Group ID = glTF node index + 1 (scene.h: objectId = node index + 1 in the
importer's depth-first order, which equals the glTF order for a flat list of roots).

No validation beyond what keeps the file well formed: tests also write odd scenes on purpose.
"""

from __future__ import annotations

import base64
import json
import math
import struct
from pathlib import Path

import numpy as np

FLOAT, UINT32 = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963


# --- rotations ---------------------------------------------------------------------------

def quat_axis_angle(axis, angle_rad: float) -> list[float]:
    """(x, y, z, w) unit quaternion rotating by angle about axis (right hand)."""
    a = np.asarray(axis, np.float64)
    a = a / np.linalg.norm(a)
    s = math.sin(angle_rad / 2)
    return [float(a[0] * s), float(a[1] * s), float(a[2] * s), math.cos(angle_rad / 2)]


def quat_from_matrix(m) -> list[float]:
    """(x, y, z, w) of a 3x3 rotation matrix (columns = the rotated x, y, z axes)."""
    m = np.asarray(m, np.float64)
    t = np.trace(m)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x = 0.25 * s, (m[2, 1] - m[1, 2]) / s
        y, z = (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x = (m[2, 1] - m[1, 2]) / s, 0.25 * s
        y, z = (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x = (m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s
        y, z = 0.25 * s, (m[1, 2] + m[2, 1]) / s
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x = (m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s
        y, z = (m[1, 2] + m[2, 1]) / s, 0.25 * s
    q = np.array([x, y, z, w])
    return [float(v) for v in q / np.linalg.norm(q)]


def look_rotation(forward, up=(0.0, 1.0, 0.0)) -> list[float]:
    """The node rotation that makes a camera or light (which looks down its -Z, +Y up) look
    along `forward` with its up as close to `up` as possible."""
    f = np.asarray(forward, np.float64)
    f = f / np.linalg.norm(f)
    z = -f
    x = np.cross(np.asarray(up, np.float64), z)
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("look_rotation: forward is parallel to up")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return quat_from_matrix(np.column_stack([x, y, z]))


# Straight down (-Y) with image up = world -Z: image x = world +x, image y (down) = world +z.
LOOK_DOWN = look_rotation((0.0, -1.0, 0.0), up=(0.0, 0.0, -1.0))


# --- shapes --------------------------------------------------------------------------------

def quad(corners, uvs=None):
    """Two triangles from 4 corners in counter-clockwise order seen from the front side;
    flat normal = (c1 - c0) x (c2 - c0). Returns (positions, normals, uvs or None, indices)."""
    p = np.asarray(corners, np.float64).reshape(4, 3)
    n = np.cross(p[1] - p[0], p[2] - p[0])
    n /= np.linalg.norm(n)
    uv = None if uvs is None else np.asarray(uvs, np.float64).reshape(4, 2)
    return p, np.tile(n, (4, 1)), uv, np.array([0, 1, 2, 0, 2, 3], np.uint32)


def plane_y(x0: float, x1: float, z0: float, z1: float, y: float = 0.0, up: bool = True):
    """An axis-aligned rectangle at height y facing +Y (up=True) or -Y, with UVs u = (x - x0)
    / (x1 - x0), v = (z - z0) / (z1 - z0)."""
    c = [(x0, y, z0), (x0, y, z1), (x1, y, z1), (x1, y, z0)]   # CCW seen from +Y
    uv = [(0, 0), (0, 1), (1, 1), (1, 0)]
    if not up:
        c, uv = c[::-1], uv[::-1]
    return quad(c, uv)


def box(sx: float, sy: float, sz: float, center=(0.0, 0.0, 0.0)):
    """An axis-aligned box (full sizes), outward flat normals, 4 vertices per face."""
    faces = [  # (normal, u axis, v axis); corners = c + n*h +- u +- v, CCW seen from outside
        ((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
        ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
        ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0)),
    ]
    half = np.array([sx, sy, sz], np.float64) / 2
    pos, nor, uvs, idx = [], [], [], []
    for n, u, v in faces:
        n, u, v = (np.asarray(a, np.float64) for a in (n, u, v))
        c = np.asarray(center, np.float64) + n * half
        du, dv = u * half, v * half
        base = len(pos)
        pos += [c - du - dv, c + du - dv, c + du + dv, c - du + dv]
        nor += [n] * 4
        uvs += [(0, 1), (1, 1), (1, 0), (0, 0)]
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
    return (np.array(pos), np.array(nor), np.array(uvs, np.float64),
            np.array(idx, np.uint32))


def merge(*shapes):
    """One triangle list from several (positions, normals, uvs, indices) shapes."""
    pos, nor, uvs, idx = [], [], [], []
    base = 0
    with_uv = all(s[2] is not None for s in shapes)
    for p, n, uv, i in shapes:
        pos.append(p)
        nor.append(n)
        if with_uv:
            uvs.append(uv)
        idx.append(np.asarray(i, np.uint32) + base)
        base += len(p)
    return (np.concatenate(pos), np.concatenate(nor),
            np.concatenate(uvs) if with_uv else None, np.concatenate(idx))


# --- the document ----------------------------------------------------------------------

class Gltf:
    def __init__(self):
        self.bin = bytearray()
        self.doc: dict = {"asset": {"version": "2.0", "generator": "slabfarm tests/render"},
                          "buffers": [], "bufferViews": [], "accessors": [], "meshes": [],
                          "materials": [], "nodes": [], "cameras": [], "animations": []}
        self.lights: list[dict] = []
        self.used: set[str] = set()
        self.required: set[str] = set()
        self.parent: dict[int, int] = {}
        self.slabfarm_extras: dict = {}

    # buffers and accessors
    def _view(self, data: bytes, target: int | None) -> int:
        while len(self.bin) % 4:
            self.bin.append(0)
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self.bin += data
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values, type_: str, component: int = FLOAT, target: int | None = None,
                 minmax: bool = False) -> int:
        arr = np.asarray(values, np.float32 if component == FLOAT else np.uint32)
        ncomp = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}[type_]
        arr = arr.reshape(-1, ncomp) if ncomp > 1 else arr.reshape(-1)
        acc = {"bufferView": self._view(arr.astype(arr.dtype.newbyteorder("<")).tobytes(),
                                        target),
               "componentType": component, "count": int(arr.shape[0]), "type": type_}
        if minmax:
            a2 = arr.reshape(arr.shape[0], -1)
            acc["min"] = [float(v) for v in a2.min(axis=0)]
            acc["max"] = [float(v) for v in a2.max(axis=0)]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    # materials
    def material(self, name: str = "", base=(0.8, 0.8, 0.8, 1.0), metallic: float = 0.0,
                 roughness: float = 1.0, emissive=None, emissive_strength: float | None = None,
                 alpha_mode: str | None = None, alpha_cutoff: float | None = None,
                 transmission: float | None = None, ior: float | None = None,
                 volume_thickness: float | None = None, double_sided: bool = False,
                 unlit: bool = False) -> int:
        base = list(base) + [1.0] * (4 - len(base))
        m: dict = {"name": name, "pbrMetallicRoughness": {
            "baseColorFactor": [float(v) for v in base], "metallicFactor": float(metallic),
            "roughnessFactor": float(roughness)}}
        ext: dict = {}
        if emissive is not None:
            m["emissiveFactor"] = [float(v) for v in emissive]
        if emissive_strength is not None:
            ext["KHR_materials_emissive_strength"] = {"emissiveStrength":
                                                      float(emissive_strength)}
        if alpha_mode is not None:
            m["alphaMode"] = alpha_mode
        if alpha_cutoff is not None:
            m["alphaCutoff"] = float(alpha_cutoff)
        if transmission is not None:
            ext["KHR_materials_transmission"] = {"transmissionFactor": float(transmission)}
        if ior is not None:
            ext["KHR_materials_ior"] = {"ior": float(ior)}
        if volume_thickness is not None:
            ext["KHR_materials_volume"] = {"thicknessFactor": float(volume_thickness)}
        if unlit:
            ext["KHR_materials_unlit"] = {}
        if double_sided:
            m["doubleSided"] = True
        if ext:
            m["extensions"] = ext
            self.used |= set(ext)
        self.doc["materials"].append(m)
        return len(self.doc["materials"]) - 1

    def emitter(self, name: str, color, strength: float | None = None, **kw) -> int:
        """A material that only emits: black metallic base (no diffuse, ambient, specular or
        reflection whatever lights the scene has), emissive = color."""
        alpha = kw.pop("alpha", 1.0)
        return self.material(name, base=(0, 0, 0, alpha), metallic=1.0, roughness=1.0,
                             emissive=color, emissive_strength=strength, **kw)

    # meshes
    def mesh(self, shape, material: int, name: str = "") -> int:
        pos, nor, uv, idx = shape
        attrs = {"POSITION": self.accessor(pos, "VEC3", target=ARRAY_BUFFER, minmax=True),
                 "NORMAL": self.accessor(nor, "VEC3", target=ARRAY_BUFFER)}
        if uv is not None:
            attrs["TEXCOORD_0"] = self.accessor(uv, "VEC2", target=ARRAY_BUFFER)
        prim = {"attributes": attrs, "material": material, "mode": 4,
                "indices": self.accessor(idx, "SCALAR", UINT32, ELEMENT_ARRAY_BUFFER)}
        self.doc["meshes"].append({"name": name, "primitives": [prim]})
        return len(self.doc["meshes"]) - 1

    # cameras and lights
    def perspective(self, yfov_rad: float, znear: float = 0.01, zfar: float | None = None,
                    aspect: float | None = None, name: str = "") -> int:
        p: dict = {"yfov": float(yfov_rad), "znear": float(znear)}
        if zfar is not None:
            p["zfar"] = float(zfar)
        if aspect is not None:
            p["aspectRatio"] = float(aspect)
        self.doc["cameras"].append({"name": name, "type": "perspective", "perspective": p})
        return len(self.doc["cameras"]) - 1

    def orthographic(self, xmag: float, ymag: float, znear: float = 0.01,
                     zfar: float = 100.0, name: str = "") -> int:
        self.doc["cameras"].append({"name": name, "type": "orthographic", "orthographic": {
            "xmag": float(xmag), "ymag": float(ymag), "znear": float(znear),
            "zfar": float(zfar)}})
        return len(self.doc["cameras"]) - 1

    def light(self, type_: str, intensity: float, color=(1.0, 1.0, 1.0),
              range_: float | None = None, inner: float | None = None,
              outer: float | None = None, name: str = "") -> int:
        li: dict = {"name": name, "type": type_, "color": [float(c) for c in color],
                    "intensity": float(intensity)}
        if range_ is not None:
            li["range"] = float(range_)
        if type_ == "spot":
            li["spot"] = {}
            if inner is not None:
                li["spot"]["innerConeAngle"] = float(inner)
            if outer is not None:
                li["spot"]["outerConeAngle"] = float(outer)
        self.lights.append(li)
        self.used.add("KHR_lights_punctual")
        return len(self.lights) - 1

    # nodes
    def node(self, name: str = "", mesh: int | None = None, camera: int | None = None,
             light: int | None = None, translation=None, rotation=None, scale=None,
             children=()) -> int:
        n: dict = {"name": name}
        if mesh is not None:
            n["mesh"] = mesh
        if camera is not None:
            n["camera"] = camera
        if light is not None:
            n["extensions"] = {"KHR_lights_punctual": {"light": light}}
        for key, v in (("translation", translation), ("rotation", rotation), ("scale", scale)):
            if v is not None:
                n[key] = [float(x) for x in v]
        if children:
            n["children"] = list(children)
        self.doc["nodes"].append(n)
        idx = len(self.doc["nodes"]) - 1
        for c in children:
            self.parent[c] = idx
        return idx

    def animate(self, node: int, path: str, times, values,
                interpolation: str = "LINEAR") -> None:
        """One channel (path 'translation', 'rotation' or 'scale'), times in seconds."""
        type_ = "VEC4" if path == "rotation" else "VEC3"
        inp = self.accessor(times, "SCALAR", minmax=True)
        out = self.accessor(values, type_)
        self.doc["animations"].append({"samplers": [{"input": inp, "output": out,
                                                      "interpolation": interpolation}],
                                       "channels": [{"sampler": 0, "target": {
                                           "node": node, "path": path}}]})

    # scene extras (docs/scene-import.md §6)
    def fog(self, mode: str, color, density: float | None = None, near: float | None = None,
            far: float | None = None) -> None:
        f: dict = {"mode": mode, "color": [float(c) for c in color]}
        for k, v in (("density", density), ("near", near), ("far", far)):
            if v is not None:
                f[k] = float(v)
        self.slabfarm_extras["fog"] = f

    def ambient(self, color) -> None:
        self.slabfarm_extras["ambient"] = [float(c) for c in color]

    def environment(self, color, intensity: float = 1.0) -> None:
        self.slabfarm_extras["environment"] = {"color": [float(c) for c in color],
                                               "intensity": float(intensity)}

    # output
    def to_json(self, buffer_uri: str | None) -> dict:
        d = json.loads(json.dumps(self.doc))
        for key in ("cameras", "animations", "materials", "meshes", "accessors",
                    "bufferViews"):
            if not d[key]:
                del d[key]
        buf: dict = {"byteLength": len(self.bin)}
        if buffer_uri is not None:
            buf["uri"] = buffer_uri
        d["buffers"] = [buf] if self.bin else []
        if not d["buffers"]:
            del d["buffers"]
        if self.lights:
            d["extensions"] = {"KHR_lights_punctual": {"lights": self.lights}}
        if self.used:
            d["extensionsUsed"] = sorted(self.used)
        if self.required:
            d["extensionsRequired"] = sorted(self.required)
        roots = [i for i in range(len(self.doc["nodes"])) if i not in self.parent]
        scene: dict = {"nodes": roots}
        if self.slabfarm_extras:
            scene["extras"] = {"slabfarm": self.slabfarm_extras}
        d["scenes"] = [scene]
        d["scene"] = 0
        return d

    def write(self, path) -> Path:
        """.gltf with an embedded data-URI buffer, or .glb by the file extension."""
        path = Path(path)
        if path.suffix.lower() == ".glb":
            return self._write_glb(path)
        uri = "data:application/octet-stream;base64," + base64.b64encode(self.bin).decode()
        path.write_text(json.dumps(self.to_json(uri), indent=1))
        return path

    def _write_glb(self, path: Path) -> Path:
        js = json.dumps(self.to_json(None)).encode()
        js += b" " * (-len(js) % 4)
        bin_ = bytes(self.bin) + b"\0" * (-len(self.bin) % 4)
        chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
        if bin_:
            chunks += struct.pack("<II", len(bin_), 0x004E4942) + bin_
        path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks)
        return path
