"""`cpack -G DEB` of the build (docs/packaging.md "Debian package"), into the test's own folder
(cpack -B) so the build folder gets no package files: `dpkg-deb -c` lists usr/bin/slabfarm, the
shaders, the header, the docs and the units under usr/lib/systemd/system; `dpkg-deb -I` shows
Depends computed by dpkg-shlibdeps (libembree, libzmq, libprotobuf, ...) and the postinst;
`dpkg -x` into a scratch root gives a binary that prints its version and renders the demo
with the package's shaders. dpkg-dev is scripts/setup --test's (--package's)."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from build_tree import build_dir
from installed_tree import SHADERS, check_renders_the_demo_from_anywhere, unit_exec_start
from conftest import ok
from test_version import version_lines


@pytest.fixture(scope="module")
def deb(slabfarm_bin, tmp_path_factory) -> Path:
    for tool in ("cpack", "dpkg-deb", "dpkg-shlibdeps"):
        if shutil.which(tool) is None:
            pytest.fail(f"{tool} not found: scripts/setup --package installs dpkg-dev", pytrace=False)
    out = tmp_path_factory.mktemp("deb")
    build = build_dir(slabfarm_bin)
    ok(subprocess.run(["cpack", "-G", "DEB", "--config", str(build / "CPackConfig.cmake"), "-B", str(out)],
                      cwd=out, capture_output=True, text=True, timeout=300))
    debs = list(out.glob("slabfarm_*.deb"))
    assert len(debs) == 1, sorted(p.name for p in out.iterdir())
    return debs[0]


def test_the_deb_lists_the_binary_shaders_header_docs_and_units(deb):
    listing = ok(subprocess.run(["dpkg-deb", "-c", str(deb)], capture_output=True, text=True, timeout=60)).stdout
    files = {line.split()[-1] for line in listing.splitlines() if not line.startswith("d")}
    expected = {"./usr/bin/slabfarm", "./usr/include/ei/EILayers.h", "./usr/share/doc/slabfarm/README.md",
                "./usr/share/doc/slabfarm/packaging.md",
                "./usr/lib/systemd/system/slabfarm-master.service", "./usr/lib/systemd/system/slabfarm-worker.service"}
    expected |= {f"./usr/lib/slabfarm/shaders/{s}" for s in SHADERS}
    assert expected <= files, sorted(expected - files)
    assert not [f for f in files if f.startswith("./usr/bin/") and f != "./usr/bin/slabfarm"], files


def test_the_debs_depends_come_from_shlibdeps(deb):
    info = ok(subprocess.run(["dpkg-deb", "-I", str(deb)], capture_output=True, text=True, timeout=60)).stdout
    m = re.search(r"^ Depends: (.*)$", info, re.M)
    assert m, info
    depends = [d.strip().split()[0] for d in m.group(1).split(",")]
    # Debian 12's names; libembree3-3 is Embree 3's library package.
    for lib in ("libembree3-3", "libzmq5", "libprotobuf32", "libopenimageio2.4", "libc6", "passwd"):
        assert lib in depends, f"{lib} not in Depends: {m.group(1)}"
    assert all(re.search(r"\(>= ", d) for d in m.group(1).split(",")[1:]), "shlibdeps gives versions"
    assert re.search(r"^ Package: slabfarm$", info, re.M) and " postinst" in info, info


def test_the_unpacked_deb_runs(deb, slabfarm_bin, tmp_path):
    root = tmp_path / "root"
    ok(subprocess.run(["dpkg", "-x", str(deb), str(root)], capture_output=True, text=True, timeout=60))
    binary = root / "usr/bin/slabfarm"
    assert version_lines(str(binary)) == version_lines(slabfarm_bin)
    assert unit_exec_start(root / "usr/lib/systemd/system/slabfarm-master.service").startswith("/usr/bin/slabfarm master ")
    check_renders_the_demo_from_anywhere(binary, slabfarm_bin, root / "usr/lib/slabfarm/shaders", tmp_path)
