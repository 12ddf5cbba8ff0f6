"""`slabfarm --version` and `--version --json` (docs/packaging.md "Version"): the version of
CMakeLists.txt's project(), the checkout's git commit, the build type of the build folder, the
Embree ISA, libzmq's and protobuf's versions; and a worker's version and commit as `slabfarm
workers` shows them (the hello's fields, through the master's registry)."""

from __future__ import annotations

import json
import re
import subprocess

from build_tree import SOURCE, build_dir, cache_value, commit_hash, git_head, project_version
from conftest import ok, run

FIELDS = ["version", "commit", "build_type", "embree_isa", "libzmq", "protobuf"]
ISAS = {"sse2", "sse4.2", "avx", "avx2", "avx512"}


def version_lines(slabfarm_bin: str) -> dict[str, str]:
    proc = ok(run(slabfarm_bin, "--version"))
    assert proc.stderr == "", proc.stderr
    pairs = [line.split(": ", 1) for line in proc.stdout.splitlines()]
    assert all(len(p) == 2 for p in pairs), proc.stdout
    assert [name for name, _ in pairs] == FIELDS, proc.stdout
    return dict(pairs)


def test_version_prints_one_name_value_line_each(slabfarm_bin):
    v = version_lines(slabfarm_bin)
    assert v["version"] == project_version()
    assert v["build_type"] == cache_value(build_dir(slabfarm_bin), "CMAKE_BUILD_TYPE")
    assert v["embree_isa"] in ISAS, v
    assert re.fullmatch(r"4\.\d+\.\d+", v["libzmq"]), v
    assert re.fullmatch(r"3\.\d+\.\d+", v["protobuf"]), v
    assert re.fullmatch(r"[A-Za-z0-9._+-]+", v["commit"]), v


def test_the_commit_is_the_checkouts(slabfarm_bin):
    head = git_head()
    commit = version_lines(slabfarm_bin)["commit"]
    if head is None:
        assert commit == "unknown", commit
        return
    short = commit_hash(commit)
    assert len(short) >= 7 and head.startswith(short), f"--version says {commit}, git rev-parse HEAD is {head}"


def test_version_json_has_the_same_fields(slabfarm_bin):
    proc = ok(run(slabfarm_bin, "--version", "--json"))
    data = json.loads(proc.stdout)
    assert list(data) == FIELDS
    assert data == version_lines(slabfarm_bin)


def test_without_version_a_subcommand_is_still_required(slabfarm_bin):
    proc = run(slabfarm_bin)
    assert proc.returncode == 2 and "A subcommand is required" in proc.stderr, proc.stderr
    proc = run(slabfarm_bin, "--json")
    assert proc.returncode == 2 and "--json requires --version" in proc.stderr, proc.stderr


def test_workers_show_each_workers_version_and_commit(farm):
    farm.start_master()
    farm.start_worker("w1")
    mine = version_lines(farm.bin)
    workers = json.loads(ok(farm.client("workers", "--json")).stdout)["workers"]
    assert [w["id"] for w in workers] == ["w1"], workers
    w = workers[0]
    assert w["version"] == mine["version"] and w["commit"] == mine["commit"], w
    assert w["build_id"] == f"slabfarm {mine['version']} ({mine['commit']})", w
    table = ok(farm.client("workers")).stdout.splitlines()
    assert table[0].split()[-1] == "VERSION", table
    assert table[1].endswith(f"{mine['version']} ({mine['commit']})"), table


def commit_script(tmp_path, source, commit: str | None = None) -> tuple[int, str]:
    """cmake -P cmake/SlabfarmGitCommit.cmake for `source`: its exit code, and the commit the
    generated file returns (or its error)."""
    out = tmp_path / "git_commit.cpp"
    args = ["cmake", f"-DSOURCE_DIR={source}", f"-DOUTPUT={out}"]
    if commit is not None:
        args.append(f"-DCOMMIT={commit}")
    proc = subprocess.run([*args, "-P", str(SOURCE / "cmake/SlabfarmGitCommit.cmake")], capture_output=True,
                          text=True, timeout=60)
    if proc.returncode != 0:
        return proc.returncode, proc.stderr
    m = re.search(r'return "([^"]*)";', out.read_text())
    assert m, out.read_text()
    return 0, m.group(1)


def test_the_commit_step_outside_a_checkout_says_unknown(tmp_path):
    """A tarball (no git), a folder inside someone else's repository, a packager's commit, and
    a packager's commit that would break the generated C++."""
    tarball = tmp_path / "tarball"
    tarball.mkdir()
    assert commit_script(tmp_path, tarball) == (0, "unknown")
    outer = tmp_path / "outer"
    (outer / "slabfarm").mkdir(parents=True)
    subprocess.run(["git", "init", "-q", str(outer)], check=True, timeout=30)
    assert commit_script(tmp_path, outer / "slabfarm") == (0, "unknown")
    assert commit_script(tmp_path, tarball, "v0.1.0-3-gabc1234") == (0, "v0.1.0-3-gabc1234")
    rc, err = commit_script(tmp_path, tarball, 'x";evil();"')
    assert rc != 0 and "SLABFARM_GIT_COMMIT" in err, err
