"""The Python client's copies of C++ facts stay in sync (docs/python-client.md, "Tests"):

- python/src/slabfarm/v1/farm_pb2.py is protoc's output for proto/slabfarm/v1/farm.proto: the
  FileDescriptorProto it embeds equals the one protoc makes from proto/ now. The serialized
  descriptors are compared, not the generated text, so protoc's cosmetic changes between
  versions do not matter; only a changed .proto does (protoc's descriptor set also carries each
  field's json_name, which its Python output leaves out: those are dropped before comparing). Neither protobuf nor the package is
  imported: the bytes literal is read with `ast`, protoc's descriptor set with a varint reader.
- render_setting_types.py's TOML types are the "TOML type" column of the binary's settings
  table (`slabfarm render --settings-table`).

Needs protoc (protobuf-compiler, installed by scripts/setup) and SLABFARM_BIN.
"""

from __future__ import annotations

import ast
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PROTO = ROOT / "proto"
GENERATED = ROOT / "python" / "src" / "slabfarm" / "v1" / "farm_pb2.py"
TYPES = ROOT / "python" / "src" / "slabfarm" / "render_setting_types.py"
REGENERATE = "protoc -I proto --python_out=python/src proto/slabfarm/v1/farm.proto"


def varint(data: bytes, at: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        b = data[at]
        at += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, at


def files_of_descriptor_set(data: bytes) -> list[bytes]:
    """The serialized FileDescriptorProtos of a FileDescriptorSet (field 1, length-delimited)."""
    files, at = [], 0
    while at < len(data):
        tag, at = varint(data, at)
        assert tag == (1 << 3) | 2, f"unexpected tag {tag} in protoc's descriptor set"
        size, at = varint(data, at)
        files.append(data[at:at + size])
        at += size
    return files


def fields(data: bytes) -> list[tuple[int, int, bytes]]:
    """A message's fields as (number, wire type, the field's bytes after its tag)."""
    out, at = [], 0
    while at < len(data):
        start = at
        tag, at = varint(data, at)
        number, wire = tag >> 3, tag & 7
        if wire == 0:
            _, at = varint(data, at)
        elif wire == 1:
            at += 8
        elif wire == 2:
            size, at = varint(data, at)
            at += size
        elif wire == 5:
            at += 4
        else:
            raise AssertionError(f"wire type {wire} in a descriptor")
        out.append((number, wire, data[start:at]))
    return out


def payload(field_bytes: bytes) -> bytes:
    _, at = varint(field_bytes, 0)
    size, at = varint(field_bytes, at)
    return field_bytes[at:at + size]


def length_delimited(number: int, body: bytes) -> bytes:
    out, value = bytearray(), len(body)
    tag = (number << 3) | 2
    for v in (tag, value):
        while True:
            out.append((v & 0x7F) | (0x80 if v > 0x7F else 0))
            v >>= 7
            if not v:
                break
    return bytes(out) + body


# The messages of descriptor.proto that hold fields and the numbers of their sub-messages:
# FileDescriptorProto.message_type (4) and extension (7); DescriptorProto.field (2), nested_type
# (3), extension (6). FieldDescriptorProto.json_name (10) is what protoc's descriptor set adds
# and its Python output leaves out.
def without_json_names(data: bytes, kind: str = "file") -> bytes:
    nested = {"file": {4: "message", 7: "field"}, "message": {2: "field", 3: "message", 6: "field"}, "field": {}}[kind]
    out = b""
    for number, wire, raw in fields(data):
        if kind == "field" and number == 10:
            continue
        if wire == 2 and number in nested:
            out += length_delimited(number, without_json_names(payload(raw), nested[number]))
        else:
            out += raw
    return out


def embedded_descriptor(source: str) -> bytes:
    """The bytes protoc's Python output passes to AddSerializedFile."""
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Call) and getattr(node.func, "attr", "") == "AddSerializedFile":
            return ast.literal_eval(node.args[0])
    pytest.fail(f"{GENERATED}: no AddSerializedFile(...) call: not protoc's Python output")


def test_the_generated_module_is_protocs_output_for_the_proto_files(tmp_path):
    protoc = shutil.which("protoc")
    assert protoc, "protoc not found: scripts/setup installs protobuf-compiler"
    out = tmp_path / "farm.desc"
    subprocess.run([protoc, f"-I{PROTO}", f"--descriptor_set_out={out}", str(PROTO / "slabfarm/v1/farm.proto")],
                   check=True, capture_output=True, timeout=60)
    [expected] = files_of_descriptor_set(out.read_bytes())
    assert embedded_descriptor(GENERATED.read_text()) == without_json_names(expected), \
        f"{GENERATED.relative_to(ROOT)} is not generated from proto/: run `{REGENERATE}` at the top of the repository"


def test_the_descriptor_reader_sees_a_changed_proto(tmp_path):
    # The comparison above can fail: one field more gives other bytes.
    changed = tmp_path / "slabfarm" / "v1" / "farm.proto"
    changed.parent.mkdir(parents=True)
    changed.write_text((PROTO / "slabfarm/v1/farm.proto").read_text().replace(
        "message ListWorkers {}", "message ListWorkers { bool alive_only = 1; }"))
    out = tmp_path / "changed.desc"
    subprocess.run(["protoc", f"-I{tmp_path}", f"--descriptor_set_out={out}", str(changed)],
                   check=True, capture_output=True, timeout=60)
    [other] = files_of_descriptor_set(out.read_bytes())
    assert embedded_descriptor(GENERATED.read_text()) != without_json_names(other)


def settings_table_types(markdown: str) -> dict[str, str]:
    """key -> TOML type from `slabfarm render --settings-table`; a setting's parts
    ("`size` (or `width` + `height`)" with "string; `width`, `height`: integer") included."""
    types = {}
    for line in markdown.splitlines()[2:]:
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip().strip("|"))]
        names = re.findall(r"`([a-z_]+)`", cells[0])
        main_type, _, parts_type = cells[2].partition(";")
        types[names[0]] = main_type.strip()
        for part in names[1:]:
            types[part] = parts_type.split(":")[1].strip()
    return types


def test_the_settings_types_are_the_binarys_table():
    binary = os.environ.get("SLABFARM_BIN")
    assert binary, "SLABFARM_BIN is not set"
    table = subprocess.run([binary, "render", "--settings-table"], check=True, capture_output=True, text=True,
                           timeout=60).stdout
    namespace: dict = {}
    exec(compile(TYPES.read_text(), str(TYPES), "exec"), namespace)  # no package import: no pyzmq needed
    assert namespace["RENDER_SETTING_TYPES"] == settings_table_types(table)
