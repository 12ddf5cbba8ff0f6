"""Check 10 (docs/psd-format.md §8.9, §4 "Row limits"): long rows.

- PSD: a packed row must fit the 16-bit row count, so a channel whose worst-case PackBits row
  (n + ceil(n/128) bytes) could pass 65535 is written raw: at 32 bits that is 16257 px and up.
- oiio24Safe (default on): rows OIIO 2.4 cannot read are written raw. docs/psd-format.md says: over
  65535 unpacked bytes, which it silently corrupts (OIIO #3806); measured here, it also
  fails on packed rows over 65535 bytes (see SAFE below). Matters in PSB only (in PSD the
  first rule already covers it).
- With oiio24Safe off those rows are RLE (valid PSB, 4-byte counts): psd-tools reads them
  exactly, and OIIO 2.4 returns wrong pixels -- asserted, as docs/psd-format.md records it,
  so a fixed OIIO (2.5+) makes this test fail and get revisited.
The compression is a function of width, depth and format only (docs/psd-output.md).
"""

import numpy as np
import pytest

from psd_checks import check_file, check_oiio_file, check_psd_tools_layers
from psd_doc import Doc, Layer, oiio_subimages, open_psd_tools, random_planes


def _wide_doc(depth, width, seed, **kw) -> Doc:
    rng = np.random.default_rng(seed)
    px = random_planes(rng, depth, width, 2)
    px[:, 1, : width // 2] = px[:, 1, :1]   # half a row of one value: RLE gains, raw doesn't
    comp = random_planes(rng, depth, width, 2, "opaque")
    return Doc(width, 2, depth, [Layer("wide", (0, 0, width, 2), px),
                                 Layer("narrow", (3, 0, 40, 2), random_planes(rng, depth,
                                                                              37, 2))],
               composite=comp, layout="in-section", **kw)


def _compressions(wk):
    return [ch.compression for ch in wk.records[0].channels], \
        [ch.compression for ch in wk.records[1].channels], wk.composite_compression


@pytest.mark.parametrize("safe", [True, False])
def test_32bit_psd_20000_wide_falls_back_to_raw(psdgen, safe):
    doc = _wide_doc(32, 20000, 1, oiio24_safe=safe)
    path = psdgen(doc)
    wk = check_file(path, doc)
    # The wide layer and the composite raw, the narrow layer still RLE: per channel width.
    assert _compressions(wk) == ([0] * 4, [1] * 4, 0)
    check_psd_tools_layers(open_psd_tools(path), doc)
    check_oiio_file(path, doc)


@pytest.mark.parametrize("safe", [True, False])
def test_32bit_psd_row_count_boundary(psdgen, safe):
    for width, want in ((16256, 1), (16257, 0)):     # 16256*4 + 508 = 65532; 16257: 65537
        doc = _wide_doc(32, width, 2, oiio24_safe=safe)
        wk = check_file(psdgen(doc, f"w{width}"), doc)
        assert _compressions(wk)[0] == [want] * 4, (width, _compressions(wk))
        if want == 1:
            assert max(max(ch.row_counts) for ch in wk.records[0].channels) <= 65535


def test_16bit_psd_30000_wide_stays_rle(psdgen):
    """16-bit rows at the PSD limit (60000 bytes) always fit the 16-bit counts."""
    doc = _wide_doc(16, 30000, 3)
    path = psdgen(doc)
    wk = check_file(path, doc)
    assert _compressions(wk) == ([1] * 4, [1] * 4, 1)
    check_psd_tools_layers(open_psd_tools(path), doc)
    check_oiio_file(path, doc)


# OIIO 2.4 in PSB, measured here on random rows: it fails ("unable to decode packbits") on
# any RLE row whose *packed* length passes 65535 bytes, as well as corrupting rows over 65535
# unpacked bytes. A rule that is a function of the width alone must therefore take the
# worst case, n + ceil(n/128) <= 65535, the PSD rule: the last safe RLE row is 65026 bytes
# (8-bit 65026 px, 16-bit 32513 px, 32-bit 16256 px). docs/psd-format.md §4 names only the unpacked
# limit; the writer takes the worst case, so the widths in between are raw and readable --
# test_oiio24_safe_psb_gap below (it failed before the writer took the worst case).
SAFE = [(8, 65026, 65536), (16, 32513, 32768), (32, 16256, 16384)]
GAP = [(8, 65027), (8, 65535), (16, 32767), (32, 16383)]


@pytest.mark.parametrize("depth,last_rle,first_raw", SAFE, ids=[f"{d}bit" for d, *_ in SAFE])
def test_oiio24_safe_psb_rows_read_exactly(psdgen, depth, last_rle, first_raw):
    for width, want in ((last_rle, 1), (first_raw, 0)):
        doc = _wide_doc(depth, width, 4, format="psb")
        path = psdgen(doc, f"w{width}")
        wk = check_file(path, doc)
        assert wk.psb and _compressions(wk) == ([want] * 4, [1] * 4, want), \
            (width, _compressions(wk))
        check_oiio_file(path, doc)        # exact either way: that is what the rule is for


@pytest.mark.parametrize("depth,width", GAP, ids=[f"{d}bit-{w}" for d, w in GAP])
def test_oiio24_safe_psb_gap(psdgen, depth, width):
    doc = _wide_doc(depth, width, 6, format="psb")
    path = psdgen(doc)
    wk = check_file(path, doc)
    assert _compressions(wk)[0] == [0] * 4, f"{width} px at {depth} bits written RLE"
    check_oiio_file(path, doc)


def test_unsafe_long_rle_rows(psdgen):
    doc = _wide_doc(32, 16384, 5, format="psb", oiio24_safe=False)
    path = psdgen(doc)
    wk = check_file(path, doc)            # the walker decodes the long RLE rows exactly
    assert _compressions(wk) == ([1] * 4, [1] * 4, 1)
    # 16384 floats = 65536 bytes per row, random: packed rows pass 65535 bytes too.
    assert max(max(ch.row_counts) for ch in wk.records[0].channels) > 65535
    check_psd_tools_layers(open_psd_tools(path), doc)
    # OIIO 2.4: RLE rows over 65535 unpacked bytes come back wrong (OIIO #3806,
    # docs/psd-format.md §4).
    subs = oiio_subimages(path)
    got = subs[1]["pixels"]
    want = doc.layers[0].pixels.transpose(1, 2, 0)
    assert got.shape == want.shape
    assert not np.array_equal(got, want), \
        "OIIO read long RLE rows correctly: no longer OIIO 2.4? revisit oiio24Safe"
    # ... while the narrow layer of the same file reads exactly.
    assert np.array_equal(subs[2]["pixels"], doc.layers[1].pixels.transpose(1, 2, 0))
