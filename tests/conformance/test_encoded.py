"""Planes vs pre-encoded rows (docs/psd-output.md, "Channel data"): the same document given
to the writer as planes and as rows encoded by psd_row_codec (psdgen "input": "encoded",
the worker path, in blocks of a few rows) gives byte-identical files -- layers and the
composite, whose encoded colour rows psdgen mattes first, as the writer requires.
"""

import subprocess

import numpy as np
import pytest

from psd_checks import check_file
from psd_doc import Doc, Layer, random_planes, rich_doc, walk_layers

CASES = [(8, None, None, True), (16, None, None, True), (32, "in-section", None, True),
         (32, None, "psb", True), (8, None, None, False), (16, "in-section", "psb", False)]


def _encode(doc: Doc, block_rows: int) -> Doc:
    for _d, l in walk_layers(doc.layers):
        if not l.is_group and l.pixels is not None:
            l.input, l.block_rows = "encoded", block_rows
    doc.composite_input, doc.composite_block_rows = "encoded", block_rows
    return doc


@pytest.mark.parametrize("depth,layout,fmt,rle", CASES,
                         ids=[f"{d}-{l or 'photoshop'}-{f or 'psd'}-{'rle' if r else 'raw'}"
                              for d, l, f, r in CASES])
def test_encoded_rows_give_identical_files(psdgen, depth, layout, fmt, rle):
    def make():
        return rich_doc(depth, seed=200 + depth, layout=layout, format=fmt, rle=rle)
    plain = psdgen(make(), "plane").read_bytes()
    for block_rows in (1, 3, 1000):
        doc = _encode(make(), block_rows)
        path = psdgen(doc, f"encoded{block_rows}")
        check_file(path, doc)
        assert path.read_bytes() == plain, f"block_rows {block_rows}: files differ"


def test_encoded_raw_fallback_rows(psdgen):
    """A channel wide enough for the raw fallback (32-bit PSD, 16257 px), encoded by psdgen
    with the compression psdChannelCompression picks, gives the planes' file too."""
    def make():
        px = random_planes(np.random.default_rng(5), 32, 16257, 3)
        return Doc(16257, 3, 32, [Layer("wide", (0, 0, 16257, 3), px),
                                  Layer("narrow", (0, 0, 9, 3), px[:, :, :9].copy())],
                   composite=px.copy(), layout="in-section")
    plain = psdgen(make(), "plane").read_bytes()
    path = psdgen(_encode(make(), 2), "encoded")
    assert path.read_bytes() == plain


def test_short_pixel_file_is_refused(psdgen):
    """psdgen's own input check: a pixel file of the wrong size is one line naming it.
    (Encoded rows of the wrong compression cannot come out of psdgen, which always encodes
    with psdChannelCompression; the writer's refusal of those is a unit test, PsdWriter*.)"""
    doc = Doc(4, 4, 8, [Layer("short", (0, 0, 4, 4), np.zeros((4, 4, 4), np.uint8))])
    spec_dir = psdgen.spec_dir("doc")
    name = doc.spec(spec_dir)["layers"][0]["pixels"]
    proc, target = psdgen.run(doc)        # writes spec.json and the pixel file, runs
    assert proc.returncode == 0
    (spec_dir / name).write_bytes(b"\0" * 10)
    proc = subprocess.run([psdgen.exe, str(spec_dir / "spec.json"), str(target)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and proc.stderr.count("\n") == 1
    assert f"{name}: 10 bytes, expected 64" in proc.stderr, proc.stderr
