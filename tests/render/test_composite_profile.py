"""The composite is what the file shows, and the file says how its samples are encoded
(docs/psd-profile.md).

- The Proc phase's glow is in the stored composite: the demo rendered with and without the
  glow shader gives composites that differ exactly where the glow layer is non-zero (and the
  composite was not already at the top of the 8/16-bit range), at 8, 16 and 32 bits and in PSB;
  and there the composite is the editor's Linear Dodge of the glow onto the final image.
- Every file carries an ICC profile (image resource 1039), read by Little CMS through Pillow:
  sRGB for 8/16-bit sRGB documents, linear (gamma 1.0) with sRGB primaries for 32-bit and
  `--transfer linear` documents — checked against the sRGB formula by converting through it.
"""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image, ImageCms

import psd_walk
from render_tools import RenderedPsd, render

SIZE = "160x90"
MAX = {8: 255, 16: 65535}


def _psd(path):
    from psd_tools import PSDImage
    return PSDImage.open(path)


def _samples(psd: RenderedPsd, layer: str | None) -> np.ndarray:
    """A layer's colour (or the composite's) as stored: integers at 8/16 bits, float32 at 32."""
    if layer is None:
        raw = psd_walk.decode_composite(psd.walk)[:3].transpose(1, 2, 0)
        return raw.astype(np.float32) if psd.depth == 32 else raw.astype(np.int64)
    x = psd.rgb(layer)
    return x.astype(np.float32) if psd.depth == 32 else np.round(x * MAX[psd.depth]).astype(np.int64)


@pytest.fixture(scope="module")
def demo_pair(slabfarm_bin, tmp_path_factory):
    def pair(depth: int, fmt: str):
        tmp = tmp_path_factory.mktemp(f"glow{depth}{fmt}")
        base = ["--size", SIZE, "--depth", str(depth), "--format", fmt, "--layers", "all"]
        render(slabfarm_bin, None, tmp / "plain.psd", *base)
        render(slabfarm_bin, None, tmp / "glow.psd", *base, "--shader", "glow")
        return RenderedPsd(tmp / "plain.psd"), RenderedPsd(tmp / "glow.psd")
    return pair


@pytest.mark.parametrize("depth,fmt", [(8, "psd"), (16, "psd"), (32, "psd"), (8, "psb"), (16, "psb")])
def test_the_glow_is_in_the_composite_exactly_where_it_is_non_zero(demo_pair, depth, fmt):
    plain, glow = demo_pair(depth, fmt)
    g = _samples(glow, "Glow")
    final = _samples(glow, "Shade Color")  # the render's final image, before any Proc layer
    stored = _samples(glow, None)
    assert g.max() > 0, "the glow layer is empty: the test would prove nothing"
    # Linear Dodge of the glow onto the final image, on the stored samples, quantised once:
    # clamped to the range at 8/16 bits, unclamped float32 at 32 (docs/psd-profile.md).
    want = final + g if depth == 32 else np.minimum(final + g, MAX[depth])
    assert np.array_equal(stored, want), \
        f"composite off the Linear Dodge of the glow by up to {np.abs(stored - want).max()}"
    changes = want != final  # per sample: where the glow adds something that shows
    assert changes.sum() > 100, "the glow changes almost nothing: the test would prove nothing"
    # Against the render without the glow shader: the composites differ where the glow is
    # non-zero. Elsewhere they agree — exactly at 8 bits; at 16/32 adding a shader that reads
    # sub-pixels back changes the other layers' resolve order, by at most one 16-bit step or a
    # few float32 ulps (seen on every layer, Shade Color included, not only the composite).
    without = _samples(plain, None)
    off = np.abs(stored - without)[g == 0]
    limit = 0 if depth == 8 else (1 if depth == 16 else 1e-6)
    assert off.max() <= limit, f"{int((off > limit).sum())} samples changed where the glow is zero"
    assert (np.abs(stored - without)[changes] > limit).mean() > 0.5, "the glow is not in the composite"


def _profile(psd) -> ImageCms.ImageCmsProfile:
    data = psd.image_resources.get_data(1039)
    assert data is not None, "no ICC profile (image resource 1039)"
    return ImageCms.ImageCmsProfile(io.BytesIO(data))


def _through(profile, value: float) -> float:
    """A 16-bit-free check: one 8-bit grey sample converted from `profile` to lcms2's sRGB."""
    img = Image.new("RGB", (1, 1), (int(round(value * 255)),) * 3)
    out = ImageCms.profileToProfile(img, profile, ImageCms.createProfile("sRGB"),
                                    renderingIntent=ImageCms.Intent.RELATIVE_COLORIMETRIC)
    return out.getpixel((0, 0))[0] / 255.0


def _srgb_encode(x: float) -> float:
    return 12.92 * x if x <= 0.0031308 else 1.055 * x ** (1 / 2.4) - 0.055


@pytest.mark.parametrize("depth,transfer,linear", [(8, "srgb", False), (16, "srgb", False),
                                                    (16, "linear", True), (32, "srgb", True)])
def test_every_file_carries_the_profile_of_its_encoding(slabfarm_bin, tmp_path, depth, transfer, linear):
    out = tmp_path / "demo.psd"
    render(slabfarm_bin, None, out, "--size", "32x18", "--depth", str(depth), "--transfer", transfer)
    psd = _psd(out)
    prof = _profile(psd)
    assert prof.profile.xcolor_space.strip() == "RGB" and prof.profile.device_class.strip() == "mntr"
    name = ImageCms.getProfileDescription(prof).strip()
    assert name == ("Linear sRGB (gamma 1.0)" if linear else "sRGB IEC61966-2.1"), name
    for v in (0.2, 0.5, 0.8):
        want = _srgb_encode(v) if linear else v
        got = _through(prof, v)
        assert abs(got - want) <= 1.5 / 255, f"{name}: {v} -> {got}, sRGB formula says {want}"
    # sRGB primaries and D65 in both: lcms2's D50-adapted red colorant of sRGB.
    x, y, _ = prof.profile.red_colorant[1]
    assert abs(x - 0.6484) < 2e-3 and abs(y - 0.3309) < 2e-3, (x, y)
    # Shade Color shows the picture in sRGB documents; in linear ones the passes do.
    shade = next(l for l in psd if l.name == "Shade Color")
    assert shade.visible == (not linear)
