"""Whether our frame and Cycles' frame show the same thing: both read into one form, compared.

A Frame is the image as linear light premultiplied by alpha (so over black), its alpha, and a
mask of the pixels where the model (not the ground, not the background) is seen:
- ours, from bench_render's PSD: the stored composite (docs/psd-format.md §5: sRGB samples, an
  opaque composite over black, or with alpha matted over white and un-matted here), alpha from
  the Coverage layer (grey = coverage), and the Group ID layer; the ground is the id seen at
  both bottom corners of the frame (the fitted camera keeps the model off them, so it must be
  the ground there), the model every other non-zero id;
- Cycles', from the multilayer EXR cycles_render.py wrote: Combined (linear, premultiplied) and
  IndexOB (the model's objects have pass index 1; Cycles writes the first sample's object).
Mean luminance is Rec. 709 Y of the linear colour over the whole frame. The PSD is read with
the conformance suite's walker (tests/conformance/psd_walk.py, numpy only), imported, not
copied. Pure functions of the files; no threads.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests" / "conformance"))

import psd_walk  # noqa: E402

REC709 = np.array([0.2126, 0.7152, 0.0722])


class FrameError(Exception):
    """A frame that cannot be read or does not have what the comparison needs."""


@dataclass
class Frame:
    linear: np.ndarray  # (H, W, 3) premultiplied linear colour
    alpha: np.ndarray   # (H, W) in [0, 1]
    model: np.ndarray   # (H, W) bool: the model is seen there

    @property
    def size(self) -> tuple[int, int]:
        return self.alpha.shape[1], self.alpha.shape[0]

    @property
    def mean_luminance(self) -> float:
        return float((self.linear @ REC709).mean())

    @property
    def model_luminance(self) -> float:
        """Mean luminance over the model's pixels (straight colour): the lit surface itself."""
        return float((self.linear @ REC709)[self.model].mean()) if self.model.any() else 0.0

    @property
    def model_coverage(self) -> float:
        return float(self.model.mean())

    @property
    def alpha_coverage(self) -> float:
        """Model and ground together: what is not background."""
        return float(self.alpha.mean())


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)


def _record(wk, name: str):
    for rec in wk.records:
        if (rec.unicode_name or rec.pascal_name.decode("latin-1")) == name:
            return rec
    raise FrameError(f"{wk.path}: no layer named {name!r}")


def _on_canvas(wk, rec) -> np.ndarray:
    """(H, W, 4) uint8 of an 8-bit record placed on the canvas (transparent outside its box)."""
    out = np.zeros((wk.height, wk.width, 4), np.uint8)
    if rec.width <= 0 or rec.height <= 0:
        return out
    px = psd_walk.decode_rgba(wk, rec).transpose(1, 2, 0)
    y0, x0 = max(rec.top, 0), max(rec.left, 0)
    y1, x1 = min(rec.bottom, wk.height), min(rec.right, wk.width)
    out[y0:y1, x0:x1] = px[y0 - rec.top:y1 - rec.top, x0 - rec.left:x1 - rec.left]
    return out


def read_ours(psd: Path) -> Frame:
    try:
        wk = psd_walk.walk(psd)
    except (OSError, psd_walk.WalkError) as e:
        raise FrameError(f"{psd}: {e}") from e
    if wk.depth != 8:
        raise FrameError(f"{psd}: {wk.depth}-bit document, expected bench_render's 8-bit one")
    s = psd_walk.decode_composite(wk).astype(np.float64) / 255.0
    if wk.channels == 4:
        a = s[3]
        with np.errstate(invalid="ignore", divide="ignore"):
            straight = np.where(a > 0, (s[:3] - (1 - a)) / a, 0.0)
        linear = srgb_to_linear(np.clip(straight, 0, 1)).transpose(1, 2, 0) * a[..., None]
    else:  # opaque: the background is black in it already
        linear = srgb_to_linear(s[:3]).transpose(1, 2, 0)
    a = _on_canvas(wk, _record(wk, "Coverage"))[..., 0] / 255.0

    ids = _on_canvas(wk, _record(wk, "Group ID"))
    corners = ids[-1, 0], ids[-1, -1]
    if corners[0][3] != 255 or not np.array_equal(corners[0], corners[1]):
        raise FrameError(f"{psd}: Group ID differs at the two bottom corners ({corners[0]}, {corners[1]}): "
                         "cannot tell the ground")
    ground = np.all(ids == corners[0], axis=-1)
    model = (ids[..., 3] > 0) & ~ground
    return Frame(linear, a, model)


def read_cycles(exr: Path) -> Frame:
    import OpenImageIO as oiio  # Debian's python3-openimageio (scripts/setup)
    image = oiio.ImageInput.open(str(exr))
    if image is None:
        raise FrameError(f"{exr}: {oiio.geterror()}")
    try:
        names = list(image.spec().channelnames)
        pixels = image.read_image(oiio.FLOAT)
    finally:
        image.close()
    if pixels is None:
        raise FrameError(f"{exr}: cannot read the pixels")

    def channel(name: str) -> np.ndarray:
        full = f"ViewLayer.{name}"
        if full not in names:
            raise FrameError(f"{exr}: no channel {full} (has {', '.join(names)})")
        return np.asarray(pixels[..., names.index(full)], np.float64)

    linear = np.stack([channel(f"Combined.{c}") for c in "RGB"], axis=-1)
    return Frame(linear, channel("Combined.A"), channel("IndexOB.X") >= 0.5)


def mask_agreement(a: Frame, b: Frame) -> float:
    """Intersection over union of the two model masks: 1 when the same pixels show the model."""
    union = np.count_nonzero(a.model | b.model)
    return np.count_nonzero(a.model & b.model) / union if union else 1.0


def write_png(frame: Frame, path: Path):
    """The frame as an 8-bit sRGB PNG with straight alpha, to look at beside Cycles' own."""
    import OpenImageIO as oiio
    with np.errstate(invalid="ignore", divide="ignore"):
        straight = np.where(frame.alpha[..., None] > 0, frame.linear / frame.alpha[..., None], 0.0)
    rgba = np.concatenate([linear_to_srgb(straight), frame.alpha[..., None]], axis=-1)
    w, h = frame.size
    out = oiio.ImageOutput.create(str(path))
    if out is None or not out.open(str(path), oiio.ImageSpec(w, h, 4, oiio.UINT8)):
        raise FrameError(f"{path}: cannot write ({oiio.geterror()})")
    written = out.write_image(np.ascontiguousarray(np.round(np.clip(rgba, 0, 1) * 255), np.uint8))
    error = out.geterror()
    out.close()
    if not written:
        raise FrameError(f"{path}: cannot write ({error})")
