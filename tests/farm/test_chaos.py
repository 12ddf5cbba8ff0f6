"""The chaos test (issue 12, item 6; docs/testing.md, "The chaos test"), short: a 60-frame job
(96x54) followed by `submit --wait` while a random worker of three is SIGKILLed every 1.5-3 s
(a fresh one started in its place) and the master is SIGKILLed once mid-job and started again
on its spool and endpoint.
`submit --wait` must exit 0 and every frame must be byte-identical to the in-process render,
with no temporary left. The seed is printed (pytest -s shows it; a failure names it); set
SLABFARM_CHAOS_SEED to replay one. The long variant: bench/farm/chaos.py --minutes N.
"""

from __future__ import annotations

import os
import random
import sys
from pathlib import Path

from conftest import HERE, job_file, ok, rich_scene, run

sys.path.insert(0, str(HERE.parent.parent / "bench" / "farm"))

from chaos import run_chaos  # noqa: E402  (the bench's driver, imported, not copied)

FRAMES = 60


def test_workers_and_the_master_killed_during_a_job_change_no_byte(slabfarm_bin, tmp_path):
    seed = int(os.environ.get("SLABFARM_CHAOS_SEED") or random.SystemRandom().randrange(1 << 31))
    print(f"\nchaos seed {seed} (replay: SLABFARM_CHAOS_SEED={seed})")
    scene = rich_scene(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    pattern, reference = str(out / "farm_####.psd"), str(tmp_path / "ref_####.psd")
    job = job_file(tmp_path, "job.toml", scene, pattern, size="96x54", slab_rows=8,
                   frames=f"0-{FRAMES - 1}", subpixels=2, layers="all")
    ok(run(slabfarm_bin, "render", "--job", job, "-o", reference, "--workers", "0"))
    report = run_chaos(slabfarm_bin, tmp_path, job, pattern, reference, FRAMES, seed)
    print(report.summary())
    assert report.ok(), f"{report.summary()}\nsubmit --wait:\n{report.wait_stderr[-3000:]}\nmaster:\n{report.master_log[-4000:]}"
    assert report.master_kills == 1 and report.worker_kills >= 1, report.summary()
    assert "the master was restarted: watching j1 again" in report.wait_stderr, report.wait_stderr[-3000:]
