"""Outputs confined to the master's output roots (docs/output-roots.md), through the real submit
path: `slabfarm submit` against a `slabfarm master --output-root ROOT`.

1. Refused at submit, one line naming the path and the component: an absolute path outside
   every root, a `..` escape, a symlink component leading out, a symlink as the frame's file;
   the folder outside stays empty and the master keeps serving.
2. A relative `-o` goes under the first root and renders there, byte-identical to the
   in-process render of the same job.
"""

from __future__ import annotations

from conftest import job_file, ok, rich_scene, run

TINY = dict(size="48x27", slab_rows=9, frames="0", subpixels=1, layers="default")


def test_outputs_leading_out_of_the_roots_are_refused_and_nothing_is_written(farm, tmp_path):
    root, outside = tmp_path / "root", tmp_path / "outside"
    outside.mkdir()
    farm.start_master(root)
    job = job_file(tmp_path, "job.toml", rich_scene(tmp_path), str(root / "ok.psd"), **TINY)
    (root / "link").symlink_to(outside, target_is_directory=True)
    (root / "f.psd").symlink_to(outside / "f.psd")
    real = root.resolve()
    cases = {
        str(outside / "x.psd"): f"not under an output root of the master ({real})",
        f"{root}/../outside/x.psd": "'..' is not allowed (outputs stay under the master's output roots)",
        "link/../../outside/x.psd": "'..' is not allowed (outputs stay under the master's output roots)",
        str(root / "link" / "x.psd"): f"folder {real / 'link'} leads out of the output root (a symlink or '..')",
        "link/x.psd": f"folder {real / 'link'} leads out of the output root (a symlink or '..')",
        str(root / "f.psd"): f"file {real / 'f.psd'} is a symlink",
    }
    for given, why in cases.items():
        p = farm.client("submit", job, "-o", given)
        assert p.returncode == 1, (given, p.stdout, p.stderr)
        assert p.stderr.endswith(f"submit: output '{given}': {why}\n"), (given, p.stderr)
        assert len(p.stderr.splitlines()) == 1, p.stderr
    # The job file's own output, outside: refused the same way.
    outside_job = job_file(tmp_path, "out.toml", rich_scene(tmp_path), str(outside / "y.psd"), **TINY)
    p = farm.client("submit", outside_job)
    assert p.returncode == 1 and "not under an output root" in p.stderr, p.stderr
    assert list(outside.iterdir()) == []
    assert sorted(x.name for x in root.iterdir()) == ["f.psd", "link"]
    ok(farm.client("status"))  # still serving


def test_a_relative_output_renders_under_the_first_root(slabfarm_bin, farm, tmp_path):
    root = tmp_path / "root"
    (root / "renders").mkdir(parents=True)
    farm.start_master(root, tmp_path / "second")
    farm.start_worker("w1")
    job = job_file(tmp_path, "job.toml", rich_scene(tmp_path), str(root / "unused.psd"), **TINY)
    done = ok(farm.client("submit", job, "-o", "renders/shot.psd", "--wait"))
    assert done.stdout.splitlines()[-1] == str(root.resolve() / "renders" / "shot.psd"), done.stdout
    ok(run(slabfarm_bin, "render", "--job", job, "-o", tmp_path / "ref.psd", "--workers", "0"))
    assert (root / "renders" / "shot.psd").read_bytes() == (tmp_path / "ref.psd").read_bytes()
    assert (tmp_path / "second").is_dir()  # every root is created
