"""`slabfarm inspect` on PSDs other programs wrote (docs/inspect.md).

Files come from ImageMagick 6 (`convert` of PNG layers, 8/16 bit, RLE and raw) and from
psd-tools (PSDImage.new, PixelLayer.frompil / fromarray layers, nested groups, hidden and
clipped layers, every compression, 8/16/32 bit). For each:
  - `inspect --json` lists the same records as psd-tools' low-level reader (count, names,
    rectangles, blend keys, opacity, visibility, clipping, channel ids and compressions) and
    the same tree as its high-level API (kind, group path, effective blend of groups);
  - `--extract` of every pixel layer equals psd-tools' `numpy()` of it, and the composite
    matches psd-tools' (un-matted) composite where the file says it has transparency;
  - truncated and bit-flipped copies end with exit code 1 and one stderr line
    `slabfarm: error: FILE: offset N: ...`, never a signal or a hang.
Env: SLABFARM_BIN, CONVERT_BIN (conftest.py).
"""

from __future__ import annotations

import json
import random
import re
import subprocess
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest
from PIL import Image
from psd_tools import PSDImage
from psd_tools.constants import BlendMode, Compression, Tag
from psd_tools.psd import PSD

TIMEOUT = 20  # seconds per command; inspect of these tiny files takes milliseconds
ERROR_LINE = re.compile(r"slabfarm: error: (?P<file>.+?): offset (?P<offset>\d+): \S.*")


# --- running slabfarm ----------------------------------------------------------------------

def run(slabfarm_bin: str, *args) -> subprocess.CompletedProcess:
    proc = subprocess.run([slabfarm_bin, *map(str, args)], capture_output=True, text=True,
                          timeout=TIMEOUT)
    assert proc.returncode >= 0, f"killed by signal {-proc.returncode}: {args}"
    return proc


def inspect_json(slabfarm_bin: str, path: Path) -> dict:
    proc = run(slabfarm_bin, "inspect", "--json", "--verify", path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    return json.loads(proc.stdout)


def expect_offset_error(slabfarm_bin: str, path: Path, *extra) -> int:
    """Runs inspect on a damaged file: exit 1, one error line naming the file and an offset."""
    proc = run(slabfarm_bin, "inspect", "--json", *extra, path)
    assert proc.returncode == 1, (proc.returncode, proc.stdout[:200], proc.stderr)
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and proc.stderr.endswith("\n"), proc.stderr
    m = ERROR_LINE.fullmatch(lines[0])
    assert m, lines[0]
    assert m["file"] == str(path), lines[0]
    return int(m["offset"])


# --- images in and out ---------------------------------------------------------------------

def write_png(path: Path, rgba: np.ndarray) -> Path:
    fmt = "uint8" if rgba.dtype == np.uint8 else "uint16"
    spec = oiio.ImageSpec(rgba.shape[1], rgba.shape[0], rgba.shape[2], fmt)
    spec.attribute("oiio:UnassociatedAlpha", 1)
    out = oiio.ImageOutput.create(str(path))
    assert out and out.open(str(path), spec) and out.write_image(rgba) and out.close(), \
        oiio.geterror()
    return path


def read_straight(path: Path) -> tuple[np.ndarray, str]:
    """Pixels as float 0..1 with alpha left unassociated, and the stored sample type."""
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(str(path), config)
    assert inp, oiio.geterror()
    fmt = str(inp.spec().format)
    pixels = inp.read_image(oiio.FLOAT)
    inp.close()
    return np.asarray(pixels, dtype=np.float32), fmt


def random_rgba(rng, h: int, w: int, depth: int) -> np.ndarray:
    top = 255 if depth == 8 else 65535
    a = rng.integers(0, top + 1, size=(h, w, 4), dtype=np.int64)
    a[..., 3] = np.where(rng.random((h, w)) < 0.4, top, a[..., 3])  # plenty of opaque pixels
    a[0, 0, 3] = 0
    return a.astype(np.uint8 if depth == 8 else np.uint16)


# --- files from ImageMagick ----------------------------------------------------------------

def imagemagick_psd(convert_bin: str, tmp: Path, depth: int, compress: str) -> Path:
    """Composite + three layers, one multiplied, one screened and off the canvas's edge."""
    rng = np.random.default_rng(depth * 10 + len(compress))
    png = {name: write_png(tmp / f"{name}.png", random_rgba(rng, h, w, depth))
           for name, (w, h) in {"comp": (9, 6), "base": (9, 6), "mul": (5, 4),
                                "edge": (4, 3)}.items()}
    out = tmp / f"im{depth}-{compress}.psd"
    subprocess.run([convert_bin, png["comp"],
                    "(", png["base"], "-set", "label", "base layer", ")",
                    "(", png["mul"], "-set", "label", "mul", "-set", "compose", "Multiply",
                    "-repage", "+2+1", ")",
                    "(", png["edge"], "-set", "label", "edge", "-set", "compose", "Screen",
                    "-repage", "+7+4", ")",
                    "-depth", str(depth), "-compress", compress, out],
                   check=True, timeout=TIMEOUT, capture_output=True)
    return out


# --- files from psd-tools ------------------------------------------------------------------

def psd_tools_psd(tmp: Path, depth: int, compression: Compression) -> Path:
    """Layers bottom-first: 'bottom'; group 'Grp ü' (opacity 200, pass-through) holding a
    multiply layer at opacity 128, a clipped layer and the closed group 'inner' (screen)
    with a hidden layer that leaves the canvas; an empty group 'void' on top."""
    rng = np.random.default_rng(depth + int(compression))
    psd = PSDImage.new("RGBA", (11, 7), depth=depth)

    def pixel(parent, name, h, w, top, left):
        rgba = random_rgba(rng, h, w, 8 if depth == 8 else 16)
        if depth == 8:  # through PIL (PixelLayer.frompil), which holds 8-bit RGBA only
            return parent.create_pixel_layer(Image.fromarray(rgba, "RGBA"), name=name,
                                             top=top, left=left, compression=compression)
        arr = rgba.astype(np.float32) / 65535 if depth == 32 else rgba
        return parent.create_pixel_layer_from_array(arr, name=name, top=top, left=left,
                                                    compression=compression)

    pixel(psd, "bottom", 5, 6, 1, 2)
    grp = psd.create_group(name="Grp ü", opacity=200, blend_mode=BlendMode.PASS_THROUGH)
    mul = pixel(grp, "mul", 3, 3, 0, 0)
    mul.opacity = 128
    mul.blend_mode = BlendMode.MULTIPLY
    top = pixel(grp, "clipped", 2, 2, 1, 1)
    top.clipping = True
    inner = grp.create_group(name="inner", blend_mode=BlendMode.SCREEN, open_folder=False)
    deep = pixel(inner, "deep", 2, 6, 5, 8)  # right edge 14 > width 11
    deep.visible = False
    psd.create_group(name="void")
    out = tmp / f"pt{depth}-{compression.name}.psd"
    psd.save(out)
    return out


# --- what psd-tools reads ------------------------------------------------------------------

def low_level_records(path: Path):
    """psd-tools' own parse of the layer records and their channel data (either layout)."""
    with open(path, "rb") as f:
        doc = PSD.read(f)
    info = doc.layer_and_mask_information.layer_info
    if info is None or not info.layer_records:
        blocks = doc.layer_and_mask_information.tagged_blocks
        for tag in (Tag.LAYER_16, Tag.LAYER_32):
            if blocks is not None and tag in blocks:
                info = blocks.get_data(tag)
    if info is None:
        return [], []
    return list(info.layer_records), list(info.channel_image_data)


def preorder(layers: list[dict]) -> list[dict]:
    """Our records as psd-tools' descendants(): bottom-first, a group before its children,
    without the group-end dividers."""
    children: dict[int, list[dict]] = {}
    for rec in layers:
        if rec["kind"] != "group-end":
            children.setdefault(rec["parent"], []).append(rec)
    out: list[dict] = []

    def walk(parent: int):
        for rec in children.get(parent, []):
            out.append(rec)
            walk(rec["index"])
    walk(-1)
    return out


def compare_with_psd_tools(doc: dict, path: Path):
    records, channel_data = low_level_records(path)
    ours = doc["layers"]
    assert len(ours) == len(records), "record count"
    for rec, mine, data in zip(records, ours, channel_data):
        where = f"record {mine['index']} {mine['name']!r}"
        assert mine["bounds"] == {"top": rec.top, "left": rec.left, "bottom": rec.bottom,
                                  "right": rec.right}, where
        assert mine["recordBlend"] == rec.blend_mode.value.decode("latin-1"), where
        assert mine["opacity"] == rec.opacity, where
        assert mine["visible"] == rec.flags.visible, where
        assert mine["clipping"] == (int(rec.clipping) != 0), where
        assert [c["id"] for c in mine["channels"]] == [int(c.id) for c in rec.channel_info], where
        assert [c["length"] for c in mine["channels"]] == [c.length for c in rec.channel_info], where
        assert [c["compression"] for c in mine["channels"]] == \
            [{0: "raw", 1: "rle", 2: "zip", 3: "zip-prediction"}[int(c.compression)]
             for c in data], where

    psd = PSDImage.open(path)
    theirs = list(psd.descendants())
    mine_tree = preorder(ours)
    assert [m["name"] for m in mine_tree] == [layer.name for layer in theirs]
    for mine, layer in zip(mine_tree, theirs):
        where = f"{mine['path']!r}"
        path_names = []
        p = layer.parent
        while p is not None and p is not psd:
            path_names.insert(0, p.name)
            p = p.parent
        assert mine["groupPath"] == path_names, where
        assert mine["path"] == "/".join(path_names + [layer.name]), where
        assert mine["kind"] == ("group" if layer.is_group() else
                                "pixel" if layer.has_pixels() else "empty"), where
        assert mine["blend"] == layer.blend_mode.value.decode("latin-1"), where
        assert mine["opacity"] == layer.opacity, where
        assert mine["visible"] == layer.visible, where
        assert mine["clipping"] == layer.clipping, where
        if mine["kind"] == "pixel":
            b = mine["bounds"]
            assert (b["left"], b["top"], b["right"], b["bottom"]) == layer.bbox, where
    return psd, mine_tree, theirs


def extract(slabfarm_bin: str, path: Path, selector: str, out: Path) -> tuple[np.ndarray, str]:
    proc = run(slabfarm_bin, "inspect", path, "--extract", selector, "-o", out)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    return read_straight(out)


def compare_layers_pixels(slabfarm_bin, tmp, depth, mine_tree, theirs):
    """--extract of every pixel layer against psd-tools' numpy() of it."""
    ext = ".tif" if depth == 32 else ".png"
    want_type = {8: "uint8", 16: "uint16", 32: "float"}[depth]
    tol = {8: 0.5 / 255, 16: 0.5 / 65535, 32: 0.0}[depth]
    checked = 0
    for mine, layer in zip(mine_tree, theirs):
        if mine["kind"] != "pixel":
            continue
        got, fmt = extract(slabfarm_bin, mine["_file"], f"#{mine['index']}",
                           tmp / f"layer{mine['index']}{ext}")
        assert fmt == want_type
        ref = np.asarray(layer.numpy(), dtype=np.float32)
        assert got.shape[:2] == ref.shape[:2], mine["path"]
        if ref.shape[2] == 3:  # no transparency channel: opaque
            ref = np.concatenate([ref, np.ones_like(ref[..., :1])], axis=2)
        np.testing.assert_allclose(got, ref, atol=tol + 1e-7, rtol=0, err_msg=mine["path"])
        checked += 1
    assert checked >= 3


# --- the tests -----------------------------------------------------------------------------

IM_CASES = [(8, "RLE"), (8, "None"), (16, "RLE"), (16, "None")]


@pytest.mark.parametrize("depth,compress", IM_CASES, ids=[f"{d}-{c}" for d, c in IM_CASES])
def test_imagemagick_file(slabfarm_bin, convert_bin, tmp_path, depth, compress):
    path = imagemagick_psd(convert_bin, tmp_path, depth, compress)
    doc = inspect_json(slabfarm_bin, path)
    assert (doc["format"], doc["width"], doc["height"], doc["depth"]) == ("PSD", 9, 6, depth)
    assert doc["compositeHasAlpha"] and doc["layerLayout"] == "layer-info"
    assert doc["compositeCompression"] == ("rle" if compress == "RLE" else "raw")
    assert all(c["compression"] == doc["compositeCompression"]
               for rec in doc["layers"] for c in rec["channels"])
    psd, mine_tree, theirs = compare_with_psd_tools(doc, path)
    assert [m["name"] for m in mine_tree] == ["base layer", "mul", "edge"]
    assert [m["blend"] for m in mine_tree] == ["norm", "mul ", "scrn"]
    assert mine_tree[2]["bounds"] == {"top": 4, "left": 7, "bottom": 7, "right": 11}
    for m in mine_tree:
        m["_file"] = path
    compare_layers_pixels(slabfarm_bin, tmp_path, depth, mine_tree, theirs)

    # The composite: stored matted over white, read back un-matted like psd-tools does.
    got, fmt = extract(slabfarm_bin, path, "composite", tmp_path / "composite.png")
    assert fmt == ("uint8" if depth == 8 else "uint16")
    ref = np.clip(np.asarray(psd.numpy(), dtype=np.float32), 0, 1)
    step = 1 / 255 if depth == 8 else 1 / 65535
    np.testing.assert_allclose(got[..., 3], ref[..., 3], atol=step / 2, rtol=0)
    seen = ref[..., 3] > 0  # where alpha is 0 the colour is undefined (we write 0)
    np.testing.assert_allclose(got[seen][:, :3], ref[seen][:, :3], atol=step / 2 + 1e-5, rtol=0)


PT_CASES = [(d, c) for d in (8, 16, 32) for c in Compression]


@pytest.mark.parametrize("depth,compression", PT_CASES,
                         ids=[f"{d}-{c.name}" for d, c in PT_CASES])
def test_psd_tools_file(slabfarm_bin, tmp_path, depth, compression):
    path = psd_tools_psd(tmp_path, depth, compression)
    doc = inspect_json(slabfarm_bin, path)
    assert (doc["format"], doc["width"], doc["height"], doc["depth"]) == ("PSD", 11, 7, depth)
    psd, mine_tree, theirs = compare_with_psd_tools(doc, path)
    assert [(m["path"], m["kind"], m["blend"]) for m in mine_tree] == [
        ("bottom", "pixel", "norm"),
        ("Grp ü", "group", "pass"),
        ("Grp ü/mul", "pixel", "mul "),
        ("Grp ü/clipped", "pixel", "norm"),
        ("Grp ü/inner", "group", "scrn"),
        ("Grp ü/inner/deep", "pixel", "norm"),
        ("void", "group", "pass"),
    ]
    by_path = {m["path"]: m for m in mine_tree}
    assert by_path["Grp ü"]["opacity"] == 200 and by_path["Grp ü/mul"]["opacity"] == 128
    assert by_path["Grp ü/clipped"]["clipping"] and not by_path["Grp ü/inner/deep"]["visible"]
    assert doc["layers"][by_path["Grp ü/inner"]["index"]]["flags"] & 0x02 == 0
    for rec in doc["layers"]:
        if rec["kind"] == "pixel":
            assert {c["compression"] for c in rec["channels"]} == \
                {["raw", "rle", "zip", "zip-prediction"][int(compression)]}
    for m in mine_tree:
        m["_file"] = path
    compare_layers_pixels(slabfarm_bin, tmp_path, depth, mine_tree, theirs)


def test_psd_tools_selection_and_composite(slabfarm_bin, tmp_path):
    path = psd_tools_psd(tmp_path, 16, Compression.RLE)
    doc = inspect_json(slabfarm_bin, path)
    deep = next(r for r in doc["layers"] if r["path"] == "Grp ü/inner/deep")
    # Selection by group path, bare name and index give the same pixels.
    a, _ = extract(slabfarm_bin, path, "Grp ü/inner/deep", tmp_path / "a.png")
    b, _ = extract(slabfarm_bin, path, "deep", tmp_path / "b.png")
    c, _ = extract(slabfarm_bin, path, f"#{deep['index']}", tmp_path / "c.png")
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    # psd-tools stores 4 composite channels with a positive layer count: by the format the
    # fourth is an extra channel, not transparency (psd-tools' topil() agrees: RGB).
    psd = PSDImage.open(path)
    assert not doc["compositeHasAlpha"] and psd.topil().mode == "RGB"
    got, _ = extract(slabfarm_bin, path, "composite", tmp_path / "comp.png")
    np.testing.assert_allclose(got[..., :3], np.asarray(psd.numpy())[..., :3],
                               atol=0.5 / 65535 + 1e-7, rtol=0)
    assert (got[..., 3] == 1).all()
    # A group has no pixels of its own.
    proc = run(slabfarm_bin, "inspect", path, "--extract", "Grp ü", "-o", tmp_path / "g.png")
    assert proc.returncode == 1
    assert proc.stderr == f"slabfarm: error: {path}: layer 'Grp ü' is a group\n"


def test_table_and_usage(slabfarm_bin, convert_bin, tmp_path):
    path = imagemagick_psd(convert_bin, tmp_path, 8, "RLE")
    proc = run(slabfarm_bin, "inspect", path)
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout.splitlines()[0] == f"{path}: PSD (version 1), 9 x 6, 8-bit RGB, 4 channels"
    assert "base layer" in proc.stdout and "mul " in proc.stdout
    # Bad usage is exit 2; a missing layer or file exit 1 with one line.
    assert run(slabfarm_bin, "inspect", path, "--extract", "mul").returncode == 2
    assert run(slabfarm_bin, "inspect", path, "--json", "--extract", "mul",
               "-o", tmp_path / "x.png").returncode == 2
    proc = run(slabfarm_bin, "inspect", path, "--extract", "nope", "-o", tmp_path / "x.png")
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1
    assert proc.stderr.startswith(f"slabfarm: error: {path}: no layer 'nope'; layers are ")
    assert not (tmp_path / "x.png").exists()
    proc = run(slabfarm_bin, "inspect", tmp_path / "missing.psd")
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1


# --- damaged copies ------------------------------------------------------------------------

def damage_sources(slabfarm_bin, convert_bin, tmp: Path):
    # Every start costs slabfarm ~0.2 s of shared-library loading, so two files, sampled.
    files = [imagemagick_psd(convert_bin, tmp, 8, "RLE"),
             psd_tools_psd(tmp, 16, Compression.ZIP_WITH_PREDICTION)]
    return [(f, inspect_json(slabfarm_bin, f)) for f in files]


def structure_offsets(doc: dict) -> set[int]:
    """Some places where the parse changes state: header, first and last record, their
    first channel's data."""
    points = {0, 12, 25, 26, 30}
    for rec in (doc["layers"][0], doc["layers"][-1]):
        points |= {rec["offset"], rec["offset"] + 17}
        ch = rec["channels"][0]["offset"]
        points |= {ch, ch + 1, ch + 3}
    return points


def test_truncated_copies_fail_with_an_offset(slabfarm_bin, convert_bin, tmp_path):
    for path, doc in damage_sources(slabfarm_bin, convert_bin, tmp_path):
        data = path.read_bytes()
        size = len(data)
        cuts = {n for n in structure_offsets(doc) if n < size}
        cuts |= {size * k // 12 for k in range(1, 12)} | {size - 1}
        for n in sorted(cuts):
            cut = tmp_path / f"cut-{n}-{path.name}"
            cut.write_bytes(data[:n])
            offset = expect_offset_error(slabfarm_bin, cut)
            assert offset <= n, (path.name, n, offset)
            cut.unlink()


def flip(data: bytes, at: int, mask: int) -> bytes:
    out = bytearray(data)
    out[at] ^= mask
    return bytes(out)


def test_bit_flips_in_structure_fail_at_that_offset(slabfarm_bin, convert_bin, tmp_path):
    for path, doc in damage_sources(slabfarm_bin, convert_bin, tmp_path):
        data = path.read_bytes()
        rec = doc["layers"][0]
        nch = len(rec["channels"])
        blend_sig = rec["offset"] + 18 + 6 * nch
        first_ch = rec["channels"][0]["offset"]
        cases = {
            "signature": (0, 0x01, 0),
            "version": (5, 0x04, 4),
            "depth": (23, 0x01, 22),
            "record channel count": (rec["offset"] + 16, 0x80, rec["offset"] + 16),
            "blend signature": (blend_sig, 0x20, blend_sig),
            "channel compression": (first_ch + 1, 0x04, first_ch),
        }
        for what, (at, mask, want) in cases.items():
            bad = tmp_path / f"flip-{at}-{path.name}"
            bad.write_bytes(flip(data, at, mask))
            assert expect_offset_error(slabfarm_bin, bad) == want, (path.name, what)
            bad.unlink()
        # A huge layer-and-mask section length: the walk refuses it before reading on.
        cm = int.from_bytes(data[26:30], "big")
        res = int.from_bytes(data[30 + cm:34 + cm], "big")
        at = 34 + cm + res
        bad = tmp_path / f"flip-len-{path.name}"
        bad.write_bytes(flip(data, at, 0x40))
        assert expect_offset_error(slabfarm_bin, bad) <= at + 4


def test_random_bit_flips_never_crash(slabfarm_bin, convert_bin, tmp_path):
    rng = random.Random(4711)
    failures = 0
    for path, _ in damage_sources(slabfarm_bin, convert_bin, tmp_path):
        data = path.read_bytes()
        for trial in range(15):
            bad = tmp_path / f"rand-{trial}-{path.name}"
            out = bytearray(data)
            for _ in range(1 + trial % 3):
                out[rng.randrange(len(out))] ^= 1 << rng.randrange(8)
            bad.write_bytes(bytes(out))
            # Pixel bytes carry no checksum (raw, RLE), so a flip may read fine; but any
            # failure is the one-line error, and --verify decodes every channel too.
            proc = run(slabfarm_bin, "inspect", "--json", "--verify", bad)
            assert proc.returncode in (0, 1), proc
            if proc.returncode == 1:
                failures += 1
                assert proc.stdout == ""
                assert len(proc.stderr.splitlines()) == 1, proc.stderr
                assert ERROR_LINE.fullmatch(proc.stderr.strip()), proc.stderr
            else:
                json.loads(proc.stdout)
            bad.unlink()
    assert failures > 0
