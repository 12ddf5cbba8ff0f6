"""Check 1 (docs/psd-format.md §8): structure walk with our own parser, no library.

Section lengths add up to the file size, each record's extra data ends exactly at its last
tagged block, luni and layer-info lengths are multiples of 4, Pascal names are ASCII,
every record has channels -1/0/1/2 in that order, composite compression is 0/1; PSB length
sizes and the Lr16/Lr32 block. The walker's own decoder also compares every stored sample
with its numpy source.
"""

import struct

import numpy as np
import pytest

import psd_walk
from psd_checks import check_file, check_structure
from psd_doc import Doc, Layer, random_planes, rich_doc

CASES = [
    (8, None, None), (8, None, "psb"),
    (16, None, None), (16, "in-section", None), (16, None, "psb"), (16, "in-section", "psb"),
    (32, None, None), (32, "in-section", None), (32, None, "psb"), (32, "in-section", "psb"),
]


@pytest.mark.parametrize("depth,layout,fmt", CASES,
                         ids=[f"{d}-{l or 'photoshop'}-{f or 'psd'}" for d, l, f in CASES])
def test_rich_document_structure(psdgen, depth, layout, fmt):
    doc = rich_doc(depth, seed=depth, layout=layout, format=fmt)
    path = psdgen(doc)
    wk = check_file(path, doc)
    assert wk.size == path.stat().st_size


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_raw_channels_structure(psdgen, depth):
    doc = rich_doc(depth, seed=5, rle=False, layout="in-section")
    check_file(psdgen(doc), doc, rle_expected=False)


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_opaque_document(psdgen, depth):
    rng = np.random.default_rng(3)
    comp = random_planes(rng, depth, 9, 4, "opaque")
    doc = Doc(9, 4, depth, [Layer("only", (0, 0, 9, 4), comp.copy())], composite=comp,
              has_alpha=False, layout="in-section")
    wk = check_file(psdgen(doc), doc)
    assert wk.channels == 3 and wk.layer_info.count == 1


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_document_without_layers(psdgen, depth):
    rng = np.random.default_rng(4)
    doc = Doc(6, 5, depth, [], composite=random_planes(rng, depth, 6, 5))
    doc.composite[3] = np.asarray([0, 1, 1, 1, 1], np.float64)[None, :5].T * \
        (255 if depth == 8 else 65535 if depth == 16 else 1.0)
    wk = check_file(psdgen(doc), doc)
    assert wk.layer_info is None


def test_constant_composite(psdgen):
    doc = Doc(5, 3, 8, [Layer("a", (1, 1, 4, 2), constant=(1, 0, 0, 1))],
              composite_constant=(0.2, 0.4, 0.6, 1.0))
    check_file(psdgen(doc), doc)


def test_long_and_special_names(psdgen):
    names = ["", "x" * 300, "é" * 200, "tab\tand\nnewline", "</Layer group>", "emoji 🎨 pair",
             "abc", "abcd", "abcde"]  # Pascal padding: 1+len to a multiple of 4
    layers = [Layer(n, (0, 0, 2, 2), constant=(0.5, 0.5, 0.5, 1)) for n in names]
    doc = Doc(4, 4, 8, layers)
    wk = check_file(psdgen(doc), doc)
    for rec in wk.records:
        assert len(rec.pascal_name) <= 255
        assert rec.pascal_name.isascii()
    # 'emoji 🎨 pair': one astral character = two UTF-16 code units in luni.
    luni = wk.records[names.index("emoji 🎨 pair")].block(b"luni")
    assert struct.unpack_from(">I", wk.buf, luni.data_offset)[0] == len("emoji  pair") + 2


# --- the walker itself must catch the faults it is there for ---------------------------

def _good_file(psdgen):
    doc = rich_doc(8, seed=9)
    path = psdgen(doc)
    return doc, path, bytearray(path.read_bytes())


def _walk_bytes(tmp_path, data, name="bad.psd"):
    p = tmp_path / name
    p.write_bytes(bytes(data))
    return psd_walk.walk(p)


def test_walker_rejects_trailing_and_truncated_bytes(psdgen, tmp_path):
    _doc, _path, data = _good_file(psdgen)
    with pytest.raises(psd_walk.WalkError):
        _walk_bytes(tmp_path, data + b"\0")
    with pytest.raises(psd_walk.WalkError):
        _walk_bytes(tmp_path, data[:-1])


def test_walker_rejects_bytes_after_last_tagged_block(psdgen, tmp_path):
    """Pitfall 1: four zero bytes after a record's last block, every length fixed up."""
    _doc, path, data = _good_file(psdgen)
    wk = psd_walk.walk(path)
    rec = wk.records[0]
    extra_start = rec.extra_offset
    extra_len_off = extra_start - 4
    assert struct.unpack_from(">I", data, extra_len_off)[0] == rec.extra_length
    end = extra_start + rec.extra_length
    data[end:end] = b"\0\0\0\0"
    struct.pack_into(">I", data, extra_len_off, rec.extra_length + 4)
    li_off = wk.layer_section_offset + 4
    for off in (wk.layer_section_offset, li_off):
        struct.pack_into(">I", data, off, struct.unpack_from(">I", data, off)[0] + 4)
    with pytest.raises(psd_walk.WalkError, match="after the last tagged block"):
        _walk_bytes(tmp_path, data)


def test_structure_check_rejects_wrong_channel_order(psdgen, tmp_path):
    doc, path, data = _good_file(psdgen)
    wk = psd_walk.walk(path)
    rec = wk.records[0]
    off = rec.offset + 18  # first channel id (PSD: 6 bytes per channel entry)
    assert struct.unpack_from(">h", data, off)[0] == -1
    struct.pack_into(">h", data, off, 3)  # id 3 where -1 was
    wk_bad = _walk_bytes(tmp_path, data)
    with pytest.raises(AssertionError, match="channels"):
        check_structure(wk_bad, doc)


def test_structure_check_rejects_non_ascii_pascal_name(psdgen, tmp_path):
    doc, path, data = _good_file(psdgen)
    wk = psd_walk.walk(path)
    rec = wk.records[0]
    pos = data.index(rec.pascal_name, rec.offset)
    data[pos] = 0xE9
    with pytest.raises(AssertionError, match="Pascal name"):
        check_structure(_walk_bytes(tmp_path, data), doc)
