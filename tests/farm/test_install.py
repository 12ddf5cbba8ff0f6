"""`cmake --install BUILD --prefix P` (docs/packaging.md "Install"): P/bin/slabfarm and nothing
else in bin (no test binaries, no benches), the four bundled shaders in P/lib/slabfarm/shaders
where the binary finds them from any folder, P/include/ei/EILayers.h, the docs, and systemd
units whose ExecStart runs P/bin/slabfarm (and that `systemd-analyze verify` accepts)."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from build_tree import SOURCE, build_dir
from installed_tree import check_renders_the_demo_from_anywhere, unit_exec_start
from conftest import ok


@pytest.fixture(scope="module")
def prefix(slabfarm_bin, tmp_path_factory):
    p = tmp_path_factory.mktemp("install") / "prefix"
    ok(subprocess.run(["cmake", "--install", str(build_dir(slabfarm_bin)), "--prefix", str(p)],
                      capture_output=True, text=True, timeout=120))
    return p


def test_the_prefix_holds_the_binary_shaders_header_docs_and_units(prefix):
    assert sorted(p.name for p in (prefix / "bin").iterdir()) == ["slabfarm"]
    assert (prefix / "include/ei/EILayers.h").read_bytes() == \
        (SOURCE / "core/shaderhost/include/ei/EILayers.h").read_bytes()
    docs = prefix / "share/doc/slabfarm"
    for name in ("README.md", "architecture.md", "packaging.md", "deploy.md", "deploy/master.conf", "deploy/worker.conf"):
        assert (docs / name).is_file(), name
    units = prefix / "lib/systemd/system"
    assert sorted(p.name for p in units.iterdir()) == ["slabfarm-master.service", "slabfarm-worker.service"]
    assert unit_exec_start(units / "slabfarm-master.service").startswith(f"{prefix}/bin/slabfarm master ")
    assert unit_exec_start(units / "slabfarm-worker.service").startswith(f"{prefix}/bin/slabfarm worker ")
    assert "@" not in (units / "slabfarm-master.service").read_text()


def test_the_installed_units_pass_systemd_analyze_verify(prefix):
    tool = shutil.which("systemd-analyze")
    if tool is None:
        pytest.fail("systemd-analyze not found: install Debian's systemd package (scripts/setup lists it)",
                    pytrace=False)
    units = sorted((prefix / "lib/systemd/system").iterdir())
    proc = subprocess.run([tool, "verify", "--man=no", *map(str, units)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout == "" and proc.stderr == "", proc.stdout + proc.stderr


def test_the_installed_binary_renders_the_demo_from_any_folder(prefix, slabfarm_bin, tmp_path):
    check_renders_the_demo_from_anywhere(prefix / "bin/slabfarm", slabfarm_bin,
                                         prefix / "lib/slabfarm/shaders", tmp_path)
