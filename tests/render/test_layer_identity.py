"""The layer identity (ground truth 8 of docs/testing-render.md; docs/rendering.md,
docs/psd-output.md) on whole renders.

For every pixel of a linear 32-bit, S = 1, box render (a pixel is then exactly one
sub-pixel sample, so the product Diffuse * Lights is not smeared by the filter):
  Diffuse * Lights + Luminance + Specular + Ambient + Reflection + Reflection Bitmap
  + Refraction + Transparency + Fog  ==  Shade Color  ==  the PSD composite,
and Photoshop's way of compositing the visible layers by their blend modes (normal,
multiply, linear dodge: additive and unclamped in a 32-bit document) gives the composite too.
Scenes: the built-in demo and rich_scene (fog, two transparency passes, glass, a mirror,
an emitter, a spot and a point light, ambient, environment).
"""

from __future__ import annotations

import numpy as np
import pytest

import scenes
from render_tools import (ADDITIVE_LAYERS, ALL_LAYERS, COLOUR_LAYERS, RenderedPsd, linear32,
                          render)

SIZE = (160, 90)
REL, ABS = 1e-5, 1e-6   # float32 sums of ~10 terms: a few ulps, far below 1e-5 relative


def _close(got, want):
    return np.abs(got - want) <= REL * np.abs(want) + ABS


@pytest.fixture(scope="module", params=["demo", "rich"])
def rendered(request, slabfarm_bin, tmp_path_factory) -> RenderedPsd:
    tmp = tmp_path_factory.mktemp(request.param)
    out = tmp / f"{request.param}.psd"
    scene = None if request.param == "demo" else scenes.rich_scene().write(tmp / "rich.gltf")
    render(slabfarm_bin, scene, out, *linear32(SIZE))
    return RenderedPsd(out)


def _report(bad, got, want, what):
    idx = np.argwhere(bad)[:3]
    return (f"{what}: {int(bad.sum())} samples off, first at (y, x, c) "
            f"{[tuple(int(v) for v in i) for i in idx]}: got {[got[tuple(i)] for i in idx]}, "
            f"want {[want[tuple(i)] for i in idx]}")


def test_every_standard_layer_is_written(rendered):
    assert rendered.names == ALL_LAYERS
    for name in COLOUR_LAYERS:
        a = rendered.layer(name)[..., 3]
        assert np.all(a == 1), f"{name}: colour layers must be opaque (alpha 1) everywhere"


def test_layers_add_up_to_shade_color(rendered):
    total = rendered.rgb("Diffuse") * rendered.rgb("Lights")
    for name in ADDITIVE_LAYERS:
        total = total + rendered.rgb(name)
    final = rendered.rgb("Shade Color")
    assert np.isfinite(final).all()
    assert final.max() > 0.05, "the final image is black: the test would prove nothing"
    bad = ~_close(total, final)
    assert not bad.any(), _report(bad, total, final, "sum of the layers vs Shade Color")
    # Not a vacuous identity: rich_scene is built so that every term shows somewhere in the
    # first pass (the lamp and the glass box are not behind the sheets); the demo is
    # whatever it is, but must use several.
    terms = ["Lights", *ADDITIVE_LAYERS]
    used = [n for n in terms if np.abs(rendered.rgb(n)).max() > 1e-3]
    if rendered.path.stem == "rich":
        assert used == terms, f"rich scene: {sorted(set(terms) - set(used))} are all zero"
    assert len(used) >= 3, f"only {used} are non-zero"


def test_composite_is_shade_color(rendered):
    colour, alpha = rendered.composite()
    final = rendered.rgb("Shade Color")
    shown = alpha > 0
    assert shown.mean() > 0.5, "composite mostly transparent"
    # The composite is stored matted over white (docs/psd-format.md §5); un-matting in float64
    # adds at most a float32 rounding of the stored sample divided by alpha.
    tol = REL * np.maximum(np.abs(final), 1.0) / np.maximum(alpha, 1e-9)[..., None] + ABS
    bad = (np.abs(colour - final) > tol) & shown[..., None]
    assert not bad.any(), _report(bad, colour, final, "composite vs Shade Color")


def _blend(mode: bytes, cb, cs):
    if mode == b"norm":
        return cs
    if mode == b"mul ":
        return cb * cs
    if mode == b"lddg":
        return cb + cs      # 32-bit documents: linear dodge adds, unclamped
    raise AssertionError(f"unexpected blend mode {mode!r} on a visible layer")


def test_photoshop_composite_of_visible_layers(rendered):
    """W3C/Photoshop separable compositing of the visible layers, bottom first:
    a_o = a_s + a_b (1 - a_s); C_o a_o = a_s (1 - a_b) C_s + a_s a_b B(C_b, C_s)
    + (1 - a_s) a_b C_b, with each layer's opacity folded into a_s."""
    h, w = rendered.height, rendered.width
    cb = np.zeros((h, w, 3))
    ab = np.zeros((h, w, 1))
    visible = []
    for layer in rendered.psd.descendants():
        if layer.is_group() or not layer.visible:
            continue
        visible.append(layer.name)
        px = rendered.layer(layer.name)
        cs, a_s = px[..., :3], px[..., 3:4] * (layer.opacity / 255.0)
        mode = layer.blend_mode.value
        ao = a_s + ab * (1 - a_s)
        premul = a_s * (1 - ab) * cs + a_s * ab * _blend(mode, cb, cs) + (1 - a_s) * ab * cb
        with np.errstate(invalid="ignore", divide="ignore"):
            cb = np.where(ao > 0, premul / np.maximum(ao, 1e-300), 0.0)
        ab = ao
    assert "Diffuse" in visible and "Lights" in visible, f"visible layers: {visible}"
    colour, alpha = rendered.composite()
    assert np.abs(ab[..., 0] - alpha).max() <= 1e-6, "visible layers' alpha != composite alpha"
    shown = alpha > 0
    tol = REL * np.maximum(np.abs(colour), 1.0) / np.maximum(alpha, 1e-9)[..., None] + ABS
    bad = (np.abs(cb - colour) > tol) & shown[..., None]
    assert not bad.any(), _report(bad, cb, colour,
                                  f"Photoshop composite of {visible} vs stored composite")
