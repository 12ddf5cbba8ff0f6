#!/usr/bin/python3
"""bench/peer: our frame time against Blender Cycles' on the same frame (issue 14, point 4).

Both render scene B of docs/benchmarks.md (bench/render_scene.h: assimp-testmodels'
2CylinderEngine on a matte ground plane, one point light, ambient 0.1, the fitted camera) at
the same size, 16 samples per pixel (our S = 4), on the same number of threads:
  ours:   `bench_render --render-only --runs 1` of the build given (--bench-render), its (b):
          FrameRenderer::create through writePsd of every standard layer (16 layers);
  Cycles: `blender -b --python cycles_render.py`, CPU, direct light only, 13 passes; the time
          of bpy.ops.render.render() measured inside Blender (scene sync, BVH build, path
          tracing), and the time Blender itself reports ("Time:" of its "Finished" line).
Each round runs one of each, ours first, after waiting for the machine to go quiet (up to
--idle-wait seconds); the whole process (start-up, model import, the render, writing the
files) is timed from outside as well. Then both frames are compared (frame_compare.py): mean
luminance, the fraction of pixels that show the model and that are not background, and how
well the model's pixels coincide, so that a ratio is only printed for frames that match.

Prints per round, then medians and one line `ours / cycles (render, median of N): X.XX`.
Exit 0 when every run succeeded and the frames frame the same view, or with "skipped: blender
not installed" where there is no Blender; 1 on a failure (the failing command's last lines
are shown). The images stay in --out-dir: ours.psd, ours.png, cycles.png, cycles.exr.
Run with /usr/bin/python3 (or the test venv): it needs numpy and Debian's OpenImageIO binding.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import frame_compare  # noqa: E402
from machine_load import LoadProbe, wait_for_quiet  # noqa: E402

MODEL = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb"
DEFAULT_BENCH_RENDER = HERE.parents[1] / "build" / "bin" / "bench_render"
TIMEOUT = 1800  # seconds per command: a 1920x1080 frame takes well under a minute on 2 cores
# Frames whose model masks overlap less than this are not the same view: no ratio then.
MIN_MASK_AGREEMENT = 0.9

BENCH_ROW = re.compile(r"^\s*\d+\s*\|(.*)\|(.*)\|(.*)$")
BLENDER_FINISHED = re.compile(r"\| Time:(?:(\d+):)?(\d+):(\d+(?:\.\d+)?) \|.*\| Finished$")


class PeerError(Exception):
    """A command that failed or printed something this script cannot read."""


@dataclass
class Sample:
    render: float         # the render alone, measured inside the process
    process: float        # the whole process, from outside
    cpu: float            # the whole process's CPU time (all threads)
    others: float         # cores other processes used meanwhile
    reported: float = 0   # Cycles: the render time Blender printed
    render_cpu: float = 0  # Cycles: CPU time of the render alone (bench_render does not print ours)


def parse_args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--bench-render", type=Path, default=DEFAULT_BENCH_RENDER,
                   help="our renderer: the bench_render binary of the build to measure (default: %(default)s)")
    p.add_argument("--blender", help="the blender binary (default: 'blender' on PATH)")
    p.add_argument("--model", default=MODEL, help="the model standing on the ground (default: %(default)s)")
    p.add_argument("--width", type=int, default=1920)
    p.add_argument("--height", type=int, default=1080)
    p.add_argument("--subpixels", type=int, default=4, help="our S (S x S sub-pixels); Cycles gets S^2 samples")
    p.add_argument("--threads", type=int, default=2, help="render threads of both (default: %(default)s)")
    p.add_argument("--runs", type=int, default=3, help="rounds, one render of each per round (default: %(default)s)")
    p.add_argument("--idle-wait", type=float, default=20,
                   help="seconds to wait before each command for other processes to go quiet (default: %(default)s)")
    p.add_argument("--ambient", choices=("world", "emission"), default="world",
                   help="Cycles' ambient 0.1: a world it samples as a light (occluded: the usual Cycles set-up) or "
                        "an emission of every surface's base colour (unoccluded and free, exactly ours) "
                        "(default: %(default)s)")
    p.add_argument("--out-dir", type=Path, help="where the images go (default: a new folder in /tmp, kept)")
    a = p.parse_args()
    for name, low, high in (("width", 16, 16384), ("height", 16, 16384), ("subpixels", 1, 8), ("threads", 1, 1024),
                            ("runs", 1, 100), ("idle_wait", 0, 3600)):
        if not low <= getattr(a, name) <= high:
            p.error(f"--{name.replace('_', '-')} {getattr(a, name)}: must be in [{low}, {high}]")
    return a


def run_timed(cmd: list[str]) -> tuple[subprocess.CompletedProcess, float, float, float]:
    """Runs cmd to its end; returns it with its wall seconds, CPU seconds and others' load."""
    probe = LoadProbe()
    t0 = time.monotonic()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT)
    except subprocess.TimeoutExpired as e:
        raise PeerError(f"{cmd[0]}: no end after {TIMEOUT} s") from e
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        tail = "\n".join((proc.stdout + proc.stderr).splitlines()[-15:])
        raise PeerError(f"{' '.join(cmd)} exited {proc.returncode}:\n{tail}")
    return proc, wall, probe.own_cpu(), probe.others()


def run_ours(a: argparse.Namespace, keep_psd: Path) -> tuple[Sample, str]:
    """One bench_render --render-only run; its PSD is moved to keep_psd. Returns the sample and
    bench_render's scene line."""
    cmd = [str(a.bench_render), "--render-only", "--runs", "1", "--keep-dir", "--idle-wait", "0",
           "--model", a.model, "--width", str(a.width), "--height", str(a.height),
           "--subpixels", str(a.subpixels), "--threads", str(a.threads)]
    proc, wall, cpu, others = run_timed(cmd)
    out = proc.stdout
    scratch = re.search(r"^scratch: (.+)$", out, re.M)
    scene = re.search(r"^scene: (.+)$", out, re.M)
    rows = [m for m in map(BENCH_ROW.match, out.splitlines()) if m]
    if not scratch or not scene or len(rows) != 1:
        raise PeerError(f"{a.bench_render}: output without a scratch folder, scene line or one run row:\n{out[-2000:]}")
    fields = rows[0].group(2).split()  # (b): create slabs asm write total oth
    scratch_dir = Path(scratch.group(1))
    try:
        render = float(fields[4])
        shutil.move(str(scratch_dir / "bench_render.psd"), keep_psd)
    except (IndexError, ValueError, OSError) as e:
        raise PeerError(f"{a.bench_render}: cannot read its run row or PSD ({e}):\n{out[-2000:]}") from e
    finally:
        shutil.rmtree(scratch_dir, ignore_errors=True)
    return Sample(render, wall, cpu, others), scene.group(1)


def run_cycles(a: argparse.Namespace, blender: str, out_dir: Path) -> tuple[Sample, dict]:
    cmd = [blender, "-b", "--factory-startup", "--python-exit-code", "1", "-t", str(a.threads),
           "--python", str(HERE / "cycles_render.py"), "--",
           "--model", a.model, "--width", str(a.width), "--height", str(a.height),
           "--samples", str(a.subpixels ** 2), "--threads", str(a.threads),
           "--exr", str(out_dir / "cycles.exr"), "--png", str(out_dir / "cycles.png"), "--ambient", a.ambient]
    proc, wall, cpu, others = run_timed(cmd)
    lines = proc.stdout.splitlines()
    result = [l for l in lines if l.startswith("cycles_render: ")]
    finished = [m for m in map(BLENDER_FINISHED.search, lines) if m]
    if len(result) != 1:
        raise PeerError(f"{blender}: no result line from cycles_render.py:\n" + "\n".join(lines[-15:]))
    info = json.loads(result[0][len("cycles_render: "):])
    reported = 0.0
    if finished:
        h, m, s = finished[-1].groups()
        reported = int(h or 0) * 3600 + int(m) * 60 + float(s)
    return Sample(info["render_seconds"], wall, cpu, others, reported, info["render_cpu_seconds"]), info


def median(samples: list[Sample], field: str) -> float:
    return statistics.median(getattr(s, field) for s in samples)


def spread(samples: list[Sample], field: str) -> str:
    values = [getattr(s, field) for s in samples]
    return f"{min(values):.3f}-{max(values):.3f}"


def print_header(a: argparse.Namespace, blender: str, out_dir: Path):
    spp = a.subpixels ** 2
    print("cycles_peer: our render (bench_render --render-only) against Blender Cycles, scene B of docs/benchmarks.md")
    print(f"frame: {a.width}x{a.height}, {spp} samples per pixel (our S = {a.subpixels}; Cycles {spp} spp, box filter "
          f"1 px, no adaptive sampling, no denoising), {a.threads} threads each, "
          f"{a.runs} round{'s' if a.runs != 1 else ''} (ours then Cycles)")
    print(f"ours: {a.bench_render}\ncycles: {blender}\nimages: {out_dir}")
    print(f"load average at start: {' '.join(open('/proc/loadavg').read().split()[:3])}", flush=True)
    print(f"\n{'round':<5} | {'ours: render':>12} {'process':>8} {'cpu':>7} {'oth':>5} | "
          f"{'cycles: render':>14} {'reported':>8} {'process':>8} {'cpu':>7} {'oth':>5} | {'ratio':>6}")


def run_rounds(a: argparse.Namespace, blender: str, out_dir: Path) -> tuple[list[Sample], list[Sample], str, dict]:
    """--runs rounds of ours then Cycles, each printed as it ends; the last round's files stay."""
    ours: list[Sample] = []
    cycles: list[Sample] = []
    for r in range(1, a.runs + 1):
        wait_for_quiet(a.idle_wait)
        o, scene_line = run_ours(a, out_dir / "ours.psd")
        wait_for_quiet(a.idle_wait)
        c, info = run_cycles(a, blender, out_dir)
        ours.append(o)
        cycles.append(c)
        print(f"{r:<5} | {o.render:12.3f} {o.process:8.3f} {o.cpu:7.2f} {o.others:5.2f} | "
              f"{c.render:14.3f} {c.reported:8.2f} {c.process:8.3f} {c.cpu:7.2f} {c.others:5.2f} | "
              f"{o.render / c.render:6.3f}", flush=True)
    print("(seconds; render: measured inside each process; reported: Blender's own 'Time:'; process: the whole "
          "command from outside, start-up and import included; cpu: the whole process; oth: cores other processes "
          "used meanwhile; ratio: ours / cycles render, this round)")
    return ours, cycles, scene_line, info


def compare_frames(ours_frame: frame_compare.Frame, cycles_frame: frame_compare.Frame) -> bool:
    """Prints what each frame shows; False when they do not show the same view."""
    print("\nframes (the last round's; luminance: Rec. 709 Y of linear light over black):")
    print(f"  {'':8} {'mean luminance':>14} {'on the model':>12} {'model covers':>12} {'not background':>14}")
    for name, f in (("ours", ours_frame), ("cycles", cycles_frame)):
        print(f"  {name:8} {f.mean_luminance:14.4f} {f.model_luminance:12.4f} {f.model_coverage:12.2%} "
              f"{f.alpha_coverage:14.2%}")
    agreement = frame_compare.mask_agreement(ours_frame, cycles_frame)
    print(f"  the model's pixels coincide: {agreement:.3f} (intersection / union of the two masks)")
    if ours_frame.size != cycles_frame.size or agreement < MIN_MASK_AGREEMENT:
        print(f"cycles_peer: error: the two frames do not show the same view (sizes {ours_frame.size} and "
              f"{cycles_frame.size}, model masks coincide {agreement:.3f} < {MIN_MASK_AGREEMENT})", file=sys.stderr)
        return False
    return True


def print_ratios(ours: list[Sample], cycles: list[Sample]):
    n = len(ours)
    ratios = [o.render / c.render for o, c in zip(ours, cycles)]
    print(f"\nmedians: ours render {median(ours, 'render'):.3f} s ({spread(ours, 'render')}), process "
          f"{median(ours, 'process'):.3f} s, cpu {median(ours, 'cpu'):.2f} s; cycles render "
          f"{median(cycles, 'render'):.3f} s ({spread(cycles, 'render')}), reported {median(cycles, 'reported'):.2f} s, "
          f"render cpu {median(cycles, 'render_cpu'):.2f} s, "
          f"process {median(cycles, 'process'):.3f} s, cpu {median(cycles, 'cpu'):.2f} s")
    print(f"paired ratios, round by round: {', '.join(f'{x:.3f}' for x in ratios)} "
          f"(median {statistics.median(ratios):.3f})")
    print(f"ours / cycles (whole process, median of {n}): "
          f"{median(ours, 'process') / median(cycles, 'process'):.2f} wall, "
          f"{median(ours, 'cpu') / median(cycles, 'cpu'):.2f} CPU time (others' load disturbs CPU time less)")
    print(f"ours / cycles (render, median of {n}): {median(ours, 'render') / median(cycles, 'render'):.2f}")


def main() -> int:
    a = parse_args()
    blender = a.blender or shutil.which("blender")
    if not blender or not os.access(blender, os.X_OK):
        print(f"cycles_peer: skipped: blender not installed ({a.blender or 'no blender on PATH'}; "
              "`scripts/setup --test` installs it)")
        return 0
    if not os.access(a.bench_render, os.X_OK):
        print(f"cycles_peer: error: {a.bench_render}: no bench_render there (build it: ninja -C build bench_render,"
              " or give --bench-render)", file=sys.stderr)
        return 1
    out_dir = a.out_dir or Path(tempfile.mkdtemp(prefix="cycles-peer-"))
    out_dir.mkdir(parents=True, exist_ok=True)

    print_header(a, blender, out_dir)
    try:
        ours, cycles, scene_line, info = run_rounds(a, blender, out_dir)
        ours_frame = frame_compare.read_ours(out_dir / "ours.psd")
        cycles_frame = frame_compare.read_cycles(out_dir / "cycles.exr")
        frame_compare.write_png(ours_frame, out_dir / "ours.png")
    except (PeerError, frame_compare.FrameError) as e:
        print(f"cycles_peer: error: {e}", file=sys.stderr)
        return 1
    print(f"\nours:   {scene_line}")
    print(f"cycles: Blender {info['blender_version']}, Embree {'yes' if info['embree'] else 'no'}, "
          f"{info['mesh_objects']} mesh objects, {info['triangles']} triangles after import; + ground plane, "
          f"1 point light ({info['light_power_w']:.4g} W), ambient 0.1 as {info['ambient']}, fitted camera; "
          f"{len(info['passes'])} passes; direct light only (max bounces 0); import {info['import_seconds']:.2f} s")
    if not compare_frames(ours_frame, cycles_frame):
        return 1
    print_ratios(ours, cycles)
    return 0


if __name__ == "__main__":
    sys.exit(main())
