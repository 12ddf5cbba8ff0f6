"""The master's web monitor (docs/monitor.md): frame thumbnails from a real master and worker,
and the monitor's page in headless Chromium.

1. After a job, every frame has `<spool>/thumbs/JOB/FRAME.png`: a PNG whose longest side is
   256 px, whose pixels are a downscale of the PSD's stored composite (psd-tools reads it; means
   within 1 of 255 per channel, mean absolute difference under 3); started again, the master
   keeps them and removes the thumbnails of jobs its journal does not have. An EXR frame's
   thumbnail is its linear RGB (the composite) downscaled in light and sRGB-encoded. A
   thumbnail that cannot be written is logged, naming the file, and the frame stands.
2. The page monitor_page_demo writes from the API documents of tests/farm/monitor_fixtures
   (a done, a running, a queued and a failed job; four workers, one on another version), in
   `chromium --headless --dump-dom`: the jobs, their progress, a row per frame with a cell per
   slab as wide as its rows, coloured by state and render time, a thumbnail per finished frame
   (the file the link names is the PNG), the workers and the version flag.
3. Its screenshot (`--screenshot`, 1280x900) is not blank and shows the running job's bar colour.
The checks are chromium_page.py's and take a URL: the live test, once the master serves `/`
(`--http`), calls them with `http://127.0.0.1:PORT/`. Without Chromium the browser tests skip,
saying so (`scripts/setup --test` installs it).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from psd_tools import PSDImage

import chromium_page
from conftest import job_file, ok, rich_scene

HERE = Path(__file__).resolve().parent
FIXTURES = HERE / "monitor_fixtures"
RUNNING_BAR = (0x2B, 0x6C, 0xB0)  # .job.running .progress-bar in monitor_page.cpp

needs_chromium = pytest.mark.skipif(chromium_page.chromium() is None,
                                    reason="chromium is not installed (scripts/setup --test installs it)")


def demo_bin() -> str:
    path = os.environ.get("MONITOR_PAGE_DEMO_BIN") or str(Path(os.environ["SLABFARM_BIN"]).with_name("monitor_page_demo"))
    if not os.access(path, os.X_OK):
        pytest.fail(f"monitor_page_demo not found at {path} (MONITOR_PAGE_DEMO_BIN)", pytrace=False)
    return path


def test_every_written_frame_has_a_thumbnail_of_its_composite(farm, tmp_path):
    scene = rich_scene(tmp_path)
    job = job_file(tmp_path, "job.toml", scene, str(tmp_path / "out_####.psd"), size="320x180", slab_rows=30,
                   frames="0-1", subpixels=1)
    farm.start_master()
    farm.start_worker("w1", threads=2)
    ok(farm.client("submit", job, "--wait", timeout=120))
    thumbs = tmp_path / "spool" / "thumbs" / "j1"
    assert sorted(p.name for p in thumbs.iterdir()) == ["0.png", "1.png"]  # no temporary left
    for frame in (0, 1):
        png = thumbs / f"{frame}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        thumb = Image.open(png)
        assert thumb.size == (256, 144) and thumb.mode == "RGB", (thumb.size, thumb.mode)
        composite = PSDImage.open(tmp_path / f"out_{frame:04d}.psd").topil().convert("RGB")
        assert composite.size == (320, 180)
        a = np.asarray(thumb, dtype=float)
        b = np.asarray(composite.resize(thumb.size, Image.BOX), dtype=float)
        assert a.std() > 5, "the thumbnail is flat: the scene should show"
        assert np.all(np.abs(a.mean(axis=(0, 1)) - b.mean(axis=(0, 1))) < 1.0), (a.mean((0, 1)), b.mean((0, 1)))
        assert np.abs(a - b).mean() < 3.0, np.abs(a - b).mean()
    # Started again on its spool, the master keeps the thumbnails of the jobs its journal has
    # and removes the rest.
    stray = tmp_path / "spool" / "thumbs" / "j77"
    stray.mkdir()
    (stray / "0.png").write_bytes(b"not ours")
    assert farm.master.stop() == 0
    farm.start_master()
    farm.master.wait_for(lambda l: f"thumbnails: removed {stray}" in l, what="the stray thumbnails' removal")
    assert not stray.exists() and sorted(p.name for p in thumbs.iterdir()) == ["0.png", "1.png"]


def test_a_thumbnail_that_cannot_be_written_is_logged_and_the_frame_stands(farm, tmp_path):
    scene = rich_scene(tmp_path)
    job = job_file(tmp_path, "job.toml", scene, str(tmp_path / "out.psd"), size="96x54", slab_rows=27, subpixels=1)
    farm.start_master()
    farm.start_worker("w1")
    (tmp_path / "spool" / "thumbs").write_text("a file where the thumbnails' folder goes")
    ok(farm.client("submit", job, "--wait", timeout=120))
    assert (tmp_path / "out.psd").is_file()
    _, line = farm.master.wait_for(lambda l: "frame 0: no thumbnail: " in l, what="the thumbnail's failure")
    assert "thumbs/j1/0.png" in line, line


def srgb_encode(linear: np.ndarray) -> np.ndarray:
    x = np.clip(linear, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def test_an_exr_frame_has_a_thumbnail_of_its_linear_composite_in_srgb(farm, tmp_path):
    """An EXR's RGB is the frame's composite in linear light (docs/exr-output.md): the thumbnail
    is its box downscale, in light, then sRGB-encoded to 8 bits."""
    import OpenImageIO as oiio

    scene = rich_scene(tmp_path)
    job = job_file(tmp_path, "job.toml", scene, str(tmp_path / "out.exr"), size="320x180", slab_rows=45,
                   subpixels=1, format="exr", depth=32)
    farm.start_master()
    farm.start_worker("w1", threads=2)
    ok(farm.client("submit", job, "--wait", timeout=120))
    thumb = Image.open(tmp_path / "spool" / "thumbs" / "j1" / "0.png")
    assert thumb.size == (256, 144) and thumb.mode == "RGB", (thumb.size, thumb.mode)
    exr = oiio.ImageInput.open(str(tmp_path / "out.exr"))
    spec = exr.spec()
    pixels = exr.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    exr.close()
    want = []
    for c in "RGB":
        plane = Image.fromarray(np.ascontiguousarray(pixels[..., spec.channelnames.index(c)]), "F")
        want.append(np.asarray(plane.resize(thumb.size, Image.BOX)))
    want = 255 * srgb_encode(np.stack(want, axis=-1))
    got = np.asarray(thumb, dtype=float)
    assert got.std() > 5, "the thumbnail is flat: the scene should show"
    assert np.all(np.abs(got.mean(axis=(0, 1)) - want.mean(axis=(0, 1))) < 1.0), (got.mean((0, 1)), want.mean((0, 1)))
    assert np.abs(got - want).mean() < 3.0, np.abs(got - want).mean()


def write_demo_page(folder: Path) -> Path:
    """The fixtures' page at folder/index.html, with thumbnails beside it where the page links."""
    page = folder / "index.html"
    ok(subprocess.run([demo_bin(), FIXTURES / "status.json", FIXTURES / "jobs.json", FIXTURES / "workers.json", page,
                       FIXTURES / "job_j1.json", FIXTURES / "job_j2.json"], capture_output=True, text=True,
                      timeout=60))
    for job in ("j1", "j2"):
        detail = json.loads((FIXTURES / f"job_{job}.json").read_text())
        (folder / "thumbs" / job).mkdir(parents=True)
        for f in detail["frames"]:
            if f["state"] == "written":  # a gradient per frame, as a thumbnail of a real frame is
                x = np.linspace(0, 255, 256)[None, :, None]
                y = np.linspace(0, 255, 144)[:, None, None]
                rgb = np.concatenate([x + 0 * y, y + 0 * x, np.full((144, 256, 1), 40 * f["frame"])], axis=2)
                Image.fromarray(rgb.astype(np.uint8)).save(folder / "thumbs" / job / f"{f['frame']}.png")
    return page


def test_the_demo_tool_names_a_file_that_is_not_json(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    p = subprocess.run([demo_bin(), bad, FIXTURES / "jobs.json", FIXTURES / "workers.json", tmp_path / "x.html"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and p.stderr == f"monitor_page_demo: {bad}: not JSON\n", p.stderr


@needs_chromium
def test_the_monitor_page_in_chromium_shows_jobs_slabs_workers_and_thumbnails(tmp_path):
    url = write_demo_page(tmp_path).as_uri()
    state = chromium_page.monitor_state(chromium_page.dump_dom(url))
    check_fixture_state(state, url)


def check_fixture_state(state: dict, url: str):
    jobs = {j["id"]: j for j in state["jobs"]}
    assert list(jobs) == ["j1", "j2", "j3", "j4"]
    assert [jobs[j]["state"] for j in jobs] == ["done", "running", "queued", "failed"]
    assert jobs["j1"]["progress"] == 100.0 and jobs["j3"]["progress"] == 0.0
    j2 = json.loads((FIXTURES / "job_j2.json").read_text())
    assert jobs["j2"]["progress"] == round(100 * j2["slabs_done"] / j2["slabs_total"], 1)
    assert f"width:{jobs['j2']['progress']:.1f}%" in jobs["j2"]["bar_style"]
    assert jobs["j4"]["error"] == "frame 1: shader 'glow': Proc failed: radius 0 is out of range 1..256"
    # One row per frame, one cell per slab as wide as its rows, in state; maps only with a detail.
    assert [len(jobs[j]["frames"]) for j in jobs] == [4, 6, 0, 0]
    for got, want in zip(jobs["j2"]["frames"], j2["frames"]):
        assert got["frame"] == str(want["frame"]) and got["state"] == want["state"]
        assert [(s["state"], s["rows"]) for s in got["slabs"]] == [(s["state"], s["rows"]) for s in want["slabs"]]
    cells = [s for f in jobs["j2"]["frames"] for s in f["slabs"]]
    assert {s["colour"] for s in cells if s["state"] == "waiting"} == {"#d5d9e0"}
    assert {s["colour"] for s in cells if s["state"] == "running"} == {"#f0b429"}
    done = {s["colour"] for s in cells if s["state"] == "done"}
    assert {"#c7e9c0", "#006d2c"} <= done, done  # the fastest and the slowest step at least
    # A thumbnail per finished frame, and the link names the PNG.
    thumbs = [f["thumbnail"] for j in jobs.values() for f in j["frames"]]
    assert thumbs == ["thumbs/j1/1.png", "thumbs/j1/2.png", "thumbs/j1/3.png", "thumbs/j1/4.png",
                      "thumbs/j2/1.png", "thumbs/j2/2.png", None, None, None, None]
    assert chromium_page.fetch(url, thumbs[0])[:8] == b"\x89PNG\r\n\x1a\n"
    # Workers: state, current slab, the one on another version flagged.
    workers = {w["id"]: w for w in state["workers"]}
    assert {w: (v["state"], v["slab"]) for w, v in workers.items()} == {
        "w1": ("busy", "j2/3/5"), "w2": ("busy", "j2/3/6"), "w3": ("idle", "—"), "w4": ("dead", "—")}
    assert [w for w, v in workers.items() if v["version_mismatch"]] == ["w3"]
    assert workers["w3"]["version"] == "slabfarm 0.0.9≠ master 0.1.0", workers["w3"]
    assert "1 on another version" in state["summary"] and "workers: 3 alive" in state["summary"]


@needs_chromium
def test_the_monitor_page_screenshot_shows_the_page_and_its_progress_bar(tmp_path):
    url = write_demo_page(tmp_path).as_uri()
    png = chromium_page.screenshot(url, tmp_path / "monitor.png")
    image = np.asarray(Image.open(png).convert("RGB"))
    assert image.shape == (900, 1280, 3)
    assert image.std() > 20, "the screenshot is blank"
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 200, "the screenshot has almost no colours"
    # The running job's bar: 1280 px wide less margins, 14 px high, about 40 % filled.
    assert chromium_page.colour_share(png, RUNNING_BAR, tolerance=6) > 0.002
    assert chromium_page.colour_share(png, (0xF0, 0xB4, 0x29), tolerance=6) > 0.0002  # running slabs


@needs_chromium
def test_the_inline_script_swaps_in_the_state_the_server_has_now(tmp_path):
    """Served over HTTP (a stand-in for the master's `/`: the first answer is the fixtures' page,
    later ones a page where j3 has started), the page Chromium shows after a few seconds is the
    later state, and it says it is live."""
    first = write_demo_page(tmp_path)
    jobs = json.loads((FIXTURES / "jobs.json").read_text())
    jobs["jobs"][2].update(state="running", slabs_done=48)
    (tmp_path / "jobs_later.json").write_text(json.dumps(jobs))
    later = tmp_path / "later.html"
    ok(subprocess.run([demo_bin(), FIXTURES / "status.json", tmp_path / "jobs_later.json", FIXTURES / "workers.json",
                       later], capture_output=True, text=True, timeout=60))
    with serve_pages(first.read_bytes(), later.read_bytes()) as (url, served):
        # Virtual time runs ahead of a loaded machine's real one: a second, longer try before failing.
        for settle_ms in (5000, 15000):
            served["n"] = 0  # each load gets the first state, each refresh the later one
            state = chromium_page.monitor_state(chromium_page.dump_dom(url, settle_ms=settle_ms))
            if served["n"] >= 2 and state["jobs"][2]["state"] == "running":
                break
    assert served["n"] >= 2, "the page never fetched itself again"
    assert state["jobs"][2]["state"] == "running" and state["jobs"][2]["progress"] == 25.0, state["jobs"][2]
    assert state["live"].startswith("live, updated"), state["live"]


def serve_pages(first: bytes, later: bytes):
    """An HTTP server on 127.0.0.1 answering `/` with `first` to the first request and `later`
    to every other; yields its URL and the count of pages served."""
    import contextlib
    import http.server
    import threading

    served = {"n": 0}

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self):  # noqa: N802 (http.server's name)
            if self.path != "/":
                self.send_error(404)
                return
            body = first if served["n"] == 0 else later
            served["n"] += 1
            self.send_response(200)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, *args):
            pass

    @contextlib.contextmanager
    def running():
        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        thread = threading.Thread(target=server.serve_forever, daemon=True)
        thread.start()
        try:
            yield f"http://127.0.0.1:{server.server_address[1]}/", served
        finally:
            server.shutdown()
            server.server_close()

    return running()


def master_serves_http(slabfarm_bin: str) -> bool:
    help_text = subprocess.run([slabfarm_bin, "master", "--help"], capture_output=True, text=True, timeout=60).stdout
    return "--http" in help_text


@needs_chromium
def test_the_live_monitor_of_a_real_master_worker_and_job(slabfarm_bin, tmp_path):
    """The same checks on a real master's `/` (`--http 127.0.0.1:0`, its URL the second stdout
    line, docs/api.md) after a two-frame job on one worker: the job done at 100 %, its frames
    written with their thumbnails served as the spool's files, the worker idle and not flagged."""
    if not master_serves_http(slabfarm_bin):
        pytest.skip("this build's master has no --http yet (the HTTP side is another branch of issue 15)")
    from conftest import Daemon, TIMEOUT
    import time
    import urllib.request

    master = Daemon(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / "spool",
                    "--output-root", tmp_path, "--http", "127.0.0.1:0")
    worker = None
    try:
        endpoint = master.first_stdout_line()
        end = time.monotonic() + TIMEOUT
        while len(master.stdout) < 2:
            assert time.monotonic() < end and master.proc.poll() is None, f"no URL on stdout; log:\n{master.log()}"
            time.sleep(0.02)
        url = master.stdout[1].rstrip("/") + "/"
        worker = Daemon(slabfarm_bin, "worker", "--master", endpoint, "--id", "w1", "--threads", 2,
                        "--cache", tmp_path / "cache")
        master.wait_for(lambda l: "worker w1 joined" in l, what="w1 joining")
        job = job_file(tmp_path, "job.toml", rich_scene(tmp_path), str(tmp_path / "live_####.psd"), size="320x180",
                       slab_rows=30, frames="1-2", subpixels=1)
        ok(subprocess.run([slabfarm_bin, "submit", job, "--wait", "--master", endpoint], capture_output=True,
                          text=True, timeout=120))
        with urllib.request.urlopen(url, timeout=TIMEOUT) as r:
            assert r.status == 200 and r.headers.get_content_type() == "text/html"
        # The snapshot behind `/` is at most ~200 ms old (docs/api.md): wait for the job's end there.
        end = time.monotonic() + TIMEOUT
        while True:
            state = chromium_page.monitor_state(chromium_page.dump_dom(url))
            if state["jobs"] and state["jobs"][0]["state"] == "done":
                break
            assert time.monotonic() < end, f"the page never showed j1 done: {state}"
        j1 = state["jobs"][0]
        assert j1["id"] == "j1" and j1["progress"] == 100.0, j1
        assert [(f["frame"], f["state"]) for f in j1["frames"]] == [("1", "written"), ("2", "written")], j1
        assert all(s["state"] == "done" and s["rows"] > 0 for f in j1["frames"] for s in f["slabs"])
        for f in j1["frames"]:
            assert f["thumbnail"] == f"thumbs/j1/{f['frame']}.png", f
            served = chromium_page.fetch(url, f["thumbnail"])
            assert served == (tmp_path / "spool" / "thumbs" / "j1" / f"{f['frame']}.png").read_bytes()
        assert [(w["id"], w["state"], w["version_mismatch"]) for w in state["workers"]] == [("w1", "idle", False)]
        png = chromium_page.screenshot(url, tmp_path / "live.png")
        assert np.asarray(Image.open(png).convert("RGB")).std() > 20, "the live page's screenshot is blank"
        assert chromium_page.colour_share(png, (0x2F, 0x85, 0x5A), tolerance=6) > 0.002  # the done job's bar
    finally:
        if worker:
            worker.stop()
        master.stop()
