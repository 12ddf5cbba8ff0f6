"""CURVE keys, roles and job ownership through the real binary (docs/keys.md): keygen's files,
a keyed master on loopback with its --authorized list, workers and clients with their keys.
Each test states one rule of the issue's "Done when": an unknown key gets no session (the
client says so), roles both ways, a job touched only by its owner or an admin (also after a
restart), a keyless master refused on the network, SIGHUP re-reading the list.
"""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess

import pytest

from conftest import TIMEOUT, Daemon, env_without_shader_path, job_file, ok, rich_scene, run

# A job that waits: no worker in most tests, equal slabs so no cost probe runs.
QUEUED = dict(size="32x18", slab_rows=6, subpixels=1)


def keygen(slabfarm_bin, path):
    ok(run(slabfarm_bin, "keygen", path))
    pub = (path.parent / (path.name + ".pub")).read_text().splitlines()
    return [l for l in pub if l and not l.startswith("#")][0]


class KeyedFarm:
    """A keyed master on loopback; keys in tmp: master, worker w1, clients alice and bob,
    admin root, and eve whose key is listed nowhere."""

    def __init__(self, slabfarm_bin, tmp):
        self.bin, self.tmp = slabfarm_bin, tmp
        self.pub = {n: keygen(slabfarm_bin, tmp / n) for n in ("master", "w1", "alice", "bob", "root", "eve")}
        self.authorized = tmp / "authorized"
        self.write_authorized()
        self.master: Daemon | None = None
        self.workers: list[Daemon] = []

    def write_authorized(self, extra: str = ""):
        p = self.pub
        self.authorized.write_text(
            f"# the farm's keys\nworker {p['w1']} w1\nclient {p['alice']} alice\n"
            f"client {p['bob']} bob   # a second user\nadmin {p['root']} root\n{extra}")

    def start_master(self, bind="tcp://127.0.0.1:0"):
        self.master = Daemon(self.bin, "master", "--bind", bind, "--spool", self.tmp / "spool",
                             "--key", self.tmp / "master.key", "--authorized", self.authorized,
                             "--output-root", self.tmp)
        self.endpoint = self.master.first_stdout_line()
        return self.master

    def start_worker(self, key="w1", wid="w1"):
        w = Daemon(self.bin, "worker", "--master", self.endpoint, "--id", wid, "--threads", 1,
                   "--cache", self.tmp / f"cache-{wid}", "--key", self.tmp / f"{key}.key",
                   "--master-key", self.tmp / "master.pub")
        self.workers.append(w)
        return w

    def client(self, key, *args, timeout=TIMEOUT):
        return run(self.bin, *args, "--master", self.endpoint, "--key", self.tmp / f"{key}.key",
                   "--master-key", self.tmp / "master.pub", timeout=timeout)

    def stop(self):
        for w in self.workers:
            w.stop()
        if self.master:
            self.master.stop()


@pytest.fixture
def keyed(slabfarm_bin, tmp_path):
    f = KeyedFarm(slabfarm_bin, tmp_path)
    yield f
    f.stop()


def test_keygen_writes_a_public_file_and_a_private_secret(slabfarm_bin, tmp_path):
    out = ok(run(slabfarm_bin, "keygen", tmp_path / "alice", "--comment", "alice's laptop"))
    assert out.stdout.splitlines() == [f"{tmp_path}/alice.pub", f"{tmp_path}/alice.key"]
    key, pub = tmp_path / "alice.key", tmp_path / "alice.pub"
    assert stat.S_IMODE(key.stat().st_mode) == 0o600
    lines = [l for l in pub.read_text().splitlines() if not l.startswith("#")]
    assert len(lines) == 1 and len(lines[0]) == 40, pub.read_text()
    assert "# alice's laptop" in pub.read_text()
    secret = dict(l.split(" ", 1) for l in key.read_text().splitlines() if not l.startswith("#"))
    assert secret["public"] == lines[0] and len(secret["secret"]) == 40 and secret["secret"] != lines[0]
    again = run(slabfarm_bin, "keygen", tmp_path / "alice")
    assert again.returncode == 1 and "exists: keygen never replaces a key" in again.stderr
    assert secret["public"] == dict(l.split(" ", 1) for l in key.read_text().splitlines()
                                    if not l.startswith("#"))["public"]


def test_a_keyless_master_refuses_the_network_unless_insecure(slabfarm_bin, tmp_path):
    refused = run(slabfarm_bin, "master", "--bind", "tcp://*:0", "--spool", tmp_path / "spool", timeout=20)
    assert refused.returncode == 1
    assert refused.stderr.startswith("slabfarm: error: master: refusing to bind tcp://*:0 without --key")
    assert len(refused.stderr.splitlines()) == 1, refused.stderr
    assert not (tmp_path / "spool" / "journal.sqlite").exists(), "a refused master touched its spool"
    m = Daemon(slabfarm_bin, "master", "--bind", "tcp://*:0", "--spool", tmp_path / "spool", "--insecure")
    try:
        m.first_stdout_line()
        m.wait_for(lambda l: "WARNING: --insecure" in l, what="the loud warning")
    finally:
        assert m.stop() == 0


def test_an_unlisted_key_gets_no_session_and_the_client_says_so(keyed):
    keyed.start_master()
    assert ok(keyed.client("alice", "status", "--json")).stdout.strip() == '{\n  "jobs": []\n}'.strip()
    eve = keyed.client("eve", "status", "--timeout", "2")
    assert eve.returncode == 1
    assert eve.stderr == (f"slabfarm: error: master {keyed.endpoint}: no answer in 2 s: "
                          "the master may have refused this key\n")
    keyed.master.wait_for(lambda l: f"refused key {keyed.pub['eve']}" in l, what="eve's key refused")
    # A plain (keyless) client gets no session either.
    plain = run(keyed.bin, "status", "--master", keyed.endpoint, "--timeout", "2")
    assert plain.returncode == 1 and "no answer in 2 s" in plain.stderr


def test_roles_are_kept_apart_both_ways(keyed, tmp_path):
    keyed.start_master()
    # A client key cannot register as a worker.
    impostor = keyed.start_worker(key="alice", wid="fake")
    keyed.master.wait_for(lambda l: "key 'alice' (client): a client key may not register as a worker" in l,
                          what="the client key's hello refused")
    impostor.wait_for(lambda l: "refused: key 'alice' (client)" in l, what="the worker told")
    # A worker key cannot submit, list, cancel or watch.
    job = job_file(tmp_path, "job.toml", rich_scene(tmp_path), str(tmp_path / "out.psd"), **QUEUED)
    for args, what in ((("submit", job), "submit jobs"), (("status",), "list or watch jobs"),
                       (("cancel", "j1"), "cancel jobs")):
        p = keyed.client("w1", *args)
        assert p.returncode == 1, p
        assert p.stderr == f"slabfarm: error: master {keyed.endpoint}: refused: key 'w1' (worker): a worker key may not {what}\n"
    workers = json.loads(ok(keyed.client("alice", "workers", "--json")).stdout)["workers"]
    assert [w["id"] for w in workers] == [], workers
    # The real worker key renders a client's job.
    keyed.start_worker()
    keyed.master.wait_for(lambda l: "worker w1 joined" in l, what="w1 joining")
    done = ok(keyed.client("alice", "submit", job, "--wait", timeout=60))
    assert done.stdout.splitlines() == ["j1", str(tmp_path / "out.psd")]


def test_a_job_is_its_owners_and_the_admins_also_after_a_restart(keyed, tmp_path):
    keyed.start_master()
    scene = rich_scene(tmp_path)
    assert ok(keyed.client("alice", "submit", job_file(tmp_path, "a.toml", scene, str(tmp_path / "a.psd"), **QUEUED))).stdout == "j1\n"
    assert ok(keyed.client("bob", "submit", job_file(tmp_path, "b.toml", scene, str(tmp_path / "b.psd"), **QUEUED))).stdout == "j2\n"

    def check():
        mine = json.loads(ok(keyed.client("bob", "status", "--json")).stdout)["jobs"]
        assert [j["id"] for j in mine] == ["j2"]
        everyone = json.loads(ok(keyed.client("root", "status", "--json")).stdout)["jobs"]
        assert [(j["id"], j["owner"]) for j in everyone] == [("j1", "alice"), ("j2", "bob")]
        for args in (("status", "j1"), ("cancel", "j1")):
            p = keyed.client("bob", *args)
            assert p.returncode == 1
            assert p.stderr == f"slabfarm: error: master {keyed.endpoint}: job j1: unknown, or not this key's\n"
        assert json.loads(ok(keyed.client("alice", "status", "j1", "--json")).stdout)["state"] == "queued"

    check()
    keyed.master.stop(signal.SIGKILL)  # the journal keeps each job's owner
    keyed.start_master()
    check()
    assert ok(keyed.client("alice", "cancel", "j1")).stdout == "j1 cancelled\n"
    assert ok(keyed.client("root", "cancel", "j2")).stdout == "j2 cancelled\n"


def test_sighup_reads_the_list_again_and_a_bad_one_keeps_the_old(keyed):
    m = keyed.start_master()
    assert keyed.client("eve", "status", "--timeout", "1").returncode == 1
    keyed.write_authorized(f"client {keyed.pub['eve']} eve\n")
    m.proc.send_signal(signal.SIGHUP)
    m.wait_for(lambda l: "read again: 5 keys" in l, what="the re-read")
    ok(keyed.client("eve", "status"))
    keyed.authorized.write_text(keyed.authorized.read_text() + "superuser AAAA mallory\n")
    m.proc.send_signal(signal.SIGHUP)
    _, line = m.wait_for(lambda l: "keeping the 5 keys in force" in l, what="the bad file refused")
    assert f"{keyed.authorized}:7: role 'superuser': must be worker, client or admin" in line
    ok(keyed.client("eve", "status"))
    # Taken out of the list: refused at its next message, even on a live session's key.
    keyed.write_authorized()
    m.proc.send_signal(signal.SIGHUP)
    m.wait_for(lambda l: "read again: 4 keys" in l, what="eve removed")
    assert keyed.client("eve", "status", "--timeout", "1").returncode == 1


def test_a_malformed_authorized_line_stops_the_master_naming_the_line(slabfarm_bin, tmp_path):
    pub = keygen(slabfarm_bin, tmp_path / "m")
    (tmp_path / "auth").write_text(f"# ok\nclient {pub} alice\nclient {pub[:-1]} bob\n")
    p = run(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / "s",
            "--key", tmp_path / "m.key", "--authorized", tmp_path / "auth", timeout=20)
    assert p.returncode == 1
    assert p.stderr == (f"slabfarm: error: master: --authorized: {tmp_path}/auth:3: '{pub[:-1]}' is not a CURVE "
                        "public key (40 characters of Z85)\n")
