"""Check 7 (docs/psd-format.md §8.5, §5): the composite, including half-transparent pixels,
whose colour the file stores matted over white and every reader un-mattes.

- the walker: stored = c * a + (1 - a) * max, exactly as docs/psd-format.md §5 writes it;
- psd-tools: composite() / numpy() return the stored image un-matted (1057 says the merged
  data is real) and composite(force=True), rendered from the layers, agrees within 3/255;
- OIIO 2.4: subimage 0 un-matted within 2/255 (at alpha >= 0.5).
Also the `slabfarm sample` document at 8/16/32 bits: psd-tools' rendering of its layers
against its stored composite.
"""

import subprocess

import numpy as np
import pytest

import psd_walk
from psd_checks import check_file, check_oiio_composite, check_psd_tools_layers
from psd_doc import (DTYPES, MAXV, Doc, Group, Layer, composite_tolerance, oiio_subimages,
                     open_psd_tools, over, place, psd_tools_tree, strict_numpy, to_samples,
                     to_unit)

W, H = 8, 6


def _layered_doc(depth: int, layout=None) -> Doc:
    """Normal layers only, so the composite can be computed here with plain 'over'."""
    m = MAXV[depth]
    dt = DTYPES[depth]
    base = np.zeros((4, 4, 6), dt)
    base[0], base[1], base[2], base[3] = to_samples(0.2, depth), to_samples(0.6, depth), \
        to_samples(0.4, depth), m
    base[3, 0, 0] = 0                       # a hole: composite alpha 0 there
    top = np.zeros((4, 3, 3), dt)
    top[0], top[1], top[2] = to_samples(100 / 255, depth), to_samples(1.0, depth), 0
    top[3] = to_samples(128 / 255, depth)   # half transparent
    glass = np.zeros((4, 2, 2), dt)
    glass[:3] = to_samples(0.9, depth)
    glass[3] = to_samples(64 / 255, depth)
    layers = [Layer("base", (1, 1, 7, 5), base), Layer("top", (4, 3, 7, 6), top),
              Group("g", [Layer("glass", (0, 0, 2, 2), glass)])]
    canvas = np.zeros((H, W, 4))
    for l in (layers[0], layers[1], layers[2].children[0]):
        canvas = over(canvas, place(W, H, l, depth))
    comp = to_samples(canvas.transpose(2, 0, 1), depth)
    return Doc(W, H, depth, layers, composite=comp, layout=layout)


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_composite_is_white_matted(psdgen, depth):
    doc = _layered_doc(depth)
    wk = check_file(psdgen(doc), doc)          # the whole composite, un-matted, in tolerance
    stored = psd_walk.decode_composite(wk)
    src = doc.composite_planes()
    y, x = 5, 5                                # under "top" only: alpha 128/255
    a = to_unit(src[3, y, x], depth)
    assert 0.4 < a < 0.6
    for c in range(3):
        want = to_unit(src[c, y, x], depth) * a + (1 - a)
        assert abs(to_unit(stored[c, y, x], depth) - want) <= 0.5 / MAXV[depth] + 1e-6, \
            f"channel {c}: stored {stored[c, y, x]}, matted over white {want * MAXV[depth]}"
    # Fully transparent composite pixels: white (a = 0), also outside every layer.
    assert src[3, 0, 7] == 0 and all(stored[c, 0, 7] == MAXV[depth] for c in range(3))


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_composite_psd_tools(psdgen, depth):
    doc = _layered_doc(depth)
    psd = open_psd_tools(psdgen(doc))
    check_psd_tools_layers(psd, doc)
    src = to_unit(doc.composite_planes(), depth).transpose(1, 2, 0)
    a = src[..., 3]
    got = strict_numpy(psd)                    # the stored composite, un-matted
    assert got.shape == (H, W, 4)
    assert np.abs(got[..., 3] - a).max() <= 0.5 / MAXV[depth] + 1e-6
    diff = np.abs(got[..., :3] - src[..., :3]).max(axis=-1)
    bad = (a > 0) & (diff > composite_tolerance(depth, a))
    assert not bad.any(), f"psd-tools composite off at {np.argwhere(bad)[:3]}"
    # The half-transparent pixel by itself (docs/psd-format.md §5: without the matte it read 0).
    assert abs(got[5, 5, 0] * 255 - 100) <= 2, got[5, 5]
    # psd-tools' own rendering of the layers agrees within 3/255 (8-bit PIL output).
    stored8 = np.asarray(psd.composite(), np.float64)
    forced8 = np.asarray(psd.composite(force=True), np.float64)
    assert stored8.shape == forced8.shape == (H, W, 4)
    assert np.abs(stored8[..., 3] - forced8[..., 3]).max() <= 3
    shown = (a > 0)[..., None].repeat(3, -1)
    assert np.abs(stored8[..., :3] - forced8[..., :3])[shown].max() <= 3


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_composite_oiio(psdgen, depth):
    doc = _layered_doc(depth, layout="in-section")
    sub = oiio_subimages(psdgen(doc))[0]
    check_oiio_composite(sub, doc)
    assert abs(to_unit(sub["pixels"][5, 5, 0], depth) * 255 - 100) <= 2


def test_opaque_composite_has_no_alpha(psdgen):
    """Without alpha: 3 header channels, positive count, no matte; readers give RGB."""
    doc = _layered_doc(8)
    doc.has_alpha = False
    doc.composite[3] = 255
    wk = check_file(psdgen(doc), doc)
    assert wk.channels == 3 and wk.layer_info.count > 0
    sub = oiio_subimages(wk.path)[0]
    check_oiio_composite(sub, doc)
    assert open_psd_tools(wk.path).composite().mode == "RGB"


# --- the built-in sample document ---------------------------------------------------------

SAMPLE_TREE = [(0, "pixel", "diffuse"), (0, "group", "shading"), (1, "pixel", "lights"),
               (1, "pixel", "specular"), (0, "pixel", "notes — hidden"),
               (0, "pixel", "veil ü漢"), (0, "pixel", "empty")]


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_sample_document(slabfarm_bin, tmp_path, depth):
    path = tmp_path / f"sample{depth}.psd"
    proc = subprocess.run([slabfarm_bin, "sample", str(path), "--size", "64", "--depth",
                           str(depth)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    wk = psd_walk.walk(path)
    assert (wk.width, wk.height, wk.depth, wk.version) == (64, 64, depth, 1)
    assert wk.layer_info.source == ("section" if depth == 8 else f"Lr{depth}")
    psd = open_psd_tools(path)
    assert psd_tools_tree(psd) == SAMPLE_TREE
    props = {l.name: (l.blend_mode.name, l.opacity, l.visible) for l in psd.descendants()}
    assert props["lights"][0] == "MULTIPLY" and props["specular"][0] == "LINEAR_DODGE"
    assert props["shading"][0] == "PASS_THROUGH" and props["veil ü漢"][1] == 128
    assert props["notes — hidden"][2] is False
    stored = np.asarray(psd.composite(), np.int32)
    forced = np.asarray(psd.composite(force=True), np.int32)
    assert stored.shape == forced.shape == (64, 64, 4)
    diff = np.abs(stored - forced)
    assert diff.max() <= 3, (f"psd-tools' rendering of the sample layers differs from its "
                             f"stored composite by {diff.max()}/255 at "
                             f"{np.unravel_index(diff.argmax(), diff.shape)}")
    # Not a blank or layer-independent image: the veil (white, 50 %, alpha ramping to 1 at
    # the right) lifts the bottom-right corner to at least half white, and the hidden red
    # 'notes' checkerboard (top left) must not show.
    assert stored[63, 63, :3].min() >= 127, stored[63, 63]
    assert forced[63, 63, :3].min() >= 127, forced[63, 63]
    notes = stored[0:8, 8:16, :3].astype(int)    # a red square of the hidden checkerboard
    assert (notes[..., 0] - notes[..., 1]).max() < 80, "hidden 'notes' layer shows"
