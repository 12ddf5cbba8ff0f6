"""Checks shared by test_install.py (a `cmake --install` prefix) and test_package.py (the .deb
unpacked into a scratch root): the installed binary renders the demo from a folder of its own,
byte for byte what the build tree's binary renders, with the shaders installed beside it."""

from __future__ import annotations

import subprocess
from pathlib import Path

from conftest import env_without_shader_path, ok

DEMO = ["render", "--demo", "--size", "48x27", "--shader", "glow"]
SHADERS = ["depth.so", "glow.so", "idfile.so", "standard.so"]


def check_renders_the_demo_from_anywhere(installed_bin: Path, build_bin: str, shader_dir: Path, tmp: Path):
    """`installed_bin render --demo` in an empty folder, with no shader path in the environment:
    the PSD equals the build binary's, `inspect --verify` reads it, and an unknown shader's
    error shows that the search ends in `shader_dir` (the installed folder, not the build's)."""
    elsewhere = tmp / "elsewhere"
    elsewhere.mkdir()
    env = env_without_shader_path()

    def run_in(folder: Path, binary, *args):
        return subprocess.run([str(binary), *map(str, args)], cwd=folder, capture_output=True, text=True,
                              timeout=120, env=env)

    ok(run_in(elsewhere, installed_bin, *DEMO, "-o", "x.psd"))
    ok(run_in(tmp, build_bin, *DEMO, "-o", tmp / "reference.psd"))
    assert (elsewhere / "x.psd").read_bytes() == (tmp / "reference.psd").read_bytes(), \
        "the installed binary's demo differs from the build tree's"
    proc = ok(run_in(elsewhere, installed_bin, "inspect", "--verify", "x.psd"))
    assert proc.stderr == "", proc.stderr
    missing = run_in(elsewhere, installed_bin, *DEMO, "--shader", "nosuch", "-o", "y.psd")
    assert missing.returncode != 0
    assert f"nosuch.so not found in {shader_dir} (" in missing.stderr, missing.stderr
    assert sorted(p.name for p in shader_dir.iterdir()) == SHADERS


def unit_exec_start(unit: Path) -> str:
    lines = [l for l in unit.read_text().splitlines() if l.startswith("ExecStart=")]
    assert len(lines) == 1, unit
    return lines[0].removeprefix("ExecStart=")
