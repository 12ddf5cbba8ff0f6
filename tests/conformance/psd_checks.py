"""Shared assertions of the conformance suite.

check_file (check 1 of docs/psd-format.md §8): walk a written file with psd_walk and compare
every structural field and stored sample with the Doc it was written from (the writer profile
of docs/psd-format.md §7). check_psd_tools_layers / check_oiio_file / check_oiio_composite:
what psd-tools 1.26 and OIIO 2.4 read back, against the same Doc (checks 2-9 use them).
"""

from __future__ import annotations

import struct

import numpy as np

import psd_walk
from psd_doc import (DTYPES, OIIO_FORMAT, Doc, ascii_name_ok, blend_key,
                     composite_tolerance, expected_tree, file_records, oiio_subimages,
                     pascal_name, psd_tools_tree, records_source, strict_numpy, to_unit,
                     unmatte, uses_psb, walk_layers)


def check_resources(wk: psd_walk.Walk):
    ids = [r[0] for r in wk.resources]
    assert set(ids) <= {1005, 1039, 1057}, f"unexpected image resources {ids}"
    assert len(ids) == len(set(ids)), f"duplicate image resources {ids}"
    res = wk.resource(1005)
    if res is not None:
        assert len(res) == 16, f"resolution resource is {len(res)} bytes"
        _h, hunit, _wu, _v, vunit, _hu = struct.unpack(">IHHIHH", res)
        assert hunit == vunit and hunit in (1, 2), \
            f"resolution units {hunit}/{vunit}: OIIO 2.4 refuses the file"
    ver = wk.resource(1057)
    if ver is not None:
        assert struct.unpack_from(">I", ver, 0)[0] == 1
        assert ver[4] == 1, "1057 hasRealMergedData must be 1: the composite is real"
    icc = wk.resource(1039)
    if icc is not None:
        # Little CMS (through Pillow) must read it as an RGB display profile.
        import io
        from PIL import ImageCms
        prof = ImageCms.ImageCmsProfile(io.BytesIO(bytes(icc)))
        assert prof.profile.xcolor_space.strip() == "RGB", prof.profile.xcolor_space
        assert prof.profile.device_class.strip() == "mntr", prof.profile.device_class


def check_structure(wk: psd_walk.Walk, doc: Doc, rle_expected: bool | None = None):
    """Profile checks on a walked file against its Doc. rle_expected: True/False asserts
    the compression of every non-empty layer channel; None allows 0 or 1."""
    psb = uses_psb(doc)
    assert wk.version == (2 if psb else 1), f"version {wk.version}, PSB expected: {psb}"
    assert (wk.width, wk.height, wk.depth) == (doc.width, doc.height, doc.depth)
    assert wk.channels == (4 if doc.has_alpha else 3), f"header channels {wk.channels}"
    if doc.depth == 32:
        assert wk.color_mode_length in (0, 112), f"colour-mode data {wk.color_mode_length}"
    else:
        assert wk.color_mode_length == 0, f"colour-mode data {wk.color_mode_length}"
    check_resources(wk)
    assert wk.layer_section_length % 4 == 0, \
        f"layer-and-mask section length {wk.layer_section_length} not 4-aligned"
    assert wk.composite_compression in (0, 1)
    if doc.rle is False:
        assert wk.composite_compression == 0, "rle=false: the composite must be raw too"

    source = records_source(doc)
    if source is None:
        assert wk.layer_info is None and wk.layer_info_length == 0, "layers in an empty doc"
        return
    assert wk.layer_info is not None, "no layer records found"
    assert wk.layer_info.source == source, \
        f"records in {wk.layer_info.source}, expected {source}"
    if source != "section":
        assert wk.layer_info_length == 0, "layer info must be empty beside Lr16/Lr32"
        assert wk.global_blocks and wk.global_blocks[0].key == source.encode(), \
            f"{source} must be the first global block (ImageMagick looks only there)"
        assert wk.global_mask_length == 0
    info = wk.layer_info
    assert info.length % 4 == 0
    expected = file_records(doc.layers)
    assert len(info.records) == len(expected), \
        f"{len(info.records)} records, expected {len(expected)}"
    if doc.has_alpha:
        assert info.count == -len(expected), f"layer count {info.count}: must be negative"
    else:
        assert info.count == len(expected), f"layer count {info.count}"

    ids = []
    for rec, (kind, src) in zip(info.records, expected):
        where = f"record {kind} {src.name!r}"
        assert [c.id for c in rec.channels] == [-1, 0, 1, 2], \
            f"{where}: channels {[c.id for c in rec.channels]}"
        assert rec.filler == 0, f"{where}: filler {rec.filler}"
        assert rec.flags & ~0x1B == 0, f"{where}: undocumented flag bits {rec.flags:#x}"
        assert rec.unicode_name is not None, f"{where}: no luni block"
        assert rec.layer_id, f"{where}: no lyid block (or id 0)"
        ids.append(rec.layer_id)
        assert all(c.compression in (0, 1) for c in rec.channels), \
            f"{where}: compression {[c.compression for c in rec.channels]}"
        if kind == "divider":
            assert rec.section_type == 3, f"{where}: lsct type {rec.section_type}"
            assert rec.pascal_name == b"</Layer group>", f"{where}: {rec.pascal_name!r}"
            assert rec.unicode_name == "</Layer group>", f"{where}: luni {rec.unicode_name!r}"
        else:
            assert rec.unicode_name == src.name, f"{where}: luni {rec.unicode_name!r}"
            assert rec.pascal_name.isascii() and ascii_name_ok(rec.pascal_name, src.name), \
                f"{where}: Pascal name {rec.pascal_name!r}, expected {pascal_name(src.name)!r}"
            if src.id:
                assert rec.layer_id == src.id, f"{where}: lyid {rec.layer_id} != {src.id}"
            assert rec.opacity == src.opacity, f"{where}: opacity {rec.opacity}"
            assert bool(rec.flags & 0x02) == src.hidden, f"{where}: flags {rec.flags:#x}"
        if kind == "layer":
            assert rec.section_type in (None, 0), f"{where}: lsct {rec.section_type}"
            assert (rec.left, rec.top, rec.right, rec.bottom) == tuple(src.rect) or \
                src.empty and rec.width * rec.height == 0, \
                f"{where}: rect {(rec.left, rec.top, rec.right, rec.bottom)}"
            assert rec.blend_key == blend_key(src.blend), f"{where}: key {rec.blend_key!r}"
            assert rec.clipping == (1 if src.clipped else 0), f"{where}: clip {rec.clipping}"
            assert not rec.flags & 0x10, f"{where}: 'pixel data irrelevant' on a layer"
            if src.empty:
                assert all(c.length == 2 for c in rec.channels), f"{where}: empty lengths"
            elif rle_expected is not None:
                want = 1 if rle_expected else 0
                assert [c.compression for c in rec.channels] == [want] * 4, \
                    f"{where}: compression {[c.compression for c in rec.channels]}"
        else:
            assert (rec.left, rec.top, rec.right, rec.bottom) == (0, 0, 0, 0), \
                f"{where}: marker rectangle"
            assert rec.flags & 0x18 == 0x18, f"{where}: marker flags {rec.flags:#x}"
            assert all(c.length == 2 for c in rec.channels), f"{where}: marker channels"
        if kind == "folder":
            want = blend_key(src.blend, group=True)
            assert rec.section_type == (2 if src.closed else 1), \
                f"{where}: lsct type {rec.section_type}"
            assert rec.section_blend == want, f"{where}: lsct blend {rec.section_blend!r}"
            assert rec.blend_key in (b"norm", want), f"{where}: record key {rec.blend_key!r}"
    assert len(set(ids)) == len(ids), f"lyid not unique: {ids}"


def check_samples(wk: psd_walk.Walk, doc: Doc):
    """Decode every layer channel and the composite with the walker's own decoder and
    compare with the sources: layers bit-exact, composite un-matted within tolerance."""
    for rec, (kind, src) in zip(wk.records, file_records(doc.layers)):
        if kind != "layer" or src.empty:
            continue
        got = psd_walk.decode_rgba(wk, rec)
        want = src.planes(doc.depth)
        assert got.dtype == want.dtype
        assert np.array_equal(got.view(np.uint8), np.ascontiguousarray(want).view(np.uint8)),\
            f"layer {src.name!r}: stored samples differ from the source"
    stored = psd_walk.decode_composite(wk)
    want = doc.composite_planes()
    if doc.has_alpha:
        assert np.array_equal(stored[3], want[3]), "composite alpha differs"
        got = unmatte(stored, doc.depth)
        a = got[..., 3]
        src = want[:3].transpose(1, 2, 0).astype(np.float64) / \
            (1.0 if doc.depth == 32 else np.iinfo(DTYPES[doc.depth]).max)
        diff = np.abs(got[..., :3] - src).max(axis=-1)
        tol = composite_tolerance(doc.depth, a)
        bad = (a > 0) & (diff > tol)
        assert not bad.any(), (
            f"stored composite is not the source matted over white at {np.argwhere(bad)[:5]}"
            f" (max error {diff[a > 0].max():.6f})")
        fully = a == 0
        if fully.any():
            white = 1.0
            assert np.allclose(stored[:3].transpose(1, 2, 0)[fully] /
                               (1.0 if doc.depth == 32 else
                                np.iinfo(DTYPES[doc.depth]).max), white), \
                "transparent composite pixels must be stored white (matted)"
    else:
        assert np.array_equal(stored, want[:3]), "opaque composite differs from the source"


def check_file(path, doc: Doc, rle_expected: bool | None = None) -> psd_walk.Walk:
    wk = psd_walk.walk(path)
    check_structure(wk, doc, rle_expected)
    check_samples(wk, doc)
    return wk


# --- reader checks (psd-tools, OIIO) shared by the test files ------------------------------

def pixel_layers(doc: Doc):
    """The Doc's non-group layers in psd-tools' descendants() order (depth-first, bottom
    first, a group before its children)."""
    return [l for _d, l in walk_layers(doc.layers) if not l.is_group]


def assert_unit_close(got: np.ndarray, want_samples: np.ndarray, depth: int, what: str):
    """psd-tools float 0..1 (h, w, 4) against native samples (4, h, w): 8-bit exact after
    rounding, 16-bit within 1/65535 (psd-tools divides in float32), 32-bit exact float."""
    want = np.ascontiguousarray(want_samples).transpose(1, 2, 0)
    assert got.shape == want.shape, f"{what}: shape {got.shape}, expected {want.shape}"
    if depth == 32:
        bad = ~((got == want) | (np.isnan(got) & np.isnan(want)))
    elif depth == 16:
        bad = np.abs(got.astype(np.float64) * 65535.0 - want) > 1.0
    else:
        bad = np.rint(got.astype(np.float64) * 255.0) != want
    assert not bad.any(), (f"{what}: {bad.sum()} samples differ, first at (y, x, c) "
                           f"{tuple(np.argwhere(bad)[0])}: got {got[bad][0]}, "
                           f"source {want[bad][0]}")


def check_psd_tools_layers(psd, doc: Doc):
    """Tree, names, and every pixel layer's numpy() against its source planes."""
    assert psd_tools_tree(psd) == expected_tree(doc.layers), "psd-tools tree differs"
    got = [l for l in psd.descendants() if not l.is_group()]
    srcs = pixel_layers(doc)
    assert [l.name for l in got] == [s.name for s in srcs]
    for layer, src in zip(got, srcs):
        if src.empty:
            assert not layer.has_pixels(), f"{src.name!r}: empty layer has pixels"
            continue
        assert layer.has_pixels(), f"{src.name!r}: no pixels"
        l, t, r, b = src.rect
        assert layer.bbox == (l, t, r, b), f"{src.name!r}: bbox {layer.bbox}"
        assert_unit_close(strict_numpy(layer), src.planes(doc.depth), doc.depth,
                          f"psd-tools layer {src.name!r}")


def check_oiio_composite(sub: dict, doc: Doc):
    """OIIO subimage 0 (read with UnassociatedAlpha) against the Doc's straight composite."""
    d = doc.depth
    want = doc.composite_planes()
    assert sub["format"] == OIIO_FORMAT[d]
    assert (sub["x"], sub["y"], sub["w"], sub["h"]) == (0, 0, doc.width, doc.height)
    assert sub["nch"] == (4 if doc.has_alpha else 3), f"composite channels {sub['nch']}"
    got = to_unit(sub["pixels"], d)
    src = to_unit(want, d).transpose(1, 2, 0)
    if not doc.has_alpha:
        assert np.array_equal(sub["pixels"], want[:3].transpose(1, 2, 0)), "opaque composite"
        return
    assert np.array_equal(sub["pixels"][..., 3], want[3]), "OIIO composite alpha"
    a = src[..., 3]
    diff = np.abs(got[..., :3] - src[..., :3]).max(axis=-1)
    bad = (a > 0) & (diff > composite_tolerance(d, a))
    assert not bad.any(), (f"OIIO composite colour (un-matted) off at {np.argwhere(bad)[:3]}"
                           f", max {diff[a > 0].max():.6f}")


def check_oiio_file(path, doc: Doc):
    """docs/psd-format.md §8.6 for a layout OIIO 2.4 reads (8-bit, or 16/32-bit in-section): one
    subimage per record in file order, group markers included, with name, origin, size,
    format and (unassociated) pixels equal to the source; subimage 0 the composite."""
    subs = oiio_subimages(path)
    recs = file_records(doc.layers)
    assert len(subs) == 1 + len(recs), f"{len(subs)} subimages for {len(recs)} records"
    check_oiio_composite(subs[0], doc)
    for sub, (kind, src) in zip(subs[1:], recs):
        name = "</Layer group>" if kind == "divider" else pascal_name(src.name).decode()
        assert (sub["name"] or "") == name, f"OIIO name {sub['name']!r}, expected {name!r}"
        assert sub["format"] == OIIO_FORMAT[doc.depth] and sub["nch"] == 4, sub
        assert sub["channelnames"] == ["R", "G", "B", "A"], sub["channelnames"]
        if kind != "layer" or src.empty:
            assert sub["w"] * sub["h"] == 0, f"{kind} {src.name!r}: {sub['w']}x{sub['h']}"
            continue
        l, t, r, b = src.rect
        assert (sub["x"], sub["y"], sub["w"], sub["h"]) == (l, t, r - l, b - t), \
            f"OIIO {src.name!r}: origin/size {(sub['x'], sub['y'], sub['w'], sub['h'])}"
        want = np.ascontiguousarray(src.planes(doc.depth)).transpose(1, 2, 0)
        assert np.array_equal(sub["pixels"].view(np.uint8), np.ascontiguousarray(want).view(
            np.uint8)), f"OIIO layer {src.name!r}: pixels differ from the source"
    return subs
