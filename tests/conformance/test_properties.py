"""Checks 4 and 5 (docs/psd-format.md §8.3): every blend key, pass-through on groups, opacity,
hidden, clipping, as psd-tools 1.26 reports them; the stored bytes checked by the walker as
well.

OIIO 2.4 exposes none of these properties (docs/psd-format.md §6), so there is nothing to read
there.
"""

import pytest
from psd_tools.constants import BlendMode

import psd_walk
from psd_checks import check_file
from psd_doc import BLEND_MODES, Doc, Group, Layer, blend_enum, file_records, open_psd_tools


def _blend_doc(depth: int) -> Doc:
    layers = [Layer(f"L {name}", (i % 9, i // 9, i % 9 + 2, i // 9 + 2),
                    constant=(0.2 + 0.02 * i, 0.5, 0.8 - 0.02 * i, 0.75), blend=name)
              for i, (name, _key, _enum) in enumerate(BLEND_MODES)]
    # Keys given as four-character codes (psdgen parses both forms); trailing space trimmed.
    layers.append(Layer("L key mul", (0, 0, 1, 1), constant=(1, 1, 1, 1), blend="mul"))
    layers.append(Group("G default", [Layer("in default", (0, 0, 1, 1))]))
    layers.append(Group("G pass", [Layer("in pass", (0, 0, 1, 1))], blend="pass"))
    layers.append(Group("G multiply", [Layer("in mul", (0, 0, 1, 1))], blend="multiply"))
    layers.append(Group("G dissolve", [Group("G nested screen", [], blend="scrn")],
                        blend="diss"))
    return Doc(12, 4, depth, layers, layout="in-section" if depth != 8 else None)


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_all_blend_keys(psdgen, depth):
    doc = _blend_doc(depth)
    path = psdgen(doc)
    check_file(path, doc)   # the record keys, lsct keys and 'norm' on pass-through records
    psd = open_psd_tools(path)
    got = {l.name: l.blend_mode for l in psd.descendants()}
    for name, key, enum in BLEND_MODES:
        assert got[f"L {name}"] == BlendMode[enum], f"{name}: {got[f'L {name}']}"
        assert BlendMode[enum].value == key.encode()
    assert len({got[f"L {n}"] for n, _k, _e in BLEND_MODES}) == 27
    assert got["L key mul"] == BlendMode.MULTIPLY
    assert got["G default"] == BlendMode.PASS_THROUGH
    assert got["G pass"] == BlendMode.PASS_THROUGH
    assert got["G multiply"] == BlendMode.MULTIPLY
    assert got["G dissolve"] == BlendMode.DISSOLVE
    assert got["G nested screen"] == BlendMode.SCREEN
    for name in ("G default", "G pass", "G multiply"):
        g = next(l for l in psd.descendants() if l.name == name)
        assert g.blend_mode == blend_enum(
            {"G default": None, "G pass": "pass", "G multiply": "multiply"}[name], group=True)


def test_pass_through_record_key_is_norm(psdgen):
    """Photoshop keeps pass-through in 'lsct' and 'norm' in the record (docs/psd-format.md §3.6)."""
    doc = _blend_doc(8)
    wk = psd_walk.walk(psdgen(doc))
    by_name = {rec.unicode_name: rec for rec, (kind, _s) in
               zip(wk.records, file_records(doc.layers)) if kind == "folder"}
    assert by_name["G pass"].blend_key == b"norm" and by_name["G pass"].section_blend == b"pass"
    assert by_name["G multiply"].blend_key == b"mul " and \
        by_name["G multiply"].section_blend == b"mul "


def test_unknown_blend_is_refused(psdgen):
    doc = Doc(4, 4, 8, [Layer("bad", (0, 0, 1, 1), blend="nope")])
    proc, target = psdgen.run(doc)
    assert proc.returncode != 0 and "nope" in proc.stderr and not target.exists()
    # pass-through is for groups only (docs/psd-format.md §3.2).
    doc = Doc(4, 4, 8, [Layer("layer pass", (0, 0, 1, 1), blend="pass")])
    proc, target = psdgen.run(doc, "pass")
    assert proc.returncode != 0 and "layer pass" in proc.stderr and not target.exists()


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_opacity_hidden_clipping(psdgen, depth):
    layers = [
        Layer("base", (0, 0, 6, 6), constant=(0.5, 0.5, 0.5, 1)),
        Layer("half", (1, 1, 5, 5), constant=(1, 0, 0, 1), opacity=128),
        Layer("clip", (2, 2, 4, 4), constant=(0, 1, 0, 1), clipped=True, opacity=0),
        Layer("hidden", (0, 0, 2, 2), constant=(0, 0, 1, 1), hidden=True, opacity=1),
        Layer("hidden empty", (0, 0, 0, 0), hidden=True),
        Group("hidden group", [Layer("child of hidden", (0, 0, 1, 1))], hidden=True,
              opacity=64),
        Group("closed group", [Layer("visible child", (5, 5, 6, 6), opacity=254)],
              closed=True, opacity=200),
    ]
    doc = Doc(6, 6, depth, layers, layout="in-section" if depth != 8 else None)
    path = psdgen(doc)
    check_file(path, doc)   # opacity bytes, flags 0x02/0x08/0x18, clipping byte
    psd = open_psd_tools(path)
    got = {l.name: l for l in psd.descendants()}
    expect = {  # name: (opacity, visible, clipping)
        "base": (255, True, False), "half": (128, True, False), "clip": (0, True, True),
        "hidden": (1, False, False), "hidden empty": (255, False, False),
        "hidden group": (64, False, False), "child of hidden": (255, True, False),
        "closed group": (200, True, False), "visible child": (254, True, False)}
    for name, (opacity, visible, clipping) in expect.items():
        l = got[name]
        assert (l.opacity, l.visible, bool(l.clipping)) == (opacity, visible, clipping), \
            f"{name}: opacity {l.opacity}, visible {l.visible}, clipping {l.clipping}"
    # A visible layer inside a hidden group is not shown: psd-tools' is_visible() says so.
    assert not got["child of hidden"].is_visible() and got["visible child"].is_visible()
    assert got["half"].bbox == (1, 1, 5, 5) and got["clip"].bbox == (2, 2, 4, 4)
