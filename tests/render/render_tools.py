"""Running `slabfarm render` and reading what it wrote, for the end-to-end render tests.

render() runs the command (one stderr line on failure is shown in the assertion);
RenderedPsd reads a written PSD: layers by name through psd-tools (which reads 32-bit
documents exactly: the conformance suite holds it), placed on the canvas as float64 (H, W, 4),
and the composite through the conformance suite's own walker, un-matted in float64.
OrthoDown is a camera looking straight down whose pixel centres map to known world points.
"""

from __future__ import annotations

import subprocess
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "conformance"))

import psd_walk  # noqa: E402  (the conformance suite's walker, imported, not copied)

from gltf_writer import LOOK_DOWN, Gltf  # noqa: E402

RENDER_TIMEOUT = 180  # seconds; the scenes here are tiny, a hang must not stall the suite

# Standard layer names in LayerContent order (docs/layer-encoding.md).
COLOUR_LAYERS = ["Diffuse", "Lights", "Luminance", "Specular", "Ambient", "Reflection",
                 "Reflection Bitmap", "Refraction", "Transparency", "Fog", "Shade Color"]
DATA_LAYERS = ["Coverage", "Group ID", "UV", "Pixel Mask", "Motion Blur"]
ALL_LAYERS = COLOUR_LAYERS + DATA_LAYERS
DEFAULT_LAYERS = COLOUR_LAYERS + ["Coverage"]
# The layers whose sum, with Diffuse * Lights, is the final colour (docs/rendering.md).
ADDITIVE_LAYERS = ["Luminance", "Specular", "Ambient", "Reflection", "Reflection Bitmap",
                   "Refraction", "Transparency", "Fog"]
BLEND_KEYS = {"Diffuse": b"norm", "Lights": b"mul ", "Shade Color": b"norm", "Glow": b"lddg",
              **{n: b"lddg" for n in ADDITIVE_LAYERS}, **{n: b"norm" for n in DATA_LAYERS}}


def render(slabfarm_bin: str, scene, out: Path, *options, expect_ok: bool = True,
           timeout: float = RENDER_TIMEOUT) -> subprocess.CompletedProcess:
    """slabfarm render SCENE -o OUT OPTIONS...; scene None means --demo."""
    args = [slabfarm_bin, "render"]
    args += ["--demo"] if scene is None else [str(scene)]
    args += ["-o", str(out), *map(str, options)]
    proc = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode >= 0, f"killed by signal {-proc.returncode}: {args}\n{proc.stderr}"
    if expect_ok:
        assert proc.returncode == 0, (f"render failed ({proc.returncode}): "
                                      f"{' '.join(args)}\n{proc.stderr}")
        assert out.is_file(), f"render exited 0 but wrote no {out}"
    return proc


def linear32(size: tuple[int, int], *more, subpixels: int = 1) -> list:
    """Options for a linear 32-bit render with every layer, box filter, S = 1 unless asked
    (at S = 1 a pixel is exactly its one sample)."""
    return ["--size", f"{size[0]}x{size[1]}", "--depth", "32", "--layers", "all",
            "--subpixels", str(subpixels), "--filter", "box", *more]


class RenderedPsd:
    def __init__(self, path: Path):
        from psd_tools import PSDImage
        from psd_tools.compression import PSDDecompressionWarning
        self.path = Path(path)
        with warnings.catch_warnings():
            warnings.simplefilter("error", PSDDecompressionWarning)
            self.psd = PSDImage.open(self.path)
        self.width, self.height, self.depth = self.psd.width, self.psd.height, self.psd.depth
        self._layers = {}
        for layer in self.psd.descendants():
            if layer.is_group():
                continue
            assert layer.name not in self._layers, f"{path}: two layers named {layer.name!r}"
            self._layers[layer.name] = layer
        self._walk = None

    @property
    def names(self) -> list[str]:
        return [l.name for l in self.psd.descendants() if not l.is_group()]

    def record(self, name: str):
        return self._layers[name]

    def layer(self, name: str) -> np.ndarray:
        """(H, W, 4) float64 on the canvas: raw values at 32 bits, 0..1 at 8/16."""
        from psd_tools.compression import PSDDecompressionWarning
        assert name in self._layers, f"{self.path}: no layer {name!r}; has {self.names}"
        layer = self._layers[name]
        out = np.zeros((self.height, self.width, 4))
        if not layer.has_pixels():
            return out
        with warnings.catch_warnings():
            warnings.simplefilter("error", PSDDecompressionWarning)
            px = np.asarray(layer.numpy(), np.float64)
        if px.shape[-1] == 3:
            px = np.concatenate([px, np.ones(px.shape[:2] + (1,))], axis=-1)
        l, t, r, b = layer.bbox
        x0, y0, x1, y1 = max(l, 0), max(t, 0), min(r, self.width), min(b, self.height)
        out[y0:y1, x0:x1] = px[y0 - t:y1 - t, x0 - l:x1 - l]
        return out

    def rgb(self, name: str) -> np.ndarray:
        return self.layer(name)[..., :3]

    @property
    def walk(self) -> psd_walk.Walk:
        if self._walk is None:
            self._walk = psd_walk.walk(self.path)
        return self._walk

    def composite(self) -> tuple[np.ndarray, np.ndarray]:
        """(colour (H, W, 3), alpha (H, W)) of the merged image, straight, float64: stored
        samples un-matted from white (docs/psd-format.md §5) where alpha > 0, 0 elsewhere."""
        wk = self.walk
        s = psd_walk.decode_composite(wk).astype(np.float64)
        if wk.depth != 32:
            s /= 255.0 if wk.depth == 8 else 65535.0
        if wk.channels == 3:
            return s.transpose(1, 2, 0), np.ones((wk.height, wk.width))
        a = s[3]
        with np.errstate(invalid="ignore", divide="ignore"):
            c = np.where(a > 0, (s[:3] - (1 - a)) / a, 0.0)
        return c.transpose(1, 2, 0), a


@dataclass
class OrthoDown:
    """An orthographic camera looking straight down (-Y) from `height`, image up = world -Z,
    showing pixel_size world units per pixel. Pixel (i, j) (column, row) has its centre over
    world x = x0 + (i + 0.5) * pixel_size, z = z0 + (j + 0.5) * pixel_size, where (x0, z0) is
    the world point under the image's top-left corner (camera_rays.h: ymag is the half
    height, the half width follows the image aspect)."""
    width: int
    height_px: int
    pixel_size: float
    center: tuple[float, float] = (0.0, 0.0)
    height: float = 10.0

    @property
    def x0(self) -> float:
        return self.center[0] - self.width * self.pixel_size / 2

    @property
    def z0(self) -> float:
        return self.center[1] - self.height_px * self.pixel_size / 2

    def xs(self) -> np.ndarray:
        return self.x0 + (np.arange(self.width) + 0.5) * self.pixel_size

    def zs(self) -> np.ndarray:
        return self.z0 + (np.arange(self.height_px) + 0.5) * self.pixel_size

    def add_to(self, g: Gltf, znear: float = 0.01, zfar: float = 100.0) -> int:
        half_w = self.width * self.pixel_size / 2
        half_h = self.height_px * self.pixel_size / 2
        cam = g.orthographic(half_w, half_h, znear, zfar, name="ortho down")
        return g.node("camera", camera=cam, rotation=LOOK_DOWN,
                      translation=(self.center[0], self.height, self.center[1]))

    @property
    def size(self) -> tuple[int, int]:
        return self.width, self.height_px
