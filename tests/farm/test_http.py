"""The master's HTTP side through its public entry point (docs/api.md): `slabfarm master --http
127.0.0.1:0` prints its URL on stdout after the endpoint; a worker renders a small job; then

1. /api/v1/status, /api/v1/jobs, /api/v1/jobs/ID (every frame written, every slab done with its
   worker and render time, rows covering the frame), /api/v1/workers;
2. one schema with the CLI: `status --json` and `workers --json` objects have the API's keys and
   values for the same job and worker;
3. read-only and errors: POST/PUT/DELETE 405 with Allow, an unknown job 404 JSON, HEAD;
4. /metrics names every metric, counts the job's slabs and frames, and passes `promtool check
   metrics` (skipped, saying so, where promtool is absent: scripts/setup --test installs it);
5. a running job shows a running slab on the worker that has it, and the worker shows it; a
   failing job (two workers) shows its error and counts its re-queues; a restarted master lists
   its journal's jobs;
6. access: a non-loopback --http without --http-token is refused at start; with a token every
   request needs `Authorization: Bearer TOKEN` (401 otherwise), also from another host (two
   network namespaces, test_netns.py's fixture; skipped where `ip netns` is not permitted); a
   master with keys needs the token even on loopback.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import time
import urllib.error
import urllib.request

import pytest

from conftest import TIMEOUT, Daemon, job_file, ok, rich_scene, run
from test_netns import CLIENT_IP, MASTER_IP, two_hosts  # noqa: F401  (the fixture, imported for use)

FRAMES = 2
SLABS = 3  # 27 rows in slabs of 9


def get(url, method="GET", token=None):
    """(status, headers, body bytes) of one request; HTTP errors are answers too."""
    req = urllib.request.Request(url, method=method)
    if token is not None:
        req.add_header("Authorization", f"Bearer {token}")
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read()


def get_json(url, **kw):
    status, _, body = get(url, **kw)
    assert status == 200, f"{url}: {status} {body!r}"
    return json.loads(body)


def start_master(slabfarm_bin, tmp, *extra):
    """The master with --http on a free loopback port: (daemon, endpoint, url)."""
    m = Daemon(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp / "spool",
               "--output-root", tmp, *extra)
    endpoint = m.first_stdout_line()
    end = time.monotonic() + TIMEOUT
    while len(m.stdout) < 2:
        assert time.monotonic() < end and m.proc.poll() is None, f"no URL on stdout; log:\n{m.log()}"
        time.sleep(0.02)
    return m, endpoint, m.stdout[1]


def until(what, fetch, pred, timeout=10):
    end = time.monotonic() + timeout
    while True:
        value = fetch()
        if pred(value):
            return value
        assert time.monotonic() < end, f"{what} not seen in {timeout} s: {value}"
        time.sleep(0.05)


@pytest.fixture(scope="module")
def served(slabfarm_bin, tmp_path_factory):
    """A master (HTTP on) and a worker after a small two-frame job is done."""
    tmp = tmp_path_factory.mktemp("http")
    master, endpoint, url = start_master(slabfarm_bin, tmp, "--http", "127.0.0.1:0")
    worker = Daemon(slabfarm_bin, "worker", "--master", endpoint, "--id", "w1", "--threads", 1, "--cache", tmp / "cache")
    master.wait_for(lambda l: "worker w1 joined" in l, what="w1 joining")
    job = job_file(tmp, "job.toml", rich_scene(tmp), str(tmp / "http_####.psd"), size="48x27", slab_rows=9,
                   frames=f"1-{FRAMES}", subpixels=2)
    ok(run(slabfarm_bin, "submit", job, "--wait", "--master", endpoint))
    until("j1 done in the snapshot", lambda: get_json(url + "/api/v1/jobs")["jobs"],
          lambda jobs: jobs and jobs[0]["state"] == "done")
    yield dict(url=url, endpoint=endpoint, bin=slabfarm_bin, tmp=tmp, master=master)
    worker.stop()
    master.stop()


def test_the_url_is_printed_on_stdout_after_the_endpoint(served):
    assert served["url"].startswith("http://127.0.0.1:") and served["url"].split(":")[-1] != "0", served["url"]
    assert f"HTTP on {served['url']}" in served["master"].log()


def test_status_jobs_and_workers(served):
    url = served["url"]
    status = get_json(url + "/api/v1/status")
    assert status["version"] and status["uptime_seconds"] > 0, status
    assert status["jobs_by_state"] == {"queued": 0, "running": 0, "done": 1, "failed": 0, "cancelled": 0}
    assert status["workers_alive"] == 1 and status["queue_depth"] == 0 and status["slabs_completed"] == FRAMES * SLABS

    (j,) = get_json(url + "/api/v1/jobs")["jobs"]
    assert (j["id"], j["state"], j["frames_done"], j["slabs_done"]) == ("j1", "done", FRAMES, FRAMES * SLABS)
    assert j["outputs"] == [str(served["tmp"] / f"http_{f:04d}.psd") for f in range(1, FRAMES + 1)]

    detail = get_json(url + "/api/v1/jobs/j1")
    assert [f["frame"] for f in detail["frames"]] == list(range(1, FRAMES + 1))
    for f in detail["frames"]:
        assert f["state"] == "written" and f["assembly_seconds"] > 0, f
        assert [s["index"] for s in f["slabs"]] == list(range(SLABS))
        assert [(s["row0"], s["rows"]) for s in f["slabs"]] == [(0, 9), (9, 9), (18, 9)]
        for s in f["slabs"]:
            assert s["state"] == "done" and s["worker"] == "w1" and s["render_seconds"] > 0, s

    (w,) = get_json(url + "/api/v1/workers")["workers"]
    assert w["id"] == "w1" and w["alive"] and w["threads"] == 1 and w["isa"] and w["slab"] is None, w
    assert "version" in w


def test_the_cli_and_the_api_share_one_schema(served):
    url, endpoint, binary = served["url"], served["endpoint"], served["bin"]
    (cli_job,) = json.loads(ok(run(binary, "status", "--json", "--master", endpoint)).stdout)["jobs"]
    (api_job,) = get_json(url + "/api/v1/jobs")["jobs"]
    assert list(cli_job) == list(api_job)
    assert cli_job == api_job
    one = json.loads(ok(run(binary, "status", "j1", "--json", "--master", endpoint)).stdout)
    assert list(one) == list(api_job)
    (cli_worker,) = json.loads(ok(run(binary, "workers", "--json", "--master", endpoint)).stdout)["workers"]
    (api_worker,) = get_json(url + "/api/v1/workers")["workers"]
    assert list(cli_worker) == list(api_worker)
    for key in ("id", "hostname", "alive", "threads", "isa", "version", "slab", "shaders"):
        assert cli_worker[key] == api_worker[key], key


def test_read_only_and_errors(served):
    url = served["url"]
    for method in ("POST", "PUT", "DELETE", "PATCH"):
        status, headers, body = get(url + "/api/v1/jobs", method=method)
        assert status == 405 and headers["Allow"] == "GET, HEAD", (method, status)
        assert "read-only" in json.loads(body)["error"]
    status, headers, body = get(url + "/api/v1/jobs/j99")
    assert status == 404 and headers["Content-Type"] == "application/json"
    assert json.loads(body) == {"error": "job j99: unknown"}
    assert get(url + "/nowhere")[0] == 404
    status, headers, body = get(url + "/metrics", method="HEAD")
    assert status == 200 and body == b"" and int(headers["Content-Length"]) > 0


def metric(text, name):
    for line in text.splitlines():
        if line.startswith(name + " "):
            return float(line.split()[-1])
    raise AssertionError(f"{name} not in /metrics:\n{text}")


def test_metrics(served):
    status, headers, body = get(served["url"] + "/metrics")
    assert status == 200 and headers["Content-Type"].startswith("text/plain; version=0.0.4")
    text = body.decode()
    assert metric(text, "slabfarm_workers_alive") == 1
    assert metric(text, 'slabfarm_jobs{state="done"}') == 1
    assert metric(text, 'slabfarm_jobs{state="queued"}') == 0
    assert metric(text, "slabfarm_slabs_completed_total") == FRAMES * SLABS
    assert metric(text, "slabfarm_slab_render_seconds_count") == FRAMES * SLABS
    assert metric(text, 'slabfarm_slab_render_seconds_bucket{le="+Inf"}') == FRAMES * SLABS
    assert metric(text, "slabfarm_slab_render_seconds_sum") > 0
    assert metric(text, "slabfarm_frame_assembly_seconds_count") == FRAMES
    assert metric(text, "slabfarm_bytes_received_total") > 0 and metric(text, "slabfarm_bytes_sent_total") > 0
    assert metric(text, "slabfarm_slab_requeues_total") == 0
    assert metric(text, "slabfarm_queue_depth") == 0
    promtool = shutil.which("promtool")
    if not promtool:
        pytest.skip("promtool is not on PATH (scripts/setup --test installs Debian's prometheus): "
                    "the format was not checked by Prometheus' own tool")
    check = subprocess.run([promtool, "check", "metrics"], input=body, capture_output=True, timeout=TIMEOUT)
    assert check.returncode == 0 and not check.stdout.strip() and not check.stderr.strip(), \
        f"promtool check metrics: {check.returncode}\n{check.stdout.decode()}{check.stderr.decode()}"


def test_a_running_job_shows_its_running_slab(served):
    url, endpoint, binary, tmp = served["url"], served["endpoint"], served["bin"], served["tmp"]
    long_job = job_file(tmp, "long.toml", rich_scene(tmp), str(tmp / "long_####.psd"), size="480x270",
                        subpixels=8, slab_rows=4, frames="0-3")
    job = ok(run(binary, "submit", long_job, "--master", endpoint)).stdout.strip()
    try:
        (w,) = until("a slab on w1", lambda: get_json(url + "/api/v1/workers")["workers"], lambda ws: ws[0]["slab"])
        slab_job, frame, index = w["slab"].split("/")
        assert slab_job == job and w["slabs"][0] == w["slab"], w
        detail = get_json(url + f"/api/v1/jobs/{job}")
        assert detail["state"] == "running"
        states = {s["state"] for f in detail["frames"] for s in f["slabs"]}
        assert "waiting" in states, states
        running = [(f["frame"], s["index"]) for f in detail["frames"] for s in f["slabs"]
                   if s["state"] == "running" and s["worker"] == "w1"]
        assert running, detail["frames"][0]
        assert metric(get(url + "/metrics")[2].decode(), "slabfarm_queue_depth") > 0
        assert get_json(url + "/api/v1/status")["jobs_by_state"]["running"] == 1
    finally:
        ok(run(binary, "cancel", job, "--master", endpoint))
    until("the cancel in the snapshot", lambda: get_json(url + f"/api/v1/jobs/{job}")["state"],
          lambda s: s == "cancelled")


def test_off_loopback_needs_a_token(slabfarm_bin, tmp_path):
    proc = run(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / "spool",
               "--output-root", tmp_path, "--http", "0.0.0.0:0", timeout=20)
    assert proc.returncode == 1 and proc.stdout == "", proc
    assert proc.stderr.startswith("slabfarm: error: master: refusing to serve HTTP on 0.0.0.0:0 without --http-token")
    assert len(proc.stderr.splitlines()) == 1, proc.stderr
    assert not (tmp_path / "spool" / "journal.sqlite").exists(), "refused before the spool was used"
    bad = run(slabfarm_bin, "master", "--spool", tmp_path / "spool", "--http", "localhost", timeout=20)
    assert bad.returncode == 1 and "--http localhost: expected HOST:PORT" in bad.stderr, bad.stderr


def test_a_keyed_master_needs_a_token_even_on_loopback(slabfarm_bin, tmp_path):
    ok(run(slabfarm_bin, "keygen", tmp_path / "m"))
    pub = [l for l in (tmp_path / "m.pub").read_text().splitlines() if l and not l.startswith("#")][0]
    (tmp_path / "auth").write_text(f"admin {pub} root\n")
    keyed = ["--key", tmp_path / "m.key", "--authorized", tmp_path / "auth", "--http", "127.0.0.1:0"]
    proc = run(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / "spool",
               "--output-root", tmp_path, *keyed, timeout=20)
    assert proc.returncode == 1 and proc.stdout == "", proc
    assert "slabfarm: error: master: --http on a master with --key needs --http-token FILE" in proc.stderr
    (tmp_path / "token").write_text("t0ken\n")
    master, _, url = start_master(slabfarm_bin, tmp_path, *keyed, "--http-token", tmp_path / "token")
    try:
        assert get(url + "/api/v1/status")[0] == 401
        assert get_json(url + "/api/v1/status", token="t0ken")["keyed"] is True
    finally:
        assert master.stop() == 0


def test_with_a_token_every_request_needs_it(slabfarm_bin, tmp_path):
    token_file = tmp_path / "http.token"
    token_file.write_text("k3y-for-the-monitor\n")
    master, _, url = start_master(slabfarm_bin, tmp_path, "--http", "127.0.0.1:0", "--http-token", token_file)
    try:
        for path in ("/metrics", "/api/v1/jobs", "/api/v1/status"):
            status, headers, body = get(url + path)
            assert status == 401 and headers["WWW-Authenticate"] == "Bearer", (path, status)
            assert get(url + path, token="k3y-for-the-monitoR")[0] == 401
            assert get(url + path, token="k3y-for-the-monitor")[0] == 200
        assert get(url + "/api/v1/jobs", method="POST")[0] == 401
        assert get(url + "/api/v1/jobs", method="POST", token="k3y-for-the-monitor")[0] == 405
    finally:
        assert master.stop() == 0


def test_a_restarted_master_lists_the_jobs_of_its_journal(slabfarm_bin, tmp_path):
    master, endpoint, url = start_master(slabfarm_bin, tmp_path, "--http", "127.0.0.1:0")
    worker = Daemon(slabfarm_bin, "worker", "--master", endpoint, "--id", "w1", "--threads", 1, "--cache", tmp_path / "c")
    try:
        master.wait_for(lambda l: "worker w1 joined" in l, what="w1 joining")
        job = job_file(tmp_path, "job.toml", rich_scene(tmp_path), str(tmp_path / "r.psd"), size="32x18", slab_rows=9)
        ok(run(slabfarm_bin, "submit", job, "--wait", "--master", endpoint))
    finally:
        worker.stop()
        assert master.stop() == 0
    again, endpoint, url = start_master(slabfarm_bin, tmp_path, "--http", "127.0.0.1:0")
    try:
        (j,) = get_json(url + "/api/v1/jobs")["jobs"]  # published before the first request
        assert (j["id"], j["state"], j["outputs"]) == ("j1", "done", [str(tmp_path / "r.psd")]), j
        (cli,) = json.loads(ok(run(slabfarm_bin, "status", "--json", "--master", endpoint)).stdout)["jobs"]
        assert cli == j
        assert get_json(url + "/api/v1/jobs/j1")["frames"] == []  # its progress was not journaled
        assert get_json(url + "/api/v1/status")["jobs_by_state"]["done"] == 1
    finally:
        assert again.stop() == 0


def test_from_another_host_only_the_token_reads(slabfarm_bin, tmp_path, two_hosts):
    m, c = two_hosts
    url = f"http://{MASTER_IP}:8089"
    in_m = ["ip", "netns", "exec", m, slabfarm_bin]
    refused = subprocess.run(in_m + ["master", "--bind", "tcp://127.0.0.1:0", "--spool", str(tmp_path / "s"),
                                     "--http", f"{MASTER_IP}:8089"], capture_output=True, text=True, timeout=20)
    assert refused.returncode == 1 and "without --http-token" in refused.stderr, refused.stderr
    (tmp_path / "token").write_text("from-afar\n")
    master = Daemon(*in_m, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / "spool",
                    "--output-root", tmp_path, "--http", f"{MASTER_IP}:8089", "--http-token", tmp_path / "token")
    try:
        master.first_stdout_line()
        master.wait_for(lambda l: f"HTTP on {url}" in l, what="the HTTP side")
        probe = ("import sys, urllib.request, urllib.error\n"
                 "req = urllib.request.Request(sys.argv[1])\n"
                 "if len(sys.argv) > 2: req.add_header('Authorization', 'Bearer ' + sys.argv[2])\n"
                 "try: print(urllib.request.urlopen(req, timeout=10).status)\n"
                 "except urllib.error.HTTPError as e: print(e.code)\n")
        in_c = ["ip", "netns", "exec", c, "python3", "-c", probe, url + "/api/v1/jobs"]
        answer = lambda *token: subprocess.run(in_c + list(token), capture_output=True, text=True, timeout=30)
        assert answer().stdout.strip() == "401", answer().stderr
        assert answer("wrong").stdout.strip() == "401"
        assert answer("from-afar").stdout.strip() == "200"
    finally:
        assert master.stop() == 0


def test_a_failing_job_counts_its_requeues_and_shows_its_error(slabfarm_bin, tmp_path):
    master, endpoint, url = start_master(slabfarm_bin, tmp_path, "--http", "127.0.0.1:0")
    workers = [Daemon(slabfarm_bin, "worker", "--master", endpoint, "--id", w, "--threads", 1,
                      "--cache", tmp_path / f"cache-{w}") for w in ("w1", "w2")]
    try:
        for w in ("w1", "w2"):
            master.wait_for(lambda l, w=w: f"worker {w} joined" in l, what=f"{w} joining")
        # Its camera is not in its scene: every slab fails on a worker, goes back to the queue for
        # the other one, and fails there too (docs/master.md, "Failures and refusals").
        bad = job_file(tmp_path, "bad.toml", rich_scene(tmp_path), str(tmp_path / "bad.psd"), size="64x36",
                       slab_rows=12, camera="Camera 2")
        assert run(slabfarm_bin, "submit", bad, "--wait", "--master", endpoint).returncode == 1
        # The snapshot may not hold j1 yet (404) right after so short a job.
        job = until("j1 failed in the snapshot", lambda: json.loads(get(url + "/api/v1/jobs/j1")[2]),
                    lambda j: j.get("state") == "failed")
        assert "Camera 2" in job["error"] and job["frames_done"] == 0, job
        text = get(url + "/metrics")[2].decode()
        assert metric(text, 'slabfarm_jobs{state="failed"}') == 1
        assert metric(text, "slabfarm_slab_requeues_total") >= 1
        assert metric(text, "slabfarm_slabs_completed_total") == 0
    finally:
        for w in workers:
            w.stop()
        master.stop()
