"""The Python client against a real master and worker (docs/python-client.md, "Tests"): the
package installed by pip into a fresh venv (conftest.py's client_venv), driven by small scripts
run in that venv, checked against the CLI on the same farm:

- a demo-sized job submitted from Python is done, its PSD byte-identical to a local render; its
  status dict is `slabfarm status JOB --json`'s, the workers list `slabfarm workers --json`'s;
- scenes are bundled as the CLI bundles them: a glTF with an external buffer (a %-encoded URI)
  and an image in a sibling folder, and an OBJ with its mtllib and texture, uploaded by one
  side, upload nothing from the other (same manifest hash, no blob stored); the job's TOML text
  works as well as its path;
- cancel: a queued job cancelled from Python ends cancelled and wait returns that status;
- a scene core refuses (the package loads none) fails its job in one line, returned by wait;
- errors are one-line FarmErrors: an unknown job, a bad job file (file and key named), an
  output outside the master's roots (the master's refusal), a master that is not there (the
  timeout, not a hang);
- the job file reader: 27 files, valid and refused, give the verdicts and lines of the CLI's;
- key files: 12 cases given to the package and to `slabfarm submit --key --master-key`, the
  same verdicts and lines;
- keys: a keyed master; a client with its .key file and the master's .pub submits and owns the
  job (and with the pair and Z85 text instead of files), an unlisted key gets "no answer ...
  refused this key".
- the oldest pyzmq and protobuf the package allows: a demo job and the workers list;
- a wait that began before the master was SIGKILLed and started again on its spool ends with
  the job done by the new master.
Renders are 64x36 with one sub-pixel.
"""

from __future__ import annotations

import json
import re
import signal
import struct
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor

from PIL import Image

from conftest import farm_conftest, run_client

ok, run, Daemon, job_file, rich_scene = (farm_conftest.ok, farm_conftest.run, farm_conftest.Daemon,
                                         farm_conftest.job_file, farm_conftest.rich_scene)
SMALL = dict(size="64x36", subpixels=1, slab_rows=12)
UPLOAD = re.compile(r"slabfarm: scene: (\d+) files, uploaded (\d+) blobs, (\d+) bytes")


def demo_job(folder, name, output, **render):
    lines = ["demo = true", f'output = "{output}"', "[render]"]
    lines += [f'{k} = "{v}"' if isinstance(v, str) else f"{k} = {v}" for k, v in {**SMALL, **render}.items()]
    path = folder / name
    path.write_text("\n".join(lines) + "\n")
    return path


def stored_blobs(farm) -> int:
    return farm.master.log().count(": stored, ")


def test_a_demo_job_from_python_renders_the_cli_psd_and_reports_the_cli_keys(client_venv, farm, slabfarm_bin, tmp_path):
    job = demo_job(tmp_path, "demo.toml", tmp_path / "py.psd")
    ok(run(slabfarm_bin, "render", "--job", job, "-o", tmp_path / "local.psd", "--workers", "0"))
    farm.start_master()
    farm.start_worker("w1")
    got = run_client(client_venv, f"""
        c = slabfarm.Client({farm.endpoint!r})
        job = c.submit({str(job)!r})
        seen = []
        final = job.wait(timeout=90, on_progress=seen.append)
        print(json.dumps({{"id": job.id, "final": final, "status": job.status(), "workers": c.workers(),
                          "uploaded": [job.files, job.blobs_uploaded, job.bytes_uploaded], "seen": seen}}))
    """)
    final = got["final"]
    assert final["state"] == "done", final
    assert got["seen"][-1] == final and all(a != b for a, b in zip(got["seen"], got["seen"][1:])), got["seen"]
    assert final["outputs"] == [str(tmp_path / "py.psd")]
    assert (tmp_path / "py.psd").read_bytes() == (tmp_path / "local.psd").read_bytes()
    assert got["uploaded"] == [1, 1, len("slabfarm built-in demo scene\n")]
    # The CLI's JSON, key for key.
    assert got["status"] == json.loads(ok(farm.client("status", got["id"], "--json")).stdout)
    cli_workers = json.loads(ok(farm.client("workers", "--json")).stdout)["workers"]
    assert [w["id"] for w in got["workers"]] == ["w1"]
    assert [list(w) for w in got["workers"]] == [list(w) for w in cli_workers]
    assert {k: v for k, v in got["workers"][0].items() if k not in ("milliseconds_since_heartbeat", "slabs_in_flight")} == \
           {k: v for k, v in cli_workers[0].items() if k not in ("milliseconds_since_heartbeat", "slabs_in_flight")}
    # The CLI submitting the same demo uploads nothing: the same manifest and blob.
    cli_job = demo_job(tmp_path, "cli.toml", tmp_path / "cli.psd")
    assert UPLOAD.search(ok(farm.client("submit", cli_job, "--wait")).stderr).groups() == ("1", "0", "0")
    assert (tmp_path / "cli.psd").read_bytes() == (tmp_path / "local.psd").read_bytes()


def gltf_with_files(folder):
    """rich.gltf in scene/ with its buffer in "rich data.bin" (written %-encoded) and an image
    in ../textures: three files, the bundle's root one folder up."""
    (folder / "scene").mkdir(parents=True)
    (folder / "textures").mkdir()
    g = rich_scene.__globals__["scenes"].rich_scene()
    doc = g.to_json("rich%20data.bin")
    doc["images"] = [{"uri": "../textures/wood.png"}]
    (folder / "scene" / "rich data.bin").write_bytes(g.bin)
    Image.new("RGB", (4, 4), (120, 80, 40)).save(folder / "textures" / "wood.png")
    scene = folder / "scene" / "rich.gltf"
    scene.write_text(json.dumps(doc))
    return scene


def glb_with_images(folder):
    """A .glb (the buffer in its BIN chunk) whose JSON names three images that sort by their
    names' bytes ("B c.png" < "z.png" < "é.png"), one %-encoded, one missing."""
    (folder / "img").mkdir(parents=True)
    for i, name in enumerate(("B c.png", "z.png", "é.png")):
        Image.new("RGB", (2, 2), (i * 60, 10, 10)).save(folder / "img" / name)
    g = rich_scene.__globals__["scenes"].rich_scene()
    doc = g.to_json(None)
    doc["images"] = [{"uri": "img/%C3%A9.png"}, {"uri": "img/z.png"}, {"uri": "img/B%20c.png"},
                     {"uri": "img/gone.png"}, {"uri": "data:image/png;base64,AAAA"}]
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_ = bytes(g.bin) + b"\0" * (-len(g.bin) % 4)
    chunks = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_
    path = folder / "model.glb"
    path.write_bytes(struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks)
    return path


def obj_with_files(folder):
    """box.obj naming a library that is not there (Assimp then reads box.mtl beside it), whose
    two materials' diffuse maps are a file in tex/ (with options) and an artist's absolute path
    whose bare name is beside the OBJ; an emissive map that does not exist."""
    (folder / "tex").mkdir(parents=True)
    Image.new("RGB", (4, 4), (200, 30, 30)).save(folder / "tex" / "red.png")
    Image.new("RGB", (4, 4), (30, 30, 200)).save(folder / "blue.png")
    (folder / "box.mtl").write_text("newmtl red\nKd 0.8 0.1 0.1\nmap_Kd -s 1 1 1 -bm 0.5 tex/red.png\n"
                                    "map_Ke missing.png\nnewmtl blue\nmap_Kd C:\\artist\\blue.png\n")
    (folder / "box.obj").write_text("mtllib nothere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                    "usemtl red\nf 1/1 2/2 3/3\nusemtl blue\nf 3/3 2/2 1/1\n")
    return folder / "box.obj"


def blobs_stored(tmp_path) -> set[str]:
    """The master's blob store (docs/bundles.md): every file's blob and every manifest."""
    return {p.name for p in (tmp_path / "spool" / "blobs").iterdir() if not p.name.endswith(".part")}


def test_scenes_are_bundled_as_the_cli_bundles_them(client_venv, farm, slabfarm_bin, tmp_path):
    """The manifest is itself a blob: after one side's submit, the other's manifest hash is in
    the store and its submit stores nothing new — the same manifest, so the same files, names
    and bytes."""
    gltf = gltf_with_files(tmp_path / "g")
    glb = glb_with_images(tmp_path / "b")
    obj = obj_with_files(tmp_path / "o")
    farm.start_master()
    farm.start_worker("w1")
    # glTF: the CLI first, then Python (the job as a path, then as its text).
    ok(run(slabfarm_bin, "render", "--job", job_file(tmp_path, "ref.toml", gltf, "unused", **SMALL),
           "-o", tmp_path / "ref.psd", "--workers", "0"))
    cli = UPLOAD.search(ok(farm.client("submit", job_file(tmp_path, "a.toml", gltf, str(tmp_path / "a.psd"), **SMALL),
                                       "--wait")).stderr).groups()
    assert cli[:2] == ("3", "3"), cli
    before = blobs_stored(tmp_path)
    py_job = job_file(tmp_path, "b.toml", gltf, str(tmp_path / "b.psd"), **SMALL)
    got = run_client(client_venv, f"""
        c = slabfarm.Client({farm.endpoint!r})
        by_path = c.submit({str(py_job)!r})
        text = open({str(py_job)!r}).read().replace("b.psd", "c.psd")
        by_text = c.submit(text)
        print(json.dumps([[j.files, j.blobs_uploaded, j.bytes_uploaded, j.wait(timeout=90)["state"], j.warnings,
                           j.manifest_sha256] for j in (by_path, by_text)]))
    """)
    assert [g[:5] for g in got] == [[3, 0, 0, "done", []], [3, 0, 0, "done", []]]
    assert got[0][5] in before and got[1][5] == got[0][5]
    assert blobs_stored(tmp_path) == before
    for name in ("a.psd", "b.psd", "c.psd"):
        assert (tmp_path / name).read_bytes() == (tmp_path / "ref.psd").read_bytes(), name

    # GLB: the CLI first (no wait: only the bundle matters), then Python.
    cli = ok(farm.client("submit", job_file(tmp_path, "f.toml", glb, str(tmp_path / "f.psd"), **SMALL)))
    assert UPLOAD.search(cli.stderr).groups()[:2] == ("4", "4"), cli.stderr
    before = blobs_stored(tmp_path)
    got = run_client(client_venv, f"""
        c = slabfarm.Client({farm.endpoint!r})
        j = c.submit({str(job_file(tmp_path, "g.toml", glb, str(tmp_path / "g.psd"), **SMALL))!r})
        print(json.dumps([j.files, j.blobs_uploaded, j.warnings, j.manifest_sha256]))
    """)
    assert got[:2] == [4, 0] and got[3] in before, got
    assert len(got[2]) == 1 and "img/gone.png not found" in got[2][0], got
    assert blobs_stored(tmp_path) == before

    # OBJ: Python first (the missing maps are warnings), then the CLI stores nothing new.
    got = run_client(client_venv, f"""
        c = slabfarm.Client({farm.endpoint!r})
        j = c.submit({str(job_file(tmp_path, "d.toml", obj, str(tmp_path / "d.psd"), **SMALL))!r})
        print(json.dumps([j.files, j.blobs_uploaded, j.warnings]))
    """)
    assert got[:2] == [4, 4], got  # box.obj, box.mtl, blue.png, tex/red.png
    assert sorted(w.split(": ")[1] for w in got[2]) == ["mtllib 'nothere.mtl'", "texture 1 'missing.png'"], got
    before = blobs_stored(tmp_path)
    cli = ok(farm.client("submit", job_file(tmp_path, "e.toml", obj, str(tmp_path / "e.psd"), **SMALL)))
    assert UPLOAD.search(cli.stderr).groups()[:2] == ("4", "0"), cli.stderr
    assert cli.stderr.count("not found; left out of the scene bundle") == 2, cli.stderr
    assert blobs_stored(tmp_path) == before


def test_a_queued_job_cancelled_from_python_ends_cancelled(client_venv, farm, tmp_path):
    farm.start_master()  # no worker: the job stays queued
    job = demo_job(tmp_path, "demo.toml", tmp_path / "never.psd")
    got = run_client(client_venv, f"""
        c = slabfarm.Client({farm.endpoint!r})
        job = c.submit({str(job)!r})
        before = job.status()["state"]
        answered = job.cancel()["state"]
        print(json.dumps([before, answered, job.wait(timeout=30), [j["id"] for j in c.jobs()]]))
    """)
    before, answered, final, ids = got
    assert (before, answered, final["state"]) == ("queued", "cancelled", "cancelled")
    assert ids == [final["id"]]
    assert not (tmp_path / "never.psd").exists()


ERRORS = """
    def error(f):
        try:
            f()
            return None
        except slabfarm.FarmError as e:
            return str(e)
"""


def test_errors_are_one_line_farm_errors_and_a_silent_master_times_out(client_venv, farm, tmp_path):
    farm.start_master(tmp_path / "root")
    bad = tmp_path / "bad.toml"
    bad.write_text('demo = true\noutput = "x.psd"\n[render]\nsubpixels = "4"\n')
    outside = demo_job(tmp_path, "outside.toml", "/elsewhere/x.psd")
    got = run_client(client_venv, ERRORS, f"""
        import time
        c = slabfarm.Client({farm.endpoint!r})
        errors = [error(lambda: c.job("j99").status()),
                  error(lambda: c.submit({str(bad)!r})),
                  error(lambda: c.submit("demo = true\\n[render]\\nsparkle = 1\\n")),
                  error(lambda: c.submit({str(outside)!r})),
                  error(lambda: c.submit("demo = true\\noutput = 'x.psd'\\n[render]\\nsubpixels = 9\\n"))]
        silent = slabfarm.Client("tcp://127.0.0.1:9", timeout=1)
        start = time.monotonic()
        errors.append(error(silent.workers))
        print(json.dumps([errors, time.monotonic() - start]))
    """)
    errors, waited = got
    assert all(e and "\n" not in e for e in errors), errors
    assert errors[0] == f"master {farm.endpoint}: job j99: unknown"
    assert errors[1] == f'{bad}: render.subpixels = "4": must be an integer'
    assert errors[2] == "job: unknown key render.sparkle"
    assert errors[3].startswith(f"master {farm.endpoint}: ") and "/elsewhere/x.psd" in errors[3], errors[3]
    assert errors[4].startswith(f"master {farm.endpoint}: ") and "subpixels" in errors[4] and "1..8" in errors[4], errors[4]
    assert errors[5] == "master tcp://127.0.0.1:9: no answer in 1 s"
    assert 0.9 < waited < 5, waited


def test_a_keyed_master_takes_the_clients_key_files_and_refuses_an_unlisted_key(client_venv, slabfarm_bin, tmp_path):
    def keygen(name):
        ok(run(slabfarm_bin, "keygen", tmp_path / name))
        return [l for l in (tmp_path / f"{name}.pub").read_text().splitlines() if l and not l.startswith("#")][0]

    pub = {n: keygen(n) for n in ("master", "w1", "alice", "eve")}
    authorized = tmp_path / "authorized"
    authorized.write_text(f"worker {pub['w1']} w1\nclient {pub['alice']} alice\n")
    master = Daemon(slabfarm_bin, "master", "--bind", "tcp://127.0.0.1:0", "--spool", tmp_path / "spool",
                    "--key", tmp_path / "master.key", "--authorized", authorized, "--output-root", tmp_path)
    worker = None
    try:
        endpoint = master.first_stdout_line()
        worker = Daemon(slabfarm_bin, "worker", "--master", endpoint, "--id", "w1", "--threads", 1,
                        "--cache", tmp_path / "cache", "--key", tmp_path / "w1.key", "--master-key", tmp_path / "master.pub")
        master.wait_for(lambda l: "worker w1 joined" in l, what="w1 joining")
        job = demo_job(tmp_path, "demo.toml", tmp_path / "keyed.psd")
        secret = [l.split()[1] for l in (tmp_path / "alice.key").read_text().splitlines() if l.startswith("secret ")][0]
        got = run_client(client_venv, ERRORS, f"""
            c = slabfarm.Client({endpoint!r}, key={str(tmp_path / "alice.key")!r}, master_key={str(tmp_path / "master.pub")!r})
            final = c.submit({str(job)!r}).wait(timeout=90)
            pair = slabfarm.Client({endpoint!r}, key=({pub['alice']!r}, {secret!r}), master_key={pub['master']!r})
            eve = slabfarm.Client({endpoint!r}, key={str(tmp_path / "eve.key")!r}, master_key={str(tmp_path / "master.pub")!r},
                                  timeout=1)
            print(json.dumps([final, [w["id"] for w in pair.workers()], error(eve.workers),
                              error(lambda: slabfarm.Client({endpoint!r}, key={str(tmp_path / "alice.key")!r}))]))
        """)
        final, workers, eve, half = got
        assert (final["state"], final["owner"]) == ("done", "alice"), final
        assert (tmp_path / "keyed.psd").exists()
        assert workers == ["w1"]
        assert eve == f"master {endpoint}: no answer in 1 s: the master may have refused this key"
        assert half == "key needs master_key (the master's .pub file)"
    finally:
        if worker:
            worker.stop()
        master.stop()


def test_the_oldest_dependencies_allowed_submit_and_list_workers(oldest_client_venv, farm, tmp_path):
    farm.start_master()
    farm.start_worker("w1")
    job = demo_job(tmp_path, "demo.toml", tmp_path / "old.psd")
    got = run_client(oldest_client_venv, f"""
        import google.protobuf, zmq
        c = slabfarm.Client({farm.endpoint!r})
        print(json.dumps([google.protobuf.__version__, zmq.__version__, c.submit({str(job)!r}).wait(timeout=90)["state"],
                          [w["id"] for w in c.workers()]]))
    """)
    assert got == ["3.20.3", "24.0.1", "done", ["w1"]]


EVERY_KIND = """demo = true
output = "{output}"
workers = 0
[render]
width = 64
height = 36
subpixels = 2
filter = "gaussian:2.5"
frames = 1
fps = 12.5
shutter = 0.25
layers = ["diffuse", "coverage", "group_id"]
groups = "kind"
slab_rows = 12
seed = 7

[[shader]]
name = "glow"
params = {{ radius = 1.5, threshold = 0.5 }}

[[shader]]
name = "depth"
params = {{ near = 2, far = 20 }}
"""


def test_every_kind_of_setting_and_shader_parameters_render_as_the_clis(client_venv, farm, tmp_path):
    """Integers, floats, an integer frame, an array of layers, strings, width/height, and
    shaders with float and integer parameters: the job from Python and from the CLI give the
    same PSD byte for byte."""
    farm.start_master()
    farm.start_worker("w1")
    cli_job, py_job = tmp_path / "cli.toml", tmp_path / "py.toml"
    cli_job.write_text(EVERY_KIND.format(output=tmp_path / "cli.psd"))
    py_job.write_text(EVERY_KIND.format(output=tmp_path / "py.psd"))
    ok(farm.client("submit", cli_job, "--wait", timeout=120))
    got = run_client(client_venv, f"""
        c = slabfarm.Client({farm.endpoint!r})
        print(json.dumps(c.submit({str(py_job)!r}).wait(timeout=90)))
    """)
    assert got["state"] == "done", got
    assert got["outputs"] == [str(tmp_path / "py.psd")]
    assert (tmp_path / "py.psd").read_bytes() == (tmp_path / "cli.psd").read_bytes()


def test_a_wait_follows_the_job_across_a_master_killed_and_started_again(client_venv, farm, slabfarm_bin, tmp_path):
    """The job is journaled; the master is SIGKILLed while the Python client waits, and started
    again on its spool and endpoint: the wait's status requests, sent again while unanswered,
    reach the new master and the wait returns the job done there."""
    job = demo_job(tmp_path, "demo.toml", tmp_path / "restarted.psd")
    ok(run(slabfarm_bin, "render", "--job", job, "-o", tmp_path / "local.psd", "--workers", "0"))
    farm.start_master()  # no worker yet: the job waits queued
    endpoint = farm.endpoint
    script = (f"import json, slabfarm\nc = slabfarm.Client({endpoint!r})\nj = c.submit({str(job)!r})\n"
              "print(j.id, flush=True)\nprint(json.dumps(j.wait(timeout=90)))\n")
    waiting = subprocess.Popen([str(client_venv / "bin" / "python"), "-c", script], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    try:
        assert waiting.stdout.readline() == "j1\n", waiting.stderr.read() if waiting.poll() is not None else ""
        farm.master.proc.send_signal(signal.SIGKILL)
        farm.master.stop()
        time.sleep(1.0)  # the waiter's status requests go unanswered meanwhile
        farm.master = Daemon(slabfarm_bin, "master", "--bind", endpoint, "--spool", tmp_path / "spool",
                             "--output-root", tmp_path)
        assert farm.master.first_stdout_line() == endpoint
        farm.master.wait_for(lambda l: "journal: job j1 resumed" in l, what="j1 resumed")
        farm.start_worker("w1")
        out, err = waiting.communicate(timeout=120)
        assert waiting.returncode == 0, err
        final = json.loads(out.strip().splitlines()[-1])
        assert (final["id"], final["state"]) == ("j1", "done"), final
        assert (tmp_path / "restarted.psd").read_bytes() == (tmp_path / "local.psd").read_bytes()
    finally:
        if waiting.poll() is None:
            waiting.kill()
            waiting.communicate()


JOB_FILES = {
    "valid": 'demo = true\noutput = "x.psd"\n[render]\nsize = "64x36"\nlayers = []\nfps = 12.5\nframes = 3\n',
    "valid shaders": 'demo = true\noutput = "x.psd"\nworkers = 2\nshader_path = ["s"]\n[[shader]]\nname = "glow"\n'
                     'params = { radius = 1.5, on = true, n = 2, s = "x" }\n',
    "string for an integer": 'demo = true\n[render]\nsubpixels = "4"\n',
    "true for an integer": 'demo = true\n[render]\nsubpixels = true\n',
    "string for a number": 'demo = true\n[render]\nfps = "24"\n',
    "float frames": 'demo = true\n[render]\nframes = 1.5\n',
    "unknown render key": 'demo = true\n[render]\nsparkle = 1\n',
    "setting at the top": 'demo = true\nsubpixels = 2\n',
    "unknown top key": 'demo = true\ncolour = 2\n',
    "scene and demo": 'scene = "a.gltf"\ndemo = true\n',
    "demo not a boolean": 'demo = 1\n',
    "width after size": 'demo = true\n[render]\nsize = "64x36"\nwidth = 10\n',
    "size after height": 'demo = true\n[render]\nheight = 10\nsize = "64x36"\n',
    "layer not a string": 'demo = true\n[render]\nlayers = ["diffuse", 3]\n',
    "layer with a comma": 'demo = true\n[render]\nlayers = ["diffuse,uv"]\n',
    "shader name with a colon": 'demo = true\n[[shader]]\nname = "glow:radius=2"\n',
    "shader without a name": 'demo = true\n[[shader]]\nparams = { a = 1 }\n',
    "unknown shader key": 'demo = true\n[[shader]]\nname = "glow"\ncolour = 1\n',
    "shader parameter array": 'demo = true\n[[shader]]\nname = "glow"\nparams = { a = [1] }\n',
    "shader parameter comma": 'demo = true\n[[shader]]\nname = "glow"\nparams = { a = "1,2" }\n',
    "empty output": 'demo = true\noutput = ""\n',
    "negative workers": 'demo = true\nworkers = -1\n',
    "shader not tables": 'demo = true\nshader = 3\n',
    "scene not a string": 'scene = 3\n',
    "shader_path not a list": 'demo = true\nshader_path = "s"\n',
    "shader_path empty folder": 'demo = true\nshader_path = ["s", ""]\n',
    "syntax": 'demo = \n',
}


def test_the_job_file_reader_says_what_the_cli_says(client_venv, slabfarm_bin, tmp_path):
    """Each job file read by the package and by `slabfarm submit` (which reads the job before it
    connects): the same verdict, and for a refusal the same line but for the line numbers the
    C++ reader adds (tomllib gives none). A syntax error's wording is each TOML library's own."""
    paths = {}
    for i, (case, text) in enumerate(JOB_FILES.items()):
        paths[case] = tmp_path / f"job{i}.toml"
        paths[case].write_text(text)
    python = run_client(client_venv, f"""
        from slabfarm.job_file import read_job
        verdicts = {{}}
        for case, path in {json.dumps({c: str(p) for c, p in paths.items()})}.items():
            try:
                read_job(path)
                verdicts[case] = None
            except slabfarm.FarmError as e:
                verdicts[case] = str(e)
        print(json.dumps(verdicts))
    """)
    with ThreadPoolExecutor(4) as pool:
        clis = dict(zip(paths, pool.map(lambda p: run(slabfarm_bin, "submit", p, "--master", "tcp://127.0.0.1:9",
                                                          "--timeout", "0.2"), paths.values())))
    compared = 0
    for case, cli in clis.items():
        line = cli.stderr.strip().splitlines()[-1]
        if python[case] is None:
            assert cli.returncode == 1 and "no answer" in line, (case, cli.stderr)  # read, then no master
            continue
        assert cli.returncode == 2, (case, python[case], cli.stderr)
        said = re.sub(r" \(line \d+\)", "", re.sub(r"^slabfarm: error: (.*?):\d+: ", r"\1: ", line))
        if case != "syntax":
            assert python[case] == said, case
            compared += 1
    assert compared == len(JOB_FILES) - 3


def test_key_files_are_read_with_the_clis_rules(client_venv, slabfarm_bin, tmp_path):
    """Key files (docs/keys.md) given to the package and to `slabfarm submit --key --master-key`:
    the same verdict and the same line for each."""
    def pair(name):
        ok(run(slabfarm_bin, "keygen", tmp_path / name))
        lines = (tmp_path / f"{name}.key").read_text().splitlines()
        return {k: v for k, v in (l.split() for l in lines if l.startswith(("public ", "secret ")))}

    alice, bob = pair("alice"), pair("bob")
    files = {
        "secret only": f"secret {alice['secret']}\n",
        "public of another": f"public {bob['public']}\nsecret {alice['secret']}\n",
        "no secret": f"public {alice['public']}\n",
        "secret twice": f"secret {alice['secret']}\nsecret {alice['secret']}\n",
        "not z85": "# a comment\n\nsecret abc\n",
        "two pub keys": f"{alice['public']}\n{bob['public']}\n",
        "empty pub": "# nothing here\n",
        "commented pub": f"# the master\n\n{bob['public']}\n",
    }
    for name, text in files.items():
        (tmp_path / name.replace(" ", "-")).write_text(text)
    f = lambda name: str(tmp_path / name.replace(" ", "-"))  # noqa: E731
    pub, key = str(tmp_path / "bob.pub"), str(tmp_path / "alice.key")
    cases = {"valid": (key, pub), "pub as key": (pub, pub), "key as pub": (key, key),
             "missing": (str(tmp_path / "nothere.key"), pub), "secret only": (f("secret only"), f("commented pub")),
             **{name: (f(name), pub) for name in ("public of another", "no secret", "secret twice", "not z85")},
             **{name: (key, f(name)) for name in ("two pub keys", "empty pub")}}
    python = run_client(client_venv, f"""
        from slabfarm.curve_keys import client_keys
        verdicts = {{}}
        for case, (key, master) in {json.dumps(cases)}.items():
            try:
                client_keys(key, master)
                verdicts[case] = None
            except slabfarm.FarmError as e:
                verdicts[case] = str(e)
        print(json.dumps(verdicts))
    """)
    job = demo_job(tmp_path, "demo.toml", "x.psd")
    with ThreadPoolExecutor(4) as pool:
        clis = dict(zip(cases, pool.map(lambda km: run(slabfarm_bin, "submit", job, "--master", "tcp://127.0.0.1:9",
                                                       "--timeout", "0.2", "--key", km[0], "--master-key", km[1]),
                                        cases.values())))
    assert [c for c, v in python.items() if v is None] == ["valid", "secret only"], python
    for case, cli in clis.items():
        line = cli.stderr.strip().splitlines()[-1]
        if python[case] is None:
            assert cli.returncode == 1 and "no answer" in line, (case, cli.stderr)
        else:
            assert (cli.returncode, line) == (2, "slabfarm: error: " + python[case]), case


def test_a_scene_the_importer_refuses_fails_its_job_and_wait_returns_it(client_venv, farm, tmp_path):
    """The package reads no scene (the CLI loads it before uploading): a scene core refuses is
    uploaded, fails its job on the first slab with the worker's line, and wait returns that
    status rather than raising; the master and worker go on (a good job after it is done)."""
    empty = farm_conftest.meshless_scene(tmp_path)
    farm.start_master()
    farm.start_worker("w1")
    got = run_client(client_venv, f"""
        c = slabfarm.Client({farm.endpoint!r})
        failed = c.submit({str(job_file(tmp_path, "empty.toml", empty, str(tmp_path / "e.psd"), **SMALL))!r}).wait(timeout=60)
        good = c.submit({str(demo_job(tmp_path, "demo.toml", tmp_path / "good.psd"))!r}).wait(timeout=60)
        print(json.dumps([failed, good["state"]]))
    """)
    failed, good = got
    assert failed["state"] == "failed" and failed["error"].endswith("empty.gltf: no triangles to render"), failed
    assert "\n" not in failed["error"]
    assert good == "done"
