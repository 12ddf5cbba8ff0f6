"""The demo's PSD (`slabfarm render --demo`, 8-bit; `--layers default`, `--layers all` and
no --layers, which for the demo means all)
through the conformance suite's checks (tests/conformance/psd_checks.py, imported):

- check_structure: our own walker's profile checks (record layout, channels -1/0/1/2, luni
  and lyid blocks, Pascal names, blend keys, flags, the layer count's sign, resources);
- check_psd_tools_layers: psd-tools 1.26 sees the same tree, names, rectangles and pixels;
- check_oiio_file: OIIO 2.4 reads one subimage per record with the same names, origins and
  pixels, and the composite (un-matted) equal to what the file stores.

The expected document is built from the spec (names in LayerContent order, blend modes of
docs/layer-encoding.md) and, for what the spec leaves to the writer (pixels, rectangles,
opacity, visibility), from our walker's decode of the file: the checks then hold that the
readers agree with it and with each other.
"""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import psd_walk
from psd_checks import check_oiio_file, check_psd_tools_layers, check_structure
from psd_doc import Doc, Layer, open_psd_tools, to_samples, unmatte
from render_tools import ALL_LAYERS, BLEND_KEYS, DEFAULT_LAYERS, render

W, H = 128, 72


def _doc_from_file(wk: psd_walk.Walk, names: list[str]) -> Doc:
    recs = wk.records
    assert [r.unicode_name for r in recs] == names, \
        f"layers {[r.unicode_name for r in recs]}, expected {names}"
    layers = []
    for rec, name in zip(recs, names):
        assert rec.blend_key == BLEND_KEYS[name], f"{name}: blend {rec.blend_key!r}"
        rect = (rec.left, rec.top, rec.right, rec.bottom)
        pixels = psd_walk.decode_rgba(wk, rec) if rec.width * rec.height else None
        layers.append(Layer(name, rect, pixels, opacity=rec.opacity,
                            hidden=bool(rec.flags & 0x02),
                            blend={b"norm": "normal", b"mul ": "multiply",
                                   b"lddg": "linear-dodge"}[rec.blend_key]))
    stored = psd_walk.decode_composite(wk)
    has_alpha = wk.channels == 4
    if has_alpha:
        straight = unmatte(stored, wk.depth).transpose(2, 0, 1)
        composite = to_samples(straight, wk.depth)
        composite[3] = stored[3]
    else:
        composite = np.concatenate([stored, np.full((1, H, W), 255, np.uint8)])
    return Doc(W, H, wk.depth, layers, composite=composite, has_alpha=has_alpha)


# (--layers value or None for none given, the layers expected). `--demo` alone renders
# every layer (docs/render-settings.md: the demo's defaults are --layers all, --shutter 0.5)
# and, with neither --layers nor --shader given, the bundled glow's post-processed "Glow".
CASES = {"default": ("default", DEFAULT_LAYERS), "all": ("all", ALL_LAYERS),
         "demo-defaults": (None, ALL_LAYERS + ["Glow"])}


@pytest.mark.parametrize("case", list(CASES))
def test_demo_psd_passes_reader_checks(slabfarm_bin, tmp_path, case):
    layers, names = CASES[case]
    out = tmp_path / f"demo_{case}.psd"
    extra = [] if layers is None else ["--layers", layers]
    render(slabfarm_bin, None, out, "--size", f"{W}x{H}", *extra)
    wk = psd_walk.walk(out)
    assert (wk.width, wk.height, wk.depth, wk.version) == (W, H, 8, 1)
    doc = _doc_from_file(wk, names)
    check_structure(wk, doc)
    psd = open_psd_tools(out)
    check_psd_tools_layers(psd, doc)
    found = {l.name for l in psd.descendants()}
    assert set(names) <= found, f"psd-tools does not find {sorted(set(names) - found)}"
    check_oiio_file(out, doc)
    # The file's own reader decodes every channel without complaint.
    proc = subprocess.run([slabfarm_bin, "inspect", "--verify", str(out)], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    # Not a blank image: the demo shows something lit.
    assert doc.composite[:3].max() > 64, "the demo's composite is (nearly) black"


def test_groups_by_kind_are_psd_groups_for_psd_tools(slabfarm_bin, tmp_path):
    """--groups kind: the colour layers in a pass-through 'Shading' group, the data layers in
    'Data', as psd-tools reads them; the composite is the same image as without groups."""
    grouped, flat = tmp_path / "grouped.psd", tmp_path / "flat.psd"
    render(slabfarm_bin, None, grouped, "--size", f"{W}x{H}", "--groups", "kind")
    render(slabfarm_bin, None, flat, "--size", f"{W}x{H}")
    psd = open_psd_tools(grouped)
    top = list(psd)
    assert [l.name for l in top] == ["Shading", "Data", "Glow"]  # the demo's glow: not grouped
    assert [l.is_group() for l in top] == [True, True, False]
    assert [l.blend_mode.name for l in top] == ["PASS_THROUGH", "PASS_THROUGH", "LINEAR_DODGE"]
    colour = [n for n in ALL_LAYERS if n not in ("Coverage", "Group ID", "UV", "Pixel Mask", "Motion Blur")]
    assert [l.name for l in top[0]] == colour
    assert [l.name for l in top[1]] == ["Coverage", "Group ID", "UV", "Pixel Mask", "Motion Blur"]
    g, f = psd_walk.walk(grouped), psd_walk.walk(flat)
    assert np.array_equal(psd_walk.decode_composite(g), psd_walk.decode_composite(f))
