"""Limits before allocation (docs/limits.md), through the real binary against a real master:

1. An absurd job (300000x300000, 8x8 sub-pixels, every layer) is refused at `submit` with one
   line naming the setting and the limit, at about the cost of a `status` round trip (process
   start-up alone is seconds on a loaded machine; the master's own answer takes milliseconds,
   timed in tests/master/submit_limits_test.cpp), before the scene is read or uploaded (the master hears no bundle offer), and the
   master's VmRSS/VmHWM do not move.
2. The in-process `slabfarm render` refuses the same job with the same line, before it reads
   the scene.
3. `--max-frame-bytes` at its boundary: a job whose frame is exactly the limit is taken, with
   one byte less it is refused.
"""

from __future__ import annotations

import resource
import time
from pathlib import Path

from conftest import Daemon, job_file, ok, rich_scene, run


def memory_kib(pid: int) -> dict[str, int]:
    fields = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            fields[key] = int(value.split()[0])
    return fields


def timed(command):
    """command's result, its wall seconds and its CPU seconds (user + system, the child's own)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.monotonic()
    proc = command()
    wall = time.monotonic() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return proc, wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def error_line(proc) -> str:
    lines = [l for l in proc.stderr.splitlines() if l.startswith("slabfarm: error: ")]
    assert len(lines) == 1, proc.stderr
    return lines[0]


def absurd_job(tmp_path: Path) -> Path:
    return job_file(tmp_path, "absurd.toml", rich_scene(tmp_path), str(tmp_path / "out" / "absurd.psd"),
                    size="300000x300000", subpixels=8, layers="all")


def test_an_absurd_job_is_refused_at_submit_at_once_and_the_master_does_not_move(slabfarm_bin, farm, tmp_path):
    (tmp_path / "out").mkdir()
    job = absurd_job(tmp_path)
    master = farm.start_master()
    ok(farm.client("status"))  # the master is serving; its memory settled
    time.sleep(0.2)
    # The yardstick: a status round trip, the same process start-up (seconds on a loaded machine).
    _, status_wall, status_cpu = timed(lambda: ok(farm.client("status")))
    before = memory_kib(master.proc.pid)
    proc, seconds, cpu = timed(lambda: farm.client("submit", job))
    after = memory_kib(master.proc.pid)
    assert proc.returncode == 1, proc.stderr
    line = error_line(proc)
    assert "size 300000x300000" in line and "subpixels" not in line, line
    assert "exceeds max-frame-bytes (" in line, line
    # The refusal costs about what a status round trip costs: CPU within half a second of it,
    # and wall time within a loose bound (the machine's load moves start-up by seconds).
    assert cpu < status_cpu + 0.5, (cpu, status_cpu)
    assert seconds < 1.5 * status_wall + 1.0, (seconds, status_wall)
    # Nothing of the scene reached the master, and it allocated nothing for the job.
    assert "manifest" not in master.log(), master.log()
    assert after["VmHWM"] - before["VmHWM"] <= 1024, (before, after)
    assert abs(after["VmRSS"] - before["VmRSS"]) <= 1024, (before, after)
    # Still serving, with no job kept.
    status = ok(farm.client("status", "--json"))
    assert '"jobs": []' in status.stdout, status.stdout
    print(f"absurd submit refused: {seconds:.3f} s wall, {cpu:.3f} s CPU (status: {status_wall:.3f} s, "
          f"{status_cpu:.3f} s); "
          f"master {before} -> {after} KiB")


def test_in_process_render_refuses_the_absurd_job_with_the_same_line(slabfarm_bin, farm, tmp_path):
    (tmp_path / "out").mkdir()
    job = absurd_job(tmp_path)
    farm.start_master()
    farm_line = error_line(farm.client("submit", job))
    _, help_wall, help_cpu = timed(lambda: ok(run(slabfarm_bin, "render", "--help")))  # the start-up alone
    local, seconds, cpu = timed(lambda: run(slabfarm_bin, "render", "--job", job))
    assert local.returncode == 2, local.stderr
    local_line = error_line(local)
    # The farm's line is the master's answer after "master ENDPOINT: ".
    assert farm_line == local_line.replace("slabfarm: error: ", f"slabfarm: error: master {farm.endpoint}: ", 1), \
        (farm_line, local_line)
    assert cpu < help_cpu + 0.5, (cpu, help_cpu)
    assert seconds < 1.5 * help_wall + 1.0, (seconds, help_wall)
    assert not list((tmp_path / "out").iterdir())


def test_max_frame_bytes_takes_a_frame_at_the_limit_and_refuses_one_byte_less(slabfarm_bin, tmp_path):
    (tmp_path / "out").mkdir()
    # 64 x 32 pixels, diffuse + composite, 4 channels of 1 byte: 16384 bytes.
    job = job_file(tmp_path, "small.toml", rich_scene(tmp_path), str(tmp_path / "out" / "small.psd"),
                   size="64x32", layers="diffuse", subpixels=1, depth=8)
    for limit, taken in ((16384, True), (16383, False)):
        master = Daemon(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / f"spool{limit}",
                        "--max-frame-bytes", limit, "--output-root", tmp_path)
        try:
            endpoint = master.first_stdout_line()
            proc = run(slabfarm_bin, "submit", job, "--master", endpoint)
            if taken:
                ok(proc)
                assert proc.stdout.strip().startswith("j"), proc.stdout
            else:
                assert proc.returncode == 1, proc.stderr
                assert error_line(proc).endswith("a frame of 16384 bytes exceeds max-frame-bytes (16383 bytes, 16.0 KiB)"), \
                    proc.stderr
        finally:
            master.stop()


def test_a_bad_limit_flag_is_a_usage_error(slabfarm_bin, tmp_path):
    proc = run(slabfarm_bin, "master", "--spool", tmp_path / "spool", "--max-message-bytes", "1M")
    assert proc.returncode == 2, proc.stderr
    assert "at least 4 MiB" in proc.stderr, proc.stderr
    proc = run(slabfarm_bin, "master", "--spool", tmp_path / "spool", "--max-frame-bytes", "lots")
    assert proc.returncode == 2, proc.stderr
    assert "not a byte count" in proc.stderr, proc.stderr
