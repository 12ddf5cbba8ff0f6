"""The PSD opens right in editors (docs/editors.md): GIMP 2.10 and Krita 5.1 as readers, and
psd-tools' own compositing of the visible layers.

- psd-tools: composite(force=True) of the visible layers rebuilds the stored composite within
  2/255 mean (sRGB display values) at 8, 16 (sRGB and linear) and 32 bits, on the demo and on
  BoxTextured.gltf.
- GIMP and Krita at 8 and 16 bits: the picture each exports (GIMP flattened over white, Krita's
  PNG export) is the stored composite within 2/255 mean in sRGB display values (each side's
  ICC profile applied: ours, or sRGB when the file has none), and the layer tree they list
  (names, nesting, order, count; visibility) is ours (`slabfarm inspect --json`). The demo
  as `make demo` writes it and, for the tree, with `--groups kind`.
- 32 bits: what docs/editors.md says each editor does with our 32-bit file must hold; where
  an editor reads it, its picture is compared like the others.

Slow: one GIMP launch for every file (~10-20 s), two Krita launches per file (~4 s each, the
first in a fresh HOME ~30 s). A missing editor fails the tests, naming the setup step.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

import editors

BOX = Path("/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf")
SIZE = "160x90"
LIMIT = 2.0     # /255, mean over the picture


def _render(slabfarm_bin, out: Path, *args) -> Path:
    proc = subprocess.run([slabfarm_bin, "render", *args, "-o", str(out), "--size", SIZE],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, f"slabfarm render {' '.join(args)}: {proc.stderr}"
    return out


@pytest.fixture(scope="module")
def files(slabfarm_bin, tmp_path_factory) -> dict[str, Path]:
    assert BOX.exists(), f"{BOX} is missing: run scripts/setup (assimp-testmodels)"
    tmp = tmp_path_factory.mktemp("editors")
    out = {}
    for depth in (8, 16, 32):
        out[f"demo{depth}"] = _render(slabfarm_bin, tmp / f"demo{depth}.psd", "--demo",
                                      "--depth", str(depth))
        out[f"box{depth}"] = _render(slabfarm_bin, tmp / f"box{depth}.psd", str(BOX),
                                     "--depth", str(depth))
    out["groups8"] = _render(slabfarm_bin, tmp / "groups8.psd", "--demo", "--groups", "kind")
    # Linear 16-bit (docs/psd-profile.md): the passes, not Shade Color, make the picture.
    out["demo16lin"] = _render(slabfarm_bin, tmp / "demo16lin.psd", "--demo", "--depth", "16",
                               "--transfer", "linear")
    out["box16lin"] = _render(slabfarm_bin, tmp / "box16lin.psd", str(BOX), "--depth", "16",
                              "--transfer", "linear")
    return out


def _tool(fn, *args, **kw):
    try:
        return fn(*args, **kw)
    except editors.EditorMissing as e:
        pytest.fail(str(e), pytrace=False)


EDITOR_FILES = ["demo8", "demo16", "groups8", "demo32"]


@pytest.fixture(scope="module")
def gimp(files, tmp_path_factory) -> dict[str, editors.Export]:
    tmp = tmp_path_factory.mktemp("gimp")
    jobs = [(files[k], tmp / f"{k}.png") for k in EDITOR_FILES]
    runs = _tool(editors.gimp_export_many, jobs, tmp)
    return dict(zip(EDITOR_FILES, runs))


@pytest.fixture(scope="module")
def krita_home(tmp_path_factory) -> editors.KritaHome:
    return editors.KritaHome(tmp_path_factory.mktemp("krita-home"))


@pytest.fixture(scope="module")
def krita(files, krita_home, tmp_path_factory) -> dict[str, editors.Export]:
    tmp = tmp_path_factory.mktemp("krita")
    return {k: _tool(editors.krita_export, files[k], tmp / f"{k}.png", krita_home)
            for k in ("demo8", "demo16", "demo16lin", "groups8")}


# --- psd-tools ---------------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["demo8", "demo16", "demo16lin", "demo32", "box8", "box16",
                                  "box16lin", "box32"])
def test_psd_tools_rebuilds_the_stored_composite(files, name):
    values, display = editors.psd_tools_rebuild(files[name])
    assert display.mean <= LIMIT, (
        f"{name}: psd-tools' compositing of the visible layers differs from the stored "
        f"composite by {display} in sRGB display values (document values: {values}); "
        f"limit {LIMIT}/255 mean")


# --- GIMP and Krita at 8 and 16 bits -----------------------------------------------------------

def _check_picture(run: editors.Export, limit=LIMIT):
    assert run.ok, run.why()
    display, raw, note = editors.editor_vs_stored(run)
    assert display.mean <= limit, (
        f"{run.editor} shows {run.psd.name} {display} away from the stored composite "
        f"(sRGB display values; as raw values {raw}); limit {limit}/255 mean. {note}. "
        f"{run.editor} took {run.seconds:.1f} s")


def _check_tree(run: editors.Export, slabfarm_bin):
    assert run.ok, run.why()
    ours = editors.ours(slabfarm_bin, run.psd)
    got, want = editors.tree_names(run.tree), editors.tree_names(ours)
    assert len(got) == len(want) and got == want, (
        f"{run.editor} lists {len(got)} layers in {run.psd.name}, we wrote {len(want)}; "
        f"(depth, kind, name) top first:\n {run.editor}: {got}\n ours: {want}")
    vis = [(i.name, i.visible) for i in run.tree]
    assert vis == [(i.name, i.visible) for i in ours], \
        f"{run.editor}: visibility differs: {vis} vs ours {[(i.name, i.visible) for i in ours]}"


@pytest.mark.parametrize("name", ["demo8", "demo16"])
def test_gimp_shows_the_stored_composite(gimp, name):
    _check_picture(gimp[name])


@pytest.mark.parametrize("name", ["demo8", "demo16", "groups8"])
def test_gimp_lists_our_layers(gimp, slabfarm_bin, name):
    _check_tree(gimp[name], slabfarm_bin)


@pytest.mark.parametrize("name", ["demo8", "demo16", "demo16lin"])
def test_krita_shows_the_stored_composite(krita, name):
    _check_picture(krita[name])


@pytest.mark.parametrize("name", ["demo8", "demo16"])
def test_krita_lists_our_layers(krita, slabfarm_bin, name):
    _check_tree(krita[name], slabfarm_bin)


def test_krita_lists_our_groups(krita, slabfarm_bin):
    _check_tree(krita["groups8"], slabfarm_bin)


# --- 32 bits: as docs/editors.md says ----------------------------------------------------------

def test_gimp_32_bit_is_as_documented(gimp, slabfarm_bin):
    """GIMP 2.10 opens a 32-bit PSD as 32-bit *integer* ('u32 non-linear'): it lists the
    layers but shows garbage (docs/editors.md). A GIMP that loads it as float must show the
    stored composite."""
    run = gimp["demo32"]
    assert run.ok, run.why()
    _check_tree(run, slabfarm_bin)
    precision = run.info.get("precision")
    if precision == "u32 non-linear":
        version = _tool(editors.gimp_version)
        assert version.startswith("2.10."), (
            f"GIMP {version} still loads 32-bit PSDs as 32-bit integers: docs/editors.md "
            f"says this of GIMP 2.10 only")
        return
    assert precision in ("float linear", "float non-linear"), \
        f"GIMP loads the 32-bit PSD with precision {precision}"
    _check_picture(run)


def test_krita_32_bit_is_as_documented(files, krita_home, tmp_path):
    """Krita 5.1 refuses 32-bit PSDs at the header ("Channel depth incorrect: 32",
    docs/editors.md); a Krita that opens them must show the stored composite."""
    run = _tool(editors.krita_export, files["demo32"], tmp_path / "demo32.png", krita_home)
    if run.ok:
        _check_picture(run)
        return
    why = editors.krita_load_error(files["demo32"], krita_home)
    version = _tool(editors.krita_version)
    assert "Channel depth incorrect: 32" in why and version.startswith("5.1."), (
        f"Krita {version} could not open our 32-bit PSD, and not for the documented reason "
        f"(Krita 5.1's header check): {why or run.why()}")
