"""Scene references: the files a scene needs besides itself, found as farm/src/
scene_references.cpp finds them with core's importers, so that the Python client's bundle holds
the same files as the CLI's (docs/python-client.md, "Bundling"):

- glTF (.gltf, or any file starting with the `glTF` magic: a .glb's first chunk): every
  external buffer and image URI (percent-decoded; data: URIs carry no file);
- OBJ: each `mtllib` line (the rest of the line is one name, relative to the OBJ's folder;
  Assimp's fallback `<name>.mtl` beside the OBJ also goes along when it exists), and the
  textures the importer keeps from those libraries (map_Kd: diffuse, map_Ke / map_emissive:
  luminance; a path that does not exist is tried by its bare name beside the OBJ, as core does);
- the demo stand-in (.sfdemo): nothing.

Other formats (FBX, Collada, ...) need Assimp's own readers to name their textures, which this
package does not have: they are refused by name ("use `slabfarm submit`").
A reference written as an absolute path is an error, as in the CLI: a worker would read that
path on its own machine. Pure functions of the files; thread-safe.
"""

from __future__ import annotations

import json
import os
import posixpath
import re
import struct
from dataclasses import dataclass, field

from .errors import FarmError

DEMO_EXTENSION = ".sfdemo"
DEMO_FIRST_LINE = "slabfarm built-in demo scene"
GLB_JSON_CHUNK = 0x4E4F534A


@dataclass
class SceneReference:
    file: str  # absolute, lexically normal (os.fsdecode form); may not exist
    what: str  # for messages: "image 0 uri 'tex/wood.png'", "mtllib 'a.mtl'"


@dataclass
class _Collector:
    scene: str
    found: list[SceneReference] = field(default_factory=list)
    seen: set[str] = field(default_factory=set)

    @property
    def dir(self) -> str:
        return posixpath.dirname(self.scene)

    def add(self, file: str, what: str) -> None:
        normal = posixpath.normpath(file)
        if normal == self.scene or normal in self.seen:
            return
        self.seen.add(normal)
        self.found.append(SceneReference(normal, what))

    def add_relative(self, reference: str, what: str) -> None:
        if reference.startswith("/"):
            raise FarmError(f"{self.scene}: {what} {quoted_name(reference)}: an absolute path; a farm scene must "
                            "refer to its files relatively (copy the file beside the scene)")
        self.add(posixpath.join(self.dir, reference), f"{what} {quoted_name(reference)}")


def quoted_name(name: str) -> str:
    """The name in quotes with control characters as '?' (relative_name.h's quotedName)."""
    shown = "".join("?" if ord(c) < 0x20 or ord(c) == 0x7F else c for c in name[:200])
    return "'" + shown + ("..." if len(name) > 200 else "") + "'"


def percent_decode(uri: str) -> str:
    """%XX sequences as bytes (the rest kept), as core's glTF importer decodes URIs."""
    raw = os.fsencode(uri)
    out = bytearray()
    i = 0
    while i < len(raw):
        if raw[i] == 0x25 and i + 2 < len(raw):
            try:
                out.append(int(raw[i + 1:i + 3].decode("ascii"), 16))
                i += 3
                continue
            except ValueError:
                pass
        out.append(raw[i])
        i += 1
    return os.fsdecode(bytes(out))


def _gltf_json(scene: str, data: bytes) -> bytes:
    if data[:4] == b"glTF":
        if len(data) < 20:
            return b""
        length, kind = struct.unpack_from("<II", data, 12)
        if kind != GLB_JSON_CHUNK or length > len(data) - 20:
            return b""
        return data[20:20 + length]
    return data if posixpath.splitext(scene)[1].lower() == ".gltf" else b""


def _gltf_uris(c: _Collector, text: bytes) -> None:
    try:
        doc = json.loads(text.decode("utf-8"))
    except (ValueError, UnicodeDecodeError):
        return  # not JSON: the master's and workers' loader says why
    if not isinstance(doc, dict):
        return
    for key, label in (("buffers", "buffer"), ("images", "image")):
        items = doc.get(key)
        # glTF 2.0 lists them in arrays, glTF 1.0 in objects (iterated by key, as nlohmann does).
        if isinstance(items, dict):
            items = [items[k] for k in sorted(items)]
        if not isinstance(items, list):
            continue
        for index, item in enumerate(items):
            if not isinstance(item, dict) or not isinstance(item.get("uri"), str):
                continue
            uri = item["uri"]
            if not uri or uri.startswith("data:"):
                continue
            c.add_relative(percent_decode(uri), f"{label} {index} uri")


def _mtllib_names(text: str) -> list[str]:
    names = []
    for line in text.split("\n"):
        line = line.lstrip(" \t")
        if len(line) < 7 or not line.startswith("mtllib") or line[6] not in " \t":
            continue
        name = line[7:].strip(" \t").rstrip()
        if name:
            names.append(name.replace("\\", "/"))
    return names


# Assimp 5.2's MTL texture options and how many tokens each takes with its values.
_TEXTURE_OPTION_TOKENS = {"-blendu": 2, "-blendv": 2, "-boost": 2, "-texres": 2, "-clamp": 2, "-bm": 2,
                          "-imfchan": 2, "-type": 2, "-cc": 2, "-mm": 3, "-o": 4, "-s": 4, "-t": 4}
_KEPT_TEXTURES = {"map_kd": "diffuse", "map_ke": "emissive", "map_emissive": "emissive"}


def _mtl_textures(text: str) -> list[str]:
    """The texture names of each material's diffuse and emissive maps (the last given wins, as
    in Assimp's reader), in the order the materials come."""
    found: list[dict[str, str]] = [{}]
    for line in text.split("\n"):
        line = line.strip()
        tokens = [(m.start(), m.group()) for m in re.finditer(r"\S+", line)]
        if not tokens:
            continue
        keyword = tokens[0][1].lower()
        if keyword == "newmtl":
            found.append({})
        elif keyword in _KEPT_TEXTURES:
            i = 1
            while i < len(tokens) and tokens[i][1].lower() in _TEXTURE_OPTION_TOKENS:
                i += _TEXTURE_OPTION_TOKENS[tokens[i][1].lower()]
            if i < len(tokens):
                found[-1][_KEPT_TEXTURES[keyword]] = line[tokens[i][0]:]  # the rest: one name
    return [name for material in found for name in material.values()]


def _obj_references(c: _Collector, text: str) -> None:
    libraries = []
    obj_name = posixpath.basename(c.scene)
    fallback = posixpath.join(c.dir, obj_name[:-3] + "mtl")
    for name in _mtllib_names(text):
        # Assimp prefixes the OBJ's folder even to an absolute name: such a line ends in the
        # fallback, like Assimp.
        path = posixpath.join(c.dir, name) if not name.startswith("/") else ""
        if path:
            c.add(path, f"mtllib {quoted_name(name)}")
        libraries.append(path if path and os.path.isfile(path) else fallback)
    if os.path.isfile(fallback):
        c.add(fallback, f"mtllib fallback {quoted_name(posixpath.basename(fallback))}")
    textures: list[str] = []
    for library in dict.fromkeys(libraries):
        if os.path.isfile(library):
            with open(library, "rb") as f:
                textures += _mtl_textures(f.read().decode("utf-8", "surrogateescape"))
    for index, written in enumerate(dict.fromkeys(textures)):
        p = written.replace("\\", "/")
        path = p if p.startswith("/") else posixpath.join(c.dir, p)
        if not os.path.exists(path):
            beside = posixpath.join(c.dir, posixpath.basename(p))
            if os.path.exists(beside):
                path = beside
        if p.startswith("/") and posixpath.normpath(p) == posixpath.normpath(path):
            raise FarmError(f"{c.scene}: texture {quoted_name(written)}: an absolute path; a farm scene must "
                            "refer to its files relatively (copy the file beside the scene)")
        c.add(path, f"texture {index} {quoted_name(written)}")


def scene_references(scene: str) -> list[SceneReference]:
    """`scene` absolute and lexically normal, an existing regular file."""
    with open(scene, "rb") as f:
        data = f.read()
    c = _Collector(scene)
    extension = posixpath.splitext(scene)[1].lower()
    gltf = _gltf_json(scene, data)
    if gltf:
        _gltf_uris(c, gltf)
    elif extension == ".obj":
        _obj_references(c, data.decode("utf-8", "surrogateescape"))
    elif extension == DEMO_EXTENSION:
        if data.split(b"\n", 1)[0] != DEMO_FIRST_LINE.encode():
            raise FarmError(f'{scene}: a .sfdemo file starts with "{DEMO_FIRST_LINE}"')
    elif data[:4] != b"glTF" and extension not in (".gltf", ".glb"):
        raise FarmError(f"{scene}: the Python client bundles glTF, GLB and OBJ scenes; for a "
                        f"{extension or 'extensionless'} scene use `slabfarm submit` (its textures are "
                        "named by Assimp's readers)")
    return c.found
