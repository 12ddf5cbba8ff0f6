"""Two hosts for real (docs/keys.md): two network namespaces joined by a veth pair, the master
in one binding its veth address 10.213.0.1 with keys, a worker and a client in the other
(10.213.0.2) reaching it over that link. Skips, saying why, where `ip netns` is not permitted;
the namespaces (and with them the veth pair) are removed even when the test fails.
Traffic stays inside the two namespaces this test makes.
"""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest

from conftest import Daemon, job_file, ok, rich_scene, run

MASTER_IP, CLIENT_IP = "10.213.0.1", "10.213.0.2"


def ip(*args, check=True):
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=20, check=check)


@pytest.fixture
def two_hosts():
    if shutil.which("ip") is None:
        pytest.skip("no `ip` command (iproute2)")
    tag = str(os.getpid() % 100000)
    m, c = f"sfkeys-m{tag}", f"sfkeys-c{tag}"
    made = []
    try:
        for ns in (m, c):
            r = ip("netns", "add", ns, check=False)
            if r.returncode != 0:
                pytest.skip(f"ip netns add is not permitted here: {r.stderr.strip()}")
            made.append(ns)
        ip("link", "add", f"sfm{tag}", "netns", m, "type", "veth", "peer", "name", f"sfc{tag}", "netns", c)
        for ns, dev, addr in ((m, f"sfm{tag}", MASTER_IP), (c, f"sfc{tag}", CLIENT_IP)):
            ip("-n", ns, "addr", "add", f"{addr}/24", "dev", dev)
            ip("-n", ns, "link", "set", dev, "up")
            ip("-n", ns, "link", "set", "lo", "up")
        yield m, c
    finally:
        for ns in made:
            ip("netns", "del", ns, check=False)  # takes its end of the veth pair, and so both


def test_a_keyed_master_serves_a_worker_and_a_client_on_another_host(slabfarm_bin, tmp_path, two_hosts):
    m, c = two_hosts
    for name in ("master", "w1", "alice"):
        ok(run(slabfarm_bin, "keygen", tmp_path / name))
    pub = {n: [l for l in (tmp_path / f"{n}.pub").read_text().splitlines() if not l.startswith("#")][0]
           for n in ("w1", "alice")}
    (tmp_path / "authorized").write_text(f"worker {pub['w1']} w1\nclient {pub['alice']} alice\n")
    endpoint = f"tcp://{MASTER_IP}:7450"
    in_m = ["ip", "netns", "exec", m, slabfarm_bin]
    in_c = ["ip", "netns", "exec", c, slabfarm_bin]
    # Keyless on the veth address: refused.
    plain = subprocess.run(in_m + ["master", "--bind", endpoint, "--spool", str(tmp_path / "plain")],
                           capture_output=True, text=True, timeout=20)
    assert plain.returncode == 1 and "refusing to bind" in plain.stderr, plain.stderr
    daemons = []
    try:
        master = Daemon(*in_m, "master", "--bind", endpoint, "--spool", tmp_path / "spool",
                        "--key", tmp_path / "master.key", "--authorized", tmp_path / "authorized",
                        "--output-root", tmp_path)
        daemons.append(master)
        assert master.first_stdout_line() == endpoint
        keys = lambda who: ["--key", str(tmp_path / f"{who}.key"), "--master-key", str(tmp_path / "master.pub")]
        daemons.append(Daemon(*in_c, "worker", "--master", endpoint, "--id", "w1", "--threads", "1",
                              "--cache", tmp_path / "cache", *keys("w1")))
        master.wait_for(lambda l: "worker w1 joined" in l, what="w1 joining over the veth pair")
        job = job_file(tmp_path, "job.toml", rich_scene(tmp_path), str(tmp_path / "out.psd"), size="32x18", slab_rows=6)
        done = subprocess.run(in_c + ["submit", str(job), "--wait", "--master", endpoint, *keys("alice")],
                              capture_output=True, text=True, timeout=60)
        assert done.returncode == 0, done.stderr
        assert done.stdout.splitlines() == ["j1", str(tmp_path / "out.psd")]
        assert (tmp_path / "out.psd").stat().st_size > 0
        # The worker's key cannot submit from there either.
        refused = subprocess.run(in_c + ["status", "--master", endpoint, *keys("w1")],
                                 capture_output=True, text=True, timeout=20)
        assert refused.returncode == 1 and "a worker key may not list or watch jobs" in refused.stderr
    finally:
        for d in reversed(daemons):
            d.stop()
