"""Bundles sent once (docs/bundles.md), with the real daemons: a master and a worker as
processes, `submit --wait` twice with the same scene. The first submit uploads every file of the
scene and the worker fetches them; the second uploads no scene bytes (the client says so, and the
master stores no blob) and the worker fetches nothing (its blob cache has the scene); one file
changed uploads that file alone. Both jobs' frames are byte-identical to `render --workers 0`.
Two workers sharing one cache folder fetch a new scene once between them.
"""

from __future__ import annotations

import re

from conftest import Daemon, job_file, ok, rich_scene, run

SMALL = dict(size="64x36", slab_rows=8, subpixels=2, layers="all")
UPLOAD = re.compile(r"slabfarm: scene: (\d+) files, uploaded (\d+) blobs, (\d+) bytes")


def uploaded(proc):
    m = UPLOAD.search(proc.stderr)
    assert m, proc.stderr
    return int(m.group(1)), int(m.group(2)), int(m.group(3))


def test_the_second_submit_of_a_scene_uploads_nothing_and_the_worker_fetches_nothing(slabfarm_bin, farm, tmp_path):
    scene = rich_scene(tmp_path)
    scene_files = [p for p in tmp_path.iterdir() if p.is_file()]
    first_job = job_file(tmp_path, "a.toml", scene, str(tmp_path / "a.psd"), **SMALL)
    second_job = job_file(tmp_path, "b.toml", scene, str(tmp_path / "b.psd"), **SMALL)
    ok(run(slabfarm_bin, "render", "--job", first_job, "-o", tmp_path / "ref.psd", "--workers", "0"))
    farm.start_master()
    worker = farm.start_worker("w1")

    files, blobs, sent = uploaded(ok(farm.client("submit", first_job, "--wait")))
    assert files >= 1 and blobs == files and sent > 0, (files, blobs, sent)
    assert sent <= sum(p.stat().st_size for p in scene_files)
    assert farm.master.log().count(": stored, ") == blobs
    assert worker.log().count("fetching the blobs this worker lacks") == 1, worker.log()

    assert uploaded(ok(farm.client("submit", second_job, "--wait"))) == (files, 0, 0)
    assert farm.master.log().count(": stored, ") == blobs, farm.master.log()
    assert worker.log().count("fetching the blobs this worker lacks") == 1, worker.log()
    assert (tmp_path / "a.psd").read_bytes() == (tmp_path / "ref.psd").read_bytes()
    assert (tmp_path / "b.psd").read_bytes() == (tmp_path / "ref.psd").read_bytes()

    # One file changed (the scene file gains a trailing space: same scene, other bytes).
    scene.write_bytes(scene.read_bytes() + b" ")
    third_job = job_file(tmp_path, "c.toml", scene, str(tmp_path / "c.psd"), **SMALL)
    assert uploaded(ok(farm.client("submit", third_job, "--wait"))) == (files, 1, scene.stat().st_size)
    assert worker.log().count("fetching the blobs this worker lacks") == 2, worker.log()
    assert (tmp_path / "c.psd").read_bytes() == (tmp_path / "ref.psd").read_bytes()


def test_two_workers_sharing_a_cache_fetch_a_scene_once(slabfarm_bin, farm, tmp_path):
    scene = rich_scene(tmp_path)
    job = job_file(tmp_path, "a.toml", scene, str(tmp_path / "a.psd"), **SMALL)
    farm.start_master()
    for w in ("w1", "w2"):
        farm.workers[w] = Daemon(slabfarm_bin, "worker", "--master", farm.endpoint, "--id", w, "--threads", 1,
                                 "--cache", tmp_path / "shared-cache")
        farm.master.wait_for(lambda l, w=w: f"worker {w} joined" in l, what=f"{w} joining")
    ok(farm.client("submit", job, "--wait"))
    logs = [farm.workers[w].log() for w in ("w1", "w2")]
    assert sum(log.count("fetching the blobs this worker lacks") for log in logs) == 1, "\n".join(logs)
    assert all("rendered in" in log for log in logs), "\n".join(logs)
