"""The build folder and source tree the farm suite's binary came from, for the tests of the
build's own products (test_version.py, test_install.py, test_package.py): SLABFARM_BUILD_DIR,
else SLABFARM_BIN's grandparent when it holds a CMakeCache.txt (build/bin/slabfarm)."""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

import pytest

SOURCE = Path(__file__).resolve().parents[2]


def build_dir(slabfarm_bin: str) -> Path:
    given = os.environ.get("SLABFARM_BUILD_DIR")
    folder = Path(given) if given else Path(slabfarm_bin).resolve().parents[1]
    if not (folder / "CMakeCache.txt").is_file():
        pytest.fail(f"{folder}: no CMakeCache.txt; set SLABFARM_BUILD_DIR to the build folder of SLABFARM_BIN",
                    pytrace=False)
    return folder


def cache_value(build: Path, name: str) -> str:
    m = re.search(rf"^{name}:\w+=(.*)$", (build / "CMakeCache.txt").read_text(), re.M)
    assert m, f"{name} not in {build}/CMakeCache.txt"
    return m.group(1)


def project_version() -> str:
    m = re.search(r"^project\(slabfarm VERSION (\S+)", (SOURCE / "CMakeLists.txt").read_text(), re.M)
    assert m, "CMakeLists.txt: no project(slabfarm VERSION ...)"
    return m.group(1)


def git_head() -> str | None:
    """HEAD's full hash when the source tree is a git checkout of its own, else None."""
    try:
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=SOURCE, capture_output=True,
                             text=True, timeout=30)
        if top.returncode != 0 or Path(top.stdout.strip()).resolve() != SOURCE:
            return None
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=SOURCE, capture_output=True, text=True,
                              timeout=30, check=True)
        return head.stdout.strip()
    except (FileNotFoundError, subprocess.CalledProcessError):
        return None


def commit_hash(described: str) -> str:
    """The hash in `git describe --always --dirty`'s answer: "ea26b33", "ea26b33-dirty" or
    "v0.1.0-3-gea26b33[-dirty]"."""
    described = described.removesuffix("-dirty")
    m = re.fullmatch(r".*-\d+-g([0-9a-f]+)", described)
    return m.group(1) if m else described
