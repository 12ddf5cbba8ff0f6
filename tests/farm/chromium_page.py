"""Headless Chromium checks of the master's web monitor (docs/monitor.md), by URL: a file://
page written by monitor_page_demo now, the master's own `http://127.0.0.1:PORT/` once its HTTP
side serves `/` (the live test calls the same helpers with the master's URL).

- chromium(): the binary, or None (the tests skip, saying so; `scripts/setup --test` installs it).
- dump_dom(url, settle_ms=0): the DOM after load (`chromium --headless --dump-dom`), or after
  the page's own script ran for settle_ms more.
- monitor_state(dom): what the page shows, read from its markup: jobs (state, progress, slab
  cells per frame, thumbnails), workers (state, slab, version flag).
- screenshot(url, png): a PNG of the page (`--screenshot`, 1280x900 by default).
- colour_share(png, rgb): the share of the screenshot's pixels of about that colour.
- fetch(base, src): the bytes a link of the page names (file:// or http://), e.g. a thumbnail.

Run as a script it writes a screenshot: `python chromium_page.py URL OUT.png` (docs/monitor.png).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import urllib.parse
import urllib.request
from html.parser import HTMLParser
from pathlib import Path

TIMEOUT = 90  # seconds: a cold Chromium start on a loaded machine takes several


def chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def _run(url: str, *flags: str) -> subprocess.CompletedProcess:
    binary = chromium()
    assert binary, "chromium is not installed (scripts/setup --test installs it)"
    with tempfile.TemporaryDirectory(prefix="chromium-profile-") as profile:
        args = [binary, "--headless", "--disable-gpu", "--no-first-run", "--no-default-browser-check",
                "--disable-extensions", "--hide-scrollbars", f"--user-data-dir={profile}", *flags]
        if os.geteuid() == 0:
            args.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
        args.append(url)
        proc = subprocess.run(args, capture_output=True, text=True, timeout=TIMEOUT)
    assert proc.returncode == 0, f"chromium exit {proc.returncode} on {url}:\n{proc.stderr[-2000:]}"
    return proc


def dump_dom(url: str, settle_ms: int = 0) -> str:
    """The DOM after load; with settle_ms, after that much (virtual) time more, so the page's
    own script has run (its refreshes every 2 s)."""
    flags = ["--dump-dom"] + ([f"--virtual-time-budget={settle_ms}"] if settle_ms else [])
    return _run(url, *flags).stdout


def screenshot(url: str, png: Path, width: int = 1280, height: int = 900) -> Path:
    png = Path(png).resolve()
    _run(url, f"--screenshot={png}", f"--window-size={width},{height}")
    assert png.is_file() and png.stat().st_size > 0, f"chromium wrote no screenshot to {png}"
    return png


def colour_share(png: Path, rgb: tuple[int, int, int], tolerance: int = 12) -> float:
    """The share of the image's pixels within `tolerance` of `rgb` in every channel."""
    import numpy as np
    from PIL import Image

    pixels = np.asarray(Image.open(png).convert("RGB"), dtype=np.int16)
    near = np.all(np.abs(pixels - np.array(rgb, dtype=np.int16)) <= tolerance, axis=-1)
    return float(near.mean())


def fetch(base: str, src: str) -> bytes:
    with urllib.request.urlopen(urllib.parse.urljoin(base, src), timeout=TIMEOUT) as r:
        return r.read()


class _MonitorParser(HTMLParser):
    """Reads the monitor's markup (master/src/monitor_page.cpp) into plain dicts."""

    def __init__(self):
        super().__init__()
        self.jobs: list[dict] = []
        self.workers: list[dict] = []
        self.summary = ""
        self.live = ""
        self._frame: dict | None = None
        self._worker: dict | None = None
        self._cell = 0
        self._text: list[str] | None = None  # collecting into the current target
        self._target = ""

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        classes = (a.get("class") or "").split()
        if tag == "article" and "job" in classes:
            self.jobs.append({"id": a.get("data-job"), "state": classes[1] if len(classes) > 1 else "",
                              "progress": None, "frames": [], "error": ""})
        elif tag == "div" and "progress" in classes and self.jobs:
            self.jobs[-1]["progress"] = float(a.get("aria-valuenow", "nan"))
        elif tag == "div" and "progress-bar" in classes and self.jobs:
            self.jobs[-1]["bar_style"] = a.get("style", "")
        elif tag == "tr" and "frame" in classes and self.jobs:
            self._frame = {"frame": a.get("data-frame"), "state": classes[1] if len(classes) > 1 else "",
                           "slabs": [], "thumbnail": None}
            self.jobs[-1]["frames"].append(self._frame)
        elif tag == "span" and "slab" in classes and self._frame is not None:
            style = dict(p.split(":", 1) for p in (a.get("style") or "").split(";") if ":" in p)
            self._frame["slabs"].append({"state": a.get("data-state"), "rows": int(style["flex"].split()[0]),
                                         "colour": style.get("background"), "title": a.get("title")})
        elif tag == "img" and self._frame is not None:
            self._frame["thumbnail"] = a.get("src")
        elif tag == "p" and "error" in classes and self.jobs:
            self._collect("error")
        elif tag == "tr" and "worker" in classes:
            self._worker = {"id": a.get("data-worker"), "version_mismatch": "version-mismatch" in classes,
                            "cells": []}
            self.workers.append(self._worker)
        elif tag == "td" and self._worker is not None:
            self._collect("cell")
        elif tag == "span" and a.get("id") in ("summary", "live"):
            self._collect(a.get("id"))

    def _collect(self, target):
        self._text, self._target = [], target

    def handle_data(self, data):
        if self._text is not None:
            self._text.append(data)

    def handle_endtag(self, tag):
        if tag == "tr":
            self._frame = None
            if self._worker is not None and self._text is None:
                self._worker = None
        if self._text is None:
            return
        if (tag == "p" and self._target == "error") or (tag == "td" and self._target == "cell") or \
           (tag == "span" and self._target in ("summary", "live")):
            text = "".join(self._text).strip()
            if self._target == "error":
                self.jobs[-1]["error"] = text
            elif self._target == "cell":
                self._worker["cells"].append(text)
            elif self._target == "live":
                self.live = text
            else:
                self.summary = text
            self._text = None


def monitor_state(dom: str) -> dict:
    """{"summary": str, "live": the refresh's word, "jobs": [{"id", "state", "progress" (percent), "bar_style", "error",
    "frames": [{"frame", "state", "slabs": [{"state", "rows", "colour", "title"}],
    "thumbnail": src or None}]}], "workers": [{"id", "state", "slab", "isa", "threads",
    "version", "version_mismatch"}]} as the page's markup shows them."""
    p = _MonitorParser()
    p.feed(dom)
    p.close()
    workers = []
    for w in p.workers:
        cells = w["cells"] + [""] * (6 - len(w["cells"]))
        workers.append({"id": w["id"], "state": cells[1], "slab": cells[2], "isa": cells[3], "threads": cells[4],
                        "version": cells[5], "version_mismatch": w["version_mismatch"]})
    return {"summary": p.summary, "live": p.live, "jobs": p.jobs, "workers": workers}


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: chromium_page.py URL OUT.png")
    print(screenshot(sys.argv[1], Path(sys.argv[2])))
