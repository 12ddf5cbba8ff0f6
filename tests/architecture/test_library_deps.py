"""The library graph is what the build and the docs say it is (docs/architecture.md).

Every library of ours (core/<lib>, farm, proto, master, worker, client, cli) has a CMakeLists.txt
whose header comment carries one line `# May use: a, b, c.` (or `nothing of ours`). These tests
hold, for each library:
  - the "May use:" line names exactly the project libraries its CMake target links directly
    (slabfarm_library's USES, or the slabfarm_* names of target_link_libraries);
  - every `#include "..."` in its files resolves to its own headers or to a library on that line,
    and every library on that line is included somewhere (no stale arrows);
  - the rules that keep the layers apart: core never reaches the network (proto, farm, master,
    worker, client, cli), proto uses nothing of ours, master and worker never use each other, and
    the client uses neither;
  - the table in docs/architecture.md lists the same "may use" sets (a changed arrow needs the
    docs changed in the same commit).
A library's headers are found by file name under its folder (include/slabfarm/X.h as
"slabfarm/X.h", src/X.h as "X.h"); basenames are unique across the tree, which a test holds too.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CORE = ["base", "psd", "scene", "layers", "settings", "shaderhost", "render", "job"]
OTHERS = ["proto", "farm", "master", "worker", "client", "cli"]
NETWORK = {"proto", "farm", "master", "worker", "client", "cli"}


def folder(lib: str) -> Path:
    return ROOT / "core" / lib if lib in CORE else ROOT / lib


def cmake_text(lib: str) -> str:
    return (folder(lib) / "CMakeLists.txt").read_text()


def declared(lib: str) -> set[str]:
    """The names on the CMakeLists header's `# May use:` line."""
    m = re.search(r"^# May use: (.*)$", cmake_text(lib), re.M)
    assert m, f"{lib}/CMakeLists.txt has no '# May use:' line in its header comment"
    text = m.group(1).strip().rstrip(".")
    if text == "nothing of ours":
        return set()
    return {name.strip() for name in text.split(",")}


def linked(lib: str) -> set[str]:
    """The project libraries the target links directly, as CMake is told."""
    text = re.sub(r"#.*", "", cmake_text(lib))
    out: set[str] = set()
    for call in re.finditer(r"slabfarm_library\(\s*\w+(.*?)\)", text, re.S):
        tokens = call.group(1).split()
        if "USES" in tokens:
            for token in tokens[tokens.index("USES") + 1:]:
                if token in ("PUBLIC_LIBS", "PRIVATE_LIBS"):
                    break
                out.add(token)
    for call in re.finditer(r"target_link_libraries\((\w+)(.*?)\)", text, re.S):
        if call.group(1) not in (f"slabfarm_{lib}", "slabfarm" if lib == "cli" else ""):
            continue
        out |= {n[len("slabfarm_"):] for n in re.findall(r"\bslabfarm_\w+", call.group(2))}
    out.discard(lib)
    out -= {"proto_messages", "warnings"}
    return out


def sources(lib: str) -> list[Path]:
    return sorted(p for p in folder(lib).rglob("*")
                  if p.suffix in (".h", ".cpp", ".c") and "generated" not in p.parts)


def header_owners() -> dict[str, str]:
    owners: dict[str, str] = {}
    for lib in CORE + OTHERS:
        for p in sources(lib):
            if p.suffix != ".h":
                continue
            rel = p.relative_to(folder(lib))
            key = "/".join(rel.parts[1:]) if rel.parts[0] == "include" else p.name
            owners[key] = lib
    return owners


def used(lib: str, owners: dict[str, str]) -> dict[str, list[str]]:
    """Project library -> the files of `lib` that include one of its headers."""
    out: dict[str, list[str]] = {}
    for p in sources(lib):
        for name in re.findall(r'^\s*#\s*include\s+"([^"]+)"', p.read_text(), re.M):
            owner = owners.get(name)
            if owner is None and name.startswith("slabfarm/v1/"):
                owner = "proto"  # the generated messages
            if owner and owner != lib:
                out.setdefault(owner, []).append(f"{p.relative_to(ROOT)} includes {name}")
    return out


ALL = CORE + OTHERS


def test_header_basenames_are_unique():
    seen: dict[str, Path] = {}
    for lib in ALL:
        for p in sources(lib):
            if p.suffix == ".h" and "include" not in p.relative_to(folder(lib)).parts[:1]:
                assert p.name not in seen, f"{p} and {seen[p.name]} share a file name"
                seen[p.name] = p


@pytest.mark.parametrize("lib", ALL)
def test_may_use_line_matches_cmake(lib):
    assert declared(lib) == linked(lib), (
        f"{lib}: '# May use:' says {sorted(declared(lib))}, CMake links {sorted(linked(lib))}")


@pytest.mark.parametrize("lib", ALL)
def test_includes_stay_within_may_use(lib):
    allowed = declared(lib)
    uses = used(lib, header_owners())
    stray = {o: files for o, files in uses.items() if o not in allowed}
    assert not stray, f"{lib} uses libraries its CMakeLists does not name: " + "; ".join(
        f"{o}: {files[0]}" for o, files in sorted(stray.items()))
    # And no stale arrow: every library named is really used.
    unused = allowed - set(uses)
    assert not unused, f"{lib} names {sorted(unused)} but includes none of their headers"


def test_layering_rules():
    for lib in CORE:
        assert not declared(lib) & NETWORK, f"core library {lib} reaches the farm: {declared(lib)}"
        for p in sources(lib):
            assert not re.search(r'#\s*include\s*[<"](zmq|google/protobuf)', p.read_text()), \
                f"{p} includes ZeroMQ or protobuf"
    assert declared("proto") == set()
    assert "worker" not in declared("master") and "master" not in declared("worker")
    assert not declared("client") & {"worker", "master", "render", "job"}, declared("client")
    # Dependencies point one way: the core order is a topological order.
    for i, lib in enumerate(CORE):
        later = set(CORE[i:])
        assert not declared(lib) & later, f"{lib} uses {declared(lib) & later}, which come after it"


def test_architecture_doc_lists_the_same_graph():
    doc = (ROOT / "docs" / "architecture.md").read_text()
    rows = {}
    for m in re.finditer(r"^\| `(\w+)` \| `slabfarm(?:_\w+)?` \|[^|]*\| ([^|]*) \|$", doc, re.M):
        rows[m.group(1)] = {n.strip().strip("`") for n in m.group(2).split(",")
                            if n.strip() not in ("", "—")}
    assert set(rows) == set(ALL), f"docs/architecture.md's table lists {sorted(rows)}"
    for lib in ALL:
        assert rows[lib] == declared(lib), (
            f"docs/architecture.md: {lib} may use {sorted(rows[lib])}, CMake says {sorted(declared(lib))}")
