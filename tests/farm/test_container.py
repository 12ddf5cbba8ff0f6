"""deploy/container/ (docs/deploy.md "The image"). Docker is not available here, so the
Dockerfile is checked as text — its two Debian 12 stages, the build stage making the .deb with
cpack, the runtime stage installing it with apt, the entry point — and the entry point script
is run outside a container: `sh -n`, its dry run's command lines for master and worker from
the environment, its one-line refusals, and a real keyed master and worker started through it
(SLABFARM_BIN pointing at the build's binary) that find each other."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from build_tree import SOURCE
from conftest import Daemon, ok, run

CONTAINER = SOURCE / "deploy/container"
ENTRYPOINT = CONTAINER / "entrypoint.sh"


def stages() -> list[dict]:
    """The Dockerfile's stages: FROM image, name, and their instructions (continuations joined)."""
    text = re.sub(r"\\\n", " ", (CONTAINER / "Dockerfile").read_text())
    out: list[dict] = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        word, _, rest = line.partition(" ")
        if word.upper() == "FROM":
            m = re.fullmatch(r"(\S+)(?: AS (\S+))?", rest.strip(), re.I)
            assert m, line
            out.append({"from": m.group(1), "name": m.group(2), "steps": []})
        else:
            assert out, f"{line}: before the first FROM"
            out[-1]["steps"].append((word.upper(), " ".join(rest.split())))
    return out


def steps(stage: dict, word: str) -> list[str]:
    return [rest for w, rest in stage["steps"] if w == word]


def test_the_dockerfile_builds_the_deb_and_installs_it_in_a_debian_12_runtime():
    build, runtime = stages()
    assert build["from"] == "debian:bookworm" and build["name"] == "build"
    assert runtime["from"] in ("debian:bookworm", "debian:bookworm-slim")
    (script,) = steps(build, "RUN")
    order = [script.index(s) for s in ("scripts/setup --package", "cmake -S . -B build", "cmake --build build",
                                       "cpack -G DEB")]
    assert order == sorted(order), script
    assert "-DSLABFARM_GIT_COMMIT=${SLABFARM_GIT_COMMIT}" in script
    copies = steps(runtime, "COPY")
    assert "--from=build /slabfarm.deb /tmp/slabfarm.deb" in copies
    assert any("apt-get install" in r and "/tmp/slabfarm.deb" in r for r in steps(runtime, "RUN"))
    assert steps(runtime, "ENTRYPOINT") == ['["/usr/local/bin/slabfarm-entrypoint"]']
    assert "deploy/container/entrypoint.sh /usr/local/bin/slabfarm-entrypoint" in copies
    assert steps(runtime, "USER") == ["slabfarm"]
    # Every COPY from the context names a file that exists.
    for src in (c.split()[0] for c in copies if not c.startswith("--from")):
        assert (SOURCE / src).exists(), src
    ignored = (CONTAINER / "Dockerfile.dockerignore").read_text().split()
    assert ".git" in ignored and "build*/" in ignored


def test_the_entrypoint_is_valid_sh():
    for shell in ("sh", "dash", "bash"):
        if path := shutil.which(shell):
            proc = subprocess.run([path, "-n", str(ENTRYPOINT)], capture_output=True, text=True, timeout=30)
            assert proc.returncode == 0, f"{shell} -n: {proc.stderr}"
    assert os.access(ENTRYPOINT, os.X_OK)


def entry(env: dict[str, str], *args, dry: bool = True) -> subprocess.CompletedProcess:
    full = {"PATH": os.environ["PATH"], **env}
    if dry:
        full["SLABFARM_DRY_RUN"] = "1"
    return subprocess.run([str(ENTRYPOINT), *args], capture_output=True, text=True, timeout=60, env=full)


def dry(env: dict[str, str], *args) -> list[str]:
    proc = entry(env, *args)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    return proc.stdout.splitlines()


def test_master_and_worker_command_lines_come_from_the_environment(tmp_path):
    for name in ("master.key", "authorized", "token", "worker.key", "master.pub"):
        (tmp_path / name).write_text("x\n")
    assert dry({}, "master") == ["/usr/bin/slabfarm", "master", "--bind", "tcp://0.0.0.0:7450",
                                 "--spool", "/var/lib/slabfarm/spool"]
    master = dry({"SLABFARM_BIND": "tcp://0.0.0.0:9000", "SLABFARM_SPOOL": "/spool",
                  "SLABFARM_OUTPUT_ROOT": "/out/a:/out/b", "SLABFARM_KEY": str(tmp_path / "master.key"),
                  "SLABFARM_AUTHORIZED": str(tmp_path / "authorized"), "SLABFARM_HTTP": "0.0.0.0:9450",
                  "SLABFARM_HTTP_TOKEN": str(tmp_path / "token"), "SLABFARM_MASTER_ARGS": "--slab-rows 32",
                  "SLABFARM_BIN": "/opt/sf/bin/slabfarm"}, "master", "--probe-scale", "a b")
    assert master == ["/opt/sf/bin/slabfarm", "master", "--bind", "tcp://0.0.0.0:9000", "--spool", "/spool",
                      "--output-root", "/out/a", "--output-root", "/out/b",
                      "--key", str(tmp_path / "master.key"), "--authorized", str(tmp_path / "authorized"),
                      "--http", "0.0.0.0:9450", "--http-token", str(tmp_path / "token"),
                      "--slab-rows", "32", "--probe-scale", "a b"]
    assert dry({"SLABFARM_INSECURE": "1"}, "master")[-1] == "--insecure"
    worker = dry({"SLABFARM_MASTER": "tcp://farm-master:7450", "SLABFARM_KEY": str(tmp_path / "worker.key"),
                  "SLABFARM_MASTER_KEY": str(tmp_path / "master.pub"), "SLABFARM_WORKER_ID": "pod-7",
                  "SLABFARM_THREADS": "8", "SLABFARM_WORKER_ARGS": "--cache-size 512 --slab-memory *"}, "worker")
    assert worker == ["/usr/bin/slabfarm", "worker", "--master", "tcp://farm-master:7450",
                      "--cache", "/var/cache/slabfarm/bundles",
                      "--key", str(tmp_path / "worker.key"), "--master-key", str(tmp_path / "master.pub"),
                      "--id", "pod-7", "--threads", "8", "--cache-size", "512", "--slab-memory", "*"]
    assert dry({}, "status", "--json") == ["/usr/bin/slabfarm", "status", "--json"]


def test_bad_environments_are_one_line_each(tmp_path):
    (tmp_path / "master.key").write_text("x\n")
    cases = [
        ({}, ["worker"], "SLABFARM_MASTER is not set"),
        ({"SLABFARM_KEY": str(tmp_path / "master.key")}, ["master"], "SLABFARM_KEY is set but SLABFARM_AUTHORIZED is not"),
        ({"SLABFARM_KEY": str(tmp_path / "master.key"), "SLABFARM_AUTHORIZED": str(tmp_path / "nope")}, ["master"],
         f"SLABFARM_AUTHORIZED={tmp_path / 'nope'}: no such readable file"),
        ({"SLABFARM_MASTER": "tcp://m:1", "SLABFARM_MASTER_KEY": "/x"}, ["worker"],
         "SLABFARM_MASTER_KEY is set but SLABFARM_KEY is not"),
        ({}, [], "a role is required"),
    ]
    for env, args, message in cases:
        proc = entry(env, *args)
        assert proc.returncode == 2 and proc.stdout == "", (args, proc.stdout)
        lines = proc.stderr.splitlines()
        assert len(lines) == 1 and lines[0].startswith("slabfarm-entrypoint: error: ") and message in lines[0], proc.stderr


def test_a_keyed_master_and_worker_started_through_the_entrypoint_meet(slabfarm_bin, tmp_path):
    for name in ("master", "w1"):
        ok(run(slabfarm_bin, "keygen", tmp_path / name))
    worker_pub = (tmp_path / "w1.pub").read_text().split()[-1]
    (tmp_path / "authorized").write_text(f"worker {worker_pub} w1\n")
    base = {k: v for k, v in os.environ.items() if not k.startswith("SLABFARM_")}
    base["SLABFARM_BIN"] = os.path.abspath(slabfarm_bin)
    master = Daemon(str(ENTRYPOINT), "master", env={
        **base, "SLABFARM_BIND": "tcp://127.0.0.1:0", "SLABFARM_SPOOL": str(tmp_path / "spool"),
        "SLABFARM_OUTPUT_ROOT": str(tmp_path), "SLABFARM_KEY": str(tmp_path / "master.key"),
        "SLABFARM_AUTHORIZED": str(tmp_path / "authorized")})
    try:
        endpoint = master.first_stdout_line()
        assert endpoint.startswith("tcp://127.0.0.1:"), master.log()
        worker = Daemon(str(ENTRYPOINT), "worker", env={
            **base, "SLABFARM_MASTER": endpoint, "SLABFARM_KEY": str(tmp_path / "w1.key"),
            "SLABFARM_MASTER_KEY": str(tmp_path / "master.pub"), "SLABFARM_WORKER_ID": "c1",
            "SLABFARM_THREADS": "1", "SLABFARM_CACHE": str(tmp_path / "cache")})
        try:
            master.wait_for(lambda l: "worker c1 joined" in l, what="c1 joining through its key")
        finally:
            assert worker.stop() == 0, worker.log()  # exec: the SIGTERM reaches slabfarm itself
    finally:
        assert master.stop() == 0, master.log()
    version = entry({"SLABFARM_BIN": os.path.abspath(slabfarm_bin)}, "--version", dry=False)
    assert version.returncode == 0 and version.stdout.startswith("version: "), version.stderr
