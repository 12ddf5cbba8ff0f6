"""SceneManifest: a scene as the client submits it (docs/bundles.md), made as farm/src/
bundle_manifest.cpp's makeSceneManifest makes it, byte for byte, so the master finds the blobs
the CLI uploaded and the other way round:

- entries: the scene file first, then the files it references that exist (scene_references.py;
  a missing one is a warning and left out), by their names' bytes; names relative to the
  deepest folder holding them all (so "../textures/wood.png" keeps working);
- the manifest's bytes (integers little-endian): "SFMANIFT" u32 1 u32 count, then per entry
  u32 nameBytes, name, u64 size, 32 bytes SHA-256 of the file;
- the archive an older worker fetches, named without being built: "SFBUNDLE" u32 1 u32 count,
  then per entry u32 nameBytes, name, u64 size, the bytes; its SHA-256 and size.

`scene_manifest(path)` reads each file once; `read_blob(manifest, i)` reads entry i again for
the upload and checks it against its entry. A scene given as bytes (`demo_manifest`: the
built-in demo's stand-in file) needs no file. Errors are FarmError, one line naming the file.
Plain values; pure functions of the files; thread-safe.
"""

from __future__ import annotations

import hashlib
import os
import posixpath
import struct
from dataclasses import dataclass, field
from typing import Optional

from .errors import FarmError
from .scene_references import DEMO_FIRST_LINE, quoted_name, scene_references

MAX_ENTRIES = 4096
MAX_BYTES = 4 << 30
MAX_NAME_BYTES = 1024
MAX_COMPONENT_BYTES = 255


@dataclass
class ManifestFile:
    name: str
    size: int
    sha256: bytes
    path: Optional[str] = None     # where it was read; None: `data` holds it
    data: Optional[bytes] = None


@dataclass
class SceneManifest:
    files: list[ManifestFile]
    bytes: bytes          # the manifest's encoding
    sha256: bytes         # of `bytes`
    archive_sha256: bytes
    archive_size: int
    warnings: list[str] = field(default_factory=list)

    @property
    def scene_name(self) -> str:
        return self.files[0].name


def check_relative_name(name: str) -> None:
    """relative_name.h's checkRelativeName: a plain relative name, or FarmError."""
    raw = os.fsencode(name)

    def bad(why: str) -> FarmError:
        return FarmError(f"name {quoted_name(name)}: {why}")

    if not raw:
        raise bad("empty")
    if len(raw) > MAX_NAME_BYTES:
        raise bad(f"longer than {MAX_NAME_BYTES} bytes")
    if raw.startswith(b"/"):
        raise bad("absolute")
    if any(c < 0x20 or c == 0x7F for c in raw):
        raise bad("a control character")
    if b"\\" in raw:
        raise bad("a '\\'")
    for part in raw.split(b"/"):
        if not part:
            raise bad("an empty component")
        if part in (b".", b".."):
            raise bad(f"a '{part.decode()}' component")
        if len(part) > MAX_COMPONENT_BYTES:
            raise bad(f"a component longer than {MAX_COMPONENT_BYTES} bytes")


def _common_folder(a: str, b: str) -> str:
    out = []
    for x, y in zip(_parts(a), _parts(b)):
        if x != y:
            break
        out.append(x)
    return posixpath.join(*out) if out else ""


def _parts(path: str) -> list[str]:
    return (["/"] if path.startswith("/") else []) + [p for p in path.split("/") if p]


def _entry_header(name: str, size: int) -> bytes:
    raw = os.fsencode(name)
    return struct.pack("<I", len(raw)) + raw + struct.pack("<Q", size)


def _manifest(entries: list[ManifestFile], archive_sha256: bytes, warnings: list[str]) -> SceneManifest:
    encoded = b"SFMANIFT" + struct.pack("<II", 1, len(entries))
    encoded += b"".join(_entry_header(e.name, e.size) + e.sha256 for e in entries)
    archive_size = 16 + sum(len(_entry_header(e.name, e.size)) + e.size for e in entries)
    return SceneManifest(entries, encoded, hashlib.sha256(encoded).digest(), archive_sha256, archive_size, warnings)


def _archive_hash(count: int):
    return hashlib.sha256(b"SFBUNDLE" + struct.pack("<II", 1, count))


def _read(path: str) -> bytes:
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError as e:
        raise FarmError(f"{path}: cannot open: {e.strerror}") from None


def scene_manifest(scene_path: str | os.PathLike) -> SceneManifest:
    scene = posixpath.normpath(os.path.abspath(os.fsdecode(scene_path)))
    if not os.path.isfile(scene):
        raise FarmError(f"{scene}: " + ("not a regular file" if os.path.exists(scene) else "no such file"))
    warnings: list[str] = []
    present: list[str] = []
    for ref in scene_references(scene):
        if not os.path.exists(ref.file):
            warnings.append(f"{posixpath.basename(scene)}: {ref.what}: {ref.file} not found; "
                            "left out of the scene bundle")
        elif not os.path.isfile(ref.file):
            raise FarmError(f"{scene}: {ref.what}: {ref.file} is not a regular file")
        else:
            present.append(ref.file)
    if len(present) + 1 > MAX_ENTRIES:
        raise FarmError(f"{scene}: {len(present) + 1} files, more than a scene bundle's {MAX_ENTRIES}")
    root = posixpath.dirname(scene)
    for f in present:
        root = _common_folder(root, posixpath.dirname(f))

    def name_of(file: str) -> str:
        name = posixpath.relpath(file, root)
        try:
            check_relative_name(name)
        except FarmError as e:
            raise FarmError(f"{file}: cannot go in a scene bundle: {e}") from None
        return name

    named = sorted(((name_of(f), f) for f in present), key=lambda nf: (os.fsencode(nf[0]), os.fsencode(nf[1])))
    named.insert(0, (name_of(scene), scene))
    entries, total = [], 0
    archive = _archive_hash(len(named))
    for name, path in named:  # each file read once, into its blob's hash and the archive's
        data = _read(path)
        total += len(data)
        if total > MAX_BYTES:
            raise FarmError(f"{path}: the scene bundle would exceed {MAX_BYTES} bytes")
        entries.append(ManifestFile(name, len(data), hashlib.sha256(data).digest(), path=path))
        archive.update(_entry_header(name, len(data)) + data)
    return _manifest(entries, archive.digest(), warnings)


def demo_manifest() -> SceneManifest:
    """The built-in demo as the CLI sends it: one file demo.sfdemo holding its first line."""
    data = (DEMO_FIRST_LINE + "\n").encode()
    archive = _archive_hash(1)
    archive.update(_entry_header("demo.sfdemo", len(data)) + data)
    entry = ManifestFile("demo.sfdemo", len(data), hashlib.sha256(data).digest(), data=data)
    return _manifest([entry], archive.digest(), [])


def read_blob(manifest: SceneManifest, index: int) -> bytes:
    """Entry `index`'s bytes, checked against the entry: a file changed since the manifest was
    made fails here rather than at the master."""
    e = manifest.files[index]
    if e.data is not None:
        return e.data
    data = _read(e.path)
    if len(data) != e.size or hashlib.sha256(data).digest() != e.sha256:
        raise FarmError(f"{e.path}: changed while it was submitted; submit again")
    return data
