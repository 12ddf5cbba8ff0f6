#!/usr/bin/env python3
"""make_file_seeds.py PSDGEN OUT_DIR: the seed inputs made from files, one folder per fuzz
target (docs/fuzzing.md); fuzz_seeds.cpp writes the ones our encoders make.

- psd/: small PSD/PSB files written by psdgen (tests/tools/psdgen.cpp, our writer): 8/16/32-bit,
  RLE and raw, PSB, layers in the layer-info section or in Lr16/Lr32, a group.
- scene_gltf/: glTF files of assimp-testmodels (Debian) with their .bin buffers embedded as
  data: URIs (the fuzz target's scratch folder holds no other file; images stay external, so
  they are missing-texture warnings), and one as .glb.
- scene_obj/, scene_assimp/: assimp-testmodels' smallest OBJ, PLY, STL, OFF files (scene_assimp's
  inputs start with the byte that picks the extension: fuzz_scene_assimp.cpp's kFormats).
Run by hand; the output is what tests/fuzz/corpus/ holds.
"""
import base64
import json
import pathlib
import shutil
import struct
import subprocess
import sys
import tempfile

MODELS = pathlib.Path("/usr/share/assimp/models")
ASSIMP_FORMATS = ["ply", "stl", "off", "dae", "3ds", "fbx", "x", "ase"]  # fuzz_scene_assimp.cpp


def psd_seeds(psdgen, out):
    layer = {"name": "Diffuse", "rect": [1, 1, 7, 4], "constant": [0.5, 0.25, 1.0, 1.0]}
    specs = {
        "rgb8-rle.psd": {"depth": 8},
        "rgb8-raw.psd": {"depth": 8, "rle": False},
        "rgb16.psd": {"depth": 16},
        "rgb32.psd": {"depth": 32},
        "rgb8.psb": {"depth": 8, "format": "psb"},
        "rgb16-in-section.psd": {"depth": 16, "layout": "in-section"},
        "group.psd": {"depth": 8, "layers": [{"group": True, "name": "G", "children": [layer],
                                              "blend": "pass"}]},
    }
    with tempfile.TemporaryDirectory() as tmp:
        for name, extra in specs.items():
            spec = {"width": 8, "height": 5, "composite": {"constant": [0.1, 0.2, 0.3, 1.0]},
                    "layers": [layer, dict(layer, name="Glow", blend="scrn", opacity=128)]}
            spec.update(extra)
            path = pathlib.Path(tmp) / "spec.json"
            path.write_text(json.dumps(spec))
            subprocess.run([psdgen, str(path), str(out / "psd" / name)], check=True)


def embedded_gltf(path):
    doc = json.loads(path.read_text())
    for buf in doc.get("buffers", []):
        uri = buf.get("uri", "")
        if uri and not uri.startswith("data:"):
            data = (path.parent / uri).read_bytes()
            buf["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    return doc


def glb(doc, path):
    """The same glTF as a .glb: the first buffer's bytes in the BIN chunk."""
    doc = json.loads(json.dumps(doc))
    data = b""
    if doc.get("buffers"):
        data = base64.b64decode(doc["buffers"][0].pop("uri").split(",", 1)[1])
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    data += b"\0" * (-len(data) % 4)
    chunks = struct.pack("<I4s", len(js), b"JSON") + js + struct.pack("<I4s", len(data), b"BIN\0") + data
    path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks)


def scene_seeds(out):
    gltf = out / "scene_gltf"
    gltf.mkdir(parents=True, exist_ok=True)
    generator = MODELS / "glTF2/glTF-Asset-Generator"
    picks = [generator / "Mesh_PrimitiveMode/Mesh_PrimitiveMode_06.gltf",
             generator / "Mesh_PrimitiveMode/Mesh_PrimitiveMode_13.gltf",
             MODELS / "glTF2/BoxTexcoords-glTF/boxTexcoords.gltf",
             MODELS / "glTF2/IndexOutOfRange/IndexOutOfRange.gltf",
             MODELS / "glTF2/cameras/Cameras.gltf",
             MODELS / "glTF2/simple_skin/simple_skin.gltf",
             MODELS / "glTF2/textureTransform/TextureTransformTest.gltf",
             MODELS / "glTF2/RecursiveNodes/RecursiveNodes.gltf"]
    for src in picks:
        if src.exists():
            (gltf / src.name).write_text(json.dumps(embedded_gltf(src), separators=(",", ":")))
    glb(embedded_gltf(picks[2]), gltf / "boxTexcoords.glb")

    obj = out / "scene_obj"
    obj.mkdir(parents=True, exist_ok=True)
    for name in ["box.obj", "cube_usemtl.obj", "cube_with_vertexcolors.obj", "number_formats.obj",
                 "testmixed.obj", "multiple_spaces.obj"]:
        shutil.copy(MODELS / "OBJ" / name, obj / name)

    other = out / "scene_assimp"
    other.mkdir(parents=True, exist_ok=True)
    for src in [MODELS / "PLY/cube.ply", MODELS / "PLY/cube_binary.ply", MODELS / "STL/triangle.stl",
                MODELS / "STL/triangle_with_two_solids.stl", MODELS / "OFF/Cube.off"]:
        fmt = ASSIMP_FORMATS.index(src.suffix[1:].lower())
        (other / src.name).write_bytes(bytes([fmt]) + src.read_bytes())


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: make_file_seeds.py PSDGEN OUT_DIR")
    out = pathlib.Path(sys.argv[2])
    (out / "psd").mkdir(parents=True, exist_ok=True)
    psd_seeds(sys.argv[1], out)
    scene_seeds(out)


if __name__ == "__main__":
    main()
