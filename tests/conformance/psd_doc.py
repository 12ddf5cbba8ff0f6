"""Document model and reader helpers for the PSD conformance suite.

Build a document from numpy arrays, write it with psdgen (tests/tools/psdgen.cpp), read it
back with psd-tools and OIIO.

A document is described with the Doc / Layer / Group classes below; the numpy planes stay
on the objects, so every test compares what readers return against the sources it made,
never against another output of the writer.

Environment: PSDGEN_BIN (required: the suite fails, it does not skip, without it),
SLABFARM_BIN, CONVERT_BIN (ImageMagick 6, /usr/bin/convert; identify is looked up beside
it).
"""

from __future__ import annotations

import json
import subprocess
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

DTYPES = {8: np.uint8, 16: np.uint16, 32: np.float32}
MAXV = {8: 255.0, 16: 65535.0, 32: 1.0}

# The 27 layer blend modes and their keys (docs/psd-format.md §3.2), psd-tools' enum names
# alongside.
BLEND_MODES = [
    ("normal", "norm", "NORMAL"), ("dissolve", "diss", "DISSOLVE"),
    ("darken", "dark", "DARKEN"), ("multiply", "mul ", "MULTIPLY"),
    ("color-burn", "idiv", "COLOR_BURN"), ("linear-burn", "lbrn", "LINEAR_BURN"),
    ("darker-color", "dkCl", "DARKER_COLOR"), ("lighten", "lite", "LIGHTEN"),
    ("screen", "scrn", "SCREEN"), ("color-dodge", "div ", "COLOR_DODGE"),
    ("linear-dodge", "lddg", "LINEAR_DODGE"), ("lighter-color", "lgCl", "LIGHTER_COLOR"),
    ("overlay", "over", "OVERLAY"), ("soft-light", "sLit", "SOFT_LIGHT"),
    ("hard-light", "hLit", "HARD_LIGHT"), ("vivid-light", "vLit", "VIVID_LIGHT"),
    ("linear-light", "lLit", "LINEAR_LIGHT"), ("pin-light", "pLit", "PIN_LIGHT"),
    ("hard-mix", "hMix", "HARD_MIX"), ("difference", "diff", "DIFFERENCE"),
    ("exclusion", "smud", "EXCLUSION"), ("subtract", "fsub", "SUBTRACT"),
    ("divide", "fdiv", "DIVIDE"), ("hue", "hue ", "HUE"),
    ("saturation", "sat ", "SATURATION"), ("color", "colr", "COLOR"),
    ("luminosity", "lum ", "LUMINOSITY"),
]


# --- document model ---------------------------------------------------------------------

@dataclass
class Layer:
    name: str
    rect: tuple[int, int, int, int] = (0, 0, 0, 0)   # left, top, right, bottom (exclusive)
    pixels: np.ndarray | None = None   # (4, h, w) R, G, B, A in the document's dtype
    constant: tuple[float, float, float, float] | None = None
    blend: str | None = None
    opacity: int = 255
    hidden: bool = False
    clipped: bool = False
    id: int = 0
    input: str = "plane"
    block_rows: int | None = None

    is_group = False

    @property
    def width(self) -> int:
        return max(self.rect[2] - self.rect[0], 0)

    @property
    def height(self) -> int:
        return max(self.rect[3] - self.rect[1], 0)

    @property
    def empty(self) -> bool:
        return self.width == 0 or self.height == 0

    def planes(self, depth: int) -> np.ndarray:
        """(4, h, w) samples the layer holds, in the depth's native dtype."""
        if self.pixels is not None:
            return self.pixels
        c = self.constant if self.constant is not None else (0.0, 0.0, 0.0, 1.0)
        out = np.empty((4, self.height, self.width), DTYPES[depth])
        for i, v in enumerate(c):
            out[i] = constant_sample(v, depth)
        return out

    def spec(self, folder: Path, depth: int, tag: str) -> dict:
        d: dict = {"name": self.name, "rect": list(self.rect), "opacity": self.opacity,
                   "hidden": self.hidden, "clipped": self.clipped, "id": self.id,
                   "input": self.input}
        if self.blend is not None:
            d["blend"] = self.blend
        if self.block_rows is not None:
            d["block_rows"] = self.block_rows
        if self.pixels is not None:
            assert self.pixels.shape == (4, self.height, self.width), self.name
            assert self.pixels.dtype == DTYPES[depth], self.name
            fn = f"{tag}.bin"
            np.ascontiguousarray(self.pixels).astype(
                self.pixels.dtype.newbyteorder("<")).tofile(folder / fn)
            d["pixels"] = fn
        elif self.constant is not None:
            d["constant"] = list(self.constant)
        return d


@dataclass
class Group:
    name: str
    children: list = field(default_factory=list)
    blend: str | None = None   # None: the writer's default (pass-through)
    opacity: int = 255
    hidden: bool = False
    closed: bool = False
    id: int = 0

    is_group = True

    def spec(self, folder: Path, depth: int, tag: str) -> dict:
        d = {"name": self.name, "group": True, "closed": self.closed,
             "opacity": self.opacity, "hidden": self.hidden, "id": self.id,
             "children": [c.spec(folder, depth, f"{tag}_{i}")
                          for i, c in enumerate(self.children)]}
        if self.blend is not None:
            d["blend"] = self.blend
        return d


@dataclass
class Doc:
    width: int
    height: int
    depth: int = 8
    layers: list = field(default_factory=list)
    composite: np.ndarray | None = None   # (4, H, W) straight colour in the depth's dtype
    composite_constant: tuple | None = None
    has_alpha: bool = True
    format: str | None = None        # auto / psd / psb
    layout: str | None = None        # photoshop / in-section
    rle: bool | None = None
    oiio24_safe: bool | None = None
    composite_input: str = "plane"     # "encoded": psdgen mattes and pre-encodes the rows
    composite_block_rows: int | None = None

    def spec(self, folder: Path) -> dict:
        d: dict = {"width": self.width, "height": self.height, "depth": self.depth}
        for k, v in (("format", self.format), ("layout", self.layout), ("rle", self.rle),
                     ("oiio24_safe", self.oiio24_safe)):
            if v is not None:
                d[k] = v
        comp: dict = {"has_alpha": self.has_alpha, "input": self.composite_input}
        if self.composite_block_rows is not None:
            comp["block_rows"] = self.composite_block_rows
        if self.composite is not None:
            assert self.composite.shape == (4, self.height, self.width)
            assert self.composite.dtype == DTYPES[self.depth]
            np.ascontiguousarray(self.composite).astype(
                self.composite.dtype.newbyteorder("<")).tofile(folder / "composite.bin")
            comp["pixels"] = "composite.bin"
        elif self.composite_constant is not None:
            comp["constant"] = list(self.composite_constant)
        d["composite"] = comp
        d["layers"] = [l.spec(folder, self.depth, f"layer{i}")
                       for i, l in enumerate(self.layers)]
        return d

    def composite_planes(self) -> np.ndarray:
        if self.composite is not None:
            return self.composite
        c = self.composite_constant or (0.0, 0.0, 0.0, 1.0)
        out = np.empty((4, self.height, self.width), DTYPES[self.depth])
        for i, v in enumerate(c):
            out[i] = constant_sample(v, self.depth)
        return out


# --- helpers ------------------------------------------------------------------------------

def to_samples(values, depth: int) -> np.ndarray:
    """Floats 0..1 -> the depth's samples (rounded for integer depths)."""
    v = np.asarray(values, np.float64)
    if depth == 32:
        return v.astype(np.float32)
    return np.clip(np.rint(v * MAXV[depth]), 0, MAXV[depth]).astype(DTYPES[depth])


def constant_sample(value: float, depth: int):
    """The sample a constant channel value becomes: psdgen reads it as a float32 and the
    writer rounds float32(v) * max half up (quantize8/16 of psd_row_codec.h), so 0.3 at 8 bits is 77
    where float64 half-to-even rounding would give 76."""
    v = np.float32(value)
    if depth == 32:
        return v
    x = np.float32(np.clip(v, np.float32(0), np.float32(1)) * np.float32(MAXV[depth]))
    return DTYPES[depth](np.floor(np.float64(x) + 0.5))


def to_unit(samples, depth: int) -> np.ndarray:
    """Samples -> float64 0..1 (32-bit: as stored)."""
    return np.asarray(samples, np.float64) / MAXV[depth]


def random_planes(rng: np.random.Generator, depth: int, w: int, h: int,
                  alpha: str = "random") -> np.ndarray:
    """(4, h, w) random samples; alpha 'random' (with some 0 and max), 'opaque'."""
    if depth == 32:
        p = rng.random((4, h, w), dtype=np.float32)
        # Exercise values outside 0..1 and exact binary fractions in colour.
        p[0, ::3, ::2] *= 4.0
        p[1, ::5] = np.float32(0.1)
    else:
        p = rng.integers(0, int(MAXV[depth]) + 1, (4, h, w), dtype=np.int64).astype(
            DTYPES[depth])
    if alpha == "opaque":
        p[3] = MAXV[depth]
    else:
        p[3].flat[::7] = 0
        p[3].flat[3::11] = MAXV[depth]
        if depth == 32:
            p[3] = np.clip(p[3], 0, 1)
    return p


def walk_layers(layers, depth=0):
    """(depth, layer) pairs of a Doc's tree, bottom-most first within each level."""
    for l in layers:
        yield depth, l
        if l.is_group:
            yield from walk_layers(l.children, depth + 1)


def file_records(layers):
    """The records a writer emits for a tree, in file order (bottom first):
    ('divider', group) / ('layer', layer) / ('folder', group)."""
    out = []
    for l in layers:
        if l.is_group:
            out.append(("divider", l))
            out += file_records(l.children)
            out.append(("folder", l))
        else:
            out.append(("layer", l))
    return out


def pascal_name(name: str) -> bytes:
    """The Pascal name docs/psd-format.md §3.4 asks for, as the writer forms it: printable
    ASCII kept, every other code point (non-ASCII, and control characters such as tab) one
    '_', cut at 255 bytes. (docs/psd-output.md says "non-ASCII"; the writer also replaces
    controls.)"""
    out = "".join(ch if 0x20 <= ord(ch) < 0x7F else "_" for ch in name)
    return out.encode("ascii")[:255]


def ascii_name_ok(stored: bytes, name: str) -> bool:
    """stored is exactly pascal_name(name). (An earlier regex form of this check backtracked
    exponentially on long non-ASCII names and hung the suite.)"""
    return stored == pascal_name(name)


def over(dst: np.ndarray, src: np.ndarray, opacity: float = 1.0) -> np.ndarray:
    """Porter-Duff source-over of straight-colour float RGBA (h, w, 4) arrays."""
    sa = src[..., 3:4] * opacity
    da = dst[..., 3:4]
    oa = sa + da * (1 - sa)
    with np.errstate(invalid="ignore", divide="ignore"):
        oc = np.where(oa > 0, (src[..., :3] * sa + dst[..., :3] * da * (1 - sa)) / oa, 0)
    return np.concatenate([oc, oa], axis=-1)


def place(canvas_w: int, canvas_h: int, layer: Layer, depth: int) -> np.ndarray:
    """A layer's pixels as float (H, W, 4) on the canvas, transparent elsewhere."""
    out = np.zeros((canvas_h, canvas_w, 4))
    if layer.empty:
        return out
    l, t, r, b = layer.rect
    src = to_unit(layer.planes(depth), depth).transpose(1, 2, 0)
    x0, y0, x1, y1 = max(l, 0), max(t, 0), min(r, canvas_w), min(b, canvas_h)
    if x0 < x1 and y0 < y1:
        out[y0:y1, x0:x1] = src[y0 - t:y1 - t, x0 - l:x1 - l]
    return out


# --- running psdgen --------------------------------------------------

class Generator:
    """Writes Doc objects to <tmp>/<name>.json (+ .bin files) and runs psdgen on them."""

    def __init__(self, exe: str, root: Path):
        self.exe = exe
        self.root = root

    def spec_dir(self, name: str) -> Path:
        d = self.root / name
        d.mkdir(parents=True, exist_ok=True)
        return d

    def run(self, doc: Doc | dict, name: str = "doc", out: str | None = None,
            timeout: float = 120) -> tuple[subprocess.CompletedProcess, Path]:
        d = self.spec_dir(name)
        spec = doc if isinstance(doc, dict) else doc.spec(d)
        (d / "spec.json").write_text(json.dumps(spec, ensure_ascii=False), encoding="utf-8")
        target = d / (out or ("out.psb" if spec.get("format") == "psb" else "out.psd"))
        proc = subprocess.run([self.exe, str(d / "spec.json"), str(target)],
                              capture_output=True, text=True, timeout=timeout)
        return proc, target

    def __call__(self, doc: Doc | dict, name: str = "doc", out: str | None = None) -> Path:
        proc, target = self.run(doc, name, out)
        assert proc.returncode == 0, (
            f"psdgen failed ({proc.returncode}) for {name}:\n{proc.stderr}{proc.stdout}")
        assert target.is_file() and target.stat().st_size > 26, f"psdgen wrote no {target}"
        return target



# --- readers ---------------------------------------------------------------------------

def open_psd_tools(path):
    """psd-tools PSDImage.open with decode warnings turned into errors."""
    from psd_tools import PSDImage
    from psd_tools.compression import PSDDecompressionWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error", PSDDecompressionWarning)
        return PSDImage.open(path)


def strict_numpy(layer_or_psd, *args, **kwargs):
    from psd_tools.compression import PSDDecompressionWarning
    with warnings.catch_warnings():
        warnings.simplefilter("error", PSDDecompressionWarning)
        return layer_or_psd.numpy(*args, **kwargs)


def oiio_subimages(path, unassociated: bool = True, read_pixels: bool = True):
    """All subimages of a file via OIIO: list of dict(name, x, y, w, h, nch, format, pixels).
    pixels: (h, w, nch) in the file's native type (uint8/uint16/float32)."""
    import OpenImageIO as oiio
    config = oiio.ImageSpec()
    if unassociated:
        config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    assert inp is not None, f"OIIO cannot open {path}: {oiio.geterror()}"
    out = []
    try:
        i = 0
        while inp.seek_subimage(i, 0):
            spec = inp.spec()
            info = {"name": spec.getattribute("oiio:subimagename"), "x": spec.x, "y": spec.y,
                    "w": spec.width, "h": spec.height, "nch": spec.nchannels,
                    "format": str(spec.format), "channelnames": list(spec.channelnames),
                    "pixels": None}
            if read_pixels and spec.width > 0 and spec.height > 0:
                px = inp.read_image(i, 0, 0, spec.nchannels, "unknown")
                assert px is not None, f"OIIO read_image({i}) failed: {inp.geterror()}"
                info["pixels"] = np.asarray(px).reshape(spec.height, spec.width,
                                                        spec.nchannels)
            out.append(info)
            i += 1
        err = inp.geterror()
        assert not err, f"OIIO error after {i} subimages: {err}"
    finally:
        inp.close()
    return out


OIIO_FORMAT = {8: "uint8", 16: "uint16", 32: "float"}


def psd_tools_tree(container, depth=0):
    """(depth, kind, name) from a recursive walk, bottom-most first within each level."""
    out = []
    for layer in container:
        out.append((depth, layer.kind, layer.name))
        if layer.is_group():
            out += psd_tools_tree(layer, depth + 1)
    return out


def expected_tree(layers, depth=0):
    out = []
    for l in layers:
        out.append((depth, "group" if l.is_group else "pixel", l.name))
        if l.is_group:
            out += expected_tree(l.children, depth + 1)
    return out


# --- expectations ------------------------------------------------------------------------

_KEY_BY_NAME = {name: key for name, key, _ in BLEND_MODES}
_KEY_BY_NAME["pass-through"] = "pass"
_ENUM_BY_KEY = {key: enum for _, key, enum in BLEND_MODES}
_ENUM_BY_KEY["pass"] = "PASS_THROUGH"


def blend_key(text: str | None, group: bool = False) -> bytes:
    """The four-byte key a blend spec ("multiply", "mul ", "mul") must be stored as."""
    if text is None:
        return b"pass" if group else b"norm"
    if text in _KEY_BY_NAME:
        return _KEY_BY_NAME[text].encode()
    key = text.ljust(4)
    assert key in _ENUM_BY_KEY, f"test bug: unknown blend {text!r}"
    return key.encode()


def blend_enum(text: str | None, group: bool = False):
    from psd_tools.constants import BlendMode
    return BlendMode[_ENUM_BY_KEY[blend_key(text, group).decode()]]


def uses_psb(doc: Doc) -> bool:
    return doc.format == "psb" or (doc.format in (None, "auto") and
                                   max(doc.width, doc.height) > 30000)


def records_source(doc: Doc) -> str | None:
    """Where the layer records must be: 'section', 'Lr16', 'Lr32' or None (no layers)."""
    if not doc.layers:
        return None
    if doc.depth == 8 or doc.layout == "in-section":
        return "section"
    return "Lr16" if doc.depth == 16 else "Lr32"


def unmatte(stored: np.ndarray, depth: int) -> np.ndarray:
    """(4, H, W) stored (white-matted) composite -> float (H, W, 4) straight colour 0..1."""
    s = to_unit(stored, depth)
    a = s[3]
    with np.errstate(invalid="ignore", divide="ignore"):
        c = np.where(a > 0, (s[:3] - (1 - a)) / a, 0)
    return np.concatenate([c, a[None]]).transpose(1, 2, 0)


def composite_tolerance(depth: int, alpha: np.ndarray) -> np.ndarray:
    """Per-pixel colour tolerance (0..1 units) after a matte-over-white round trip: the
    stored sample is rounded (0.5 step), un-matting divides that by alpha, the reader rounds
    again. 8-bit at alpha >= 0.5: within 2/255 as docs/psd-format.md §8 asks."""
    if depth == 32:
        return np.full(alpha.shape, 1e-5)
    with np.errstate(divide="ignore"):
        return (0.5 / np.maximum(alpha, 1e-9) + 1.0 + 1e-6) / MAXV[depth]


def rich_doc(depth: int, seed: int = 0, W: int = 37, H: int = 23, **kw) -> Doc:
    """A document exercising everything at once: a two-level group tree with a non-ASCII
    group name, a layer partly off the canvas, an empty layer, constant channels, opacity,
    hidden, clipped, a closed group, a multiply group, ids."""
    rng = np.random.default_rng(seed)

    def rnd(rect, alpha="random"):
        return random_planes(rng, depth, rect[2] - rect[0], rect[3] - rect[1], alpha)

    def lay(name, rect, **a):
        return Layer(name, rect, rnd(rect), **a)

    layers = [
        Layer("Background", (0, 0, W, H), rnd((0, 0, W, H), "opaque"), id=41),
        lay("Off canvas", (-5, -3, 12, 9)),
        Layer("Empty", (0, 0, 0, 0)),
        Layer("Constant", (20, 10, 30, 20), constant=(0.25, 0.5, 0.75, 0.5), opacity=128),
        lay("Clipped", (22, 12, 28, 18), clipped=True, blend="multiply"),
        Group("Grp ü漢", [
            lay("Inner A", (5, 5, 15, 15)),
            Group("Nested", [lay("Deep 1", (3, 4, 13, 9)),
                             lay("Deep 2 ✓", (30, 0, W, H), blend="scrn")], closed=True),
            lay("Inner B", (10, 2, 36, 21), opacity=77),
        ]),
        lay("Hidden", (1, 1, 5, 5), hidden=True),
        Group("Multiply group", [lay("In mul", (0, 15, 10, H))], blend="multiply",
              opacity=200, hidden=True),
        lay("Beyond", (W - 4, H - 3, W + 6, H + 5), blend="lddg"),
    ]
    comp = random_planes(rng, depth, W, H)
    levels = {8: [0, 128, 255], 16: [0, 32768, 65535], 32: [0.0, 0.5, 1.0]}[depth]
    comp[3] = np.asarray(levels, DTYPES[depth])[rng.integers(0, 3, (H, W))]
    return Doc(W, H, depth, layers, composite=comp, **kw)
