"""Check 9 (docs/psd-format.md §8.8): depth 8/16/32 x channel compression RLE/raw x 16/32-bit layer
layout (Photoshop's Lr16/Lr32 block, the default, and in the layer-info section), each read by
the walker, psd-tools 1.26 and OIIO 2.4.

Who reads what (docs/psd-format.md §3.7): psd-tools reads both layouts. OIIO 2.4 reads only the
in-section one; with Lr16/Lr32 it shows the composite alone, and without its alpha channel
because the negative layer count sits inside the block (OIIO #3900/#4205, fixed in 2.6). The
test asserts exactly that behaviour for the Lr16/Lr32 files, so a newer OIIO (or a writer
change) makes it fail and this comment get revisited.
"""

import numpy as np
import pytest

import psd_walk
from psd_checks import check_file, check_oiio_file, check_psd_tools_layers
from psd_doc import oiio_subimages, open_psd_tools, records_source, rich_doc

MATRIX = [(d, rle, lay) for d in (8, 16, 32) for rle in (True, False)
          for lay in ("photoshop", "in-section")]


@pytest.mark.parametrize("depth,rle,layout", MATRIX,
                         ids=[f"{d}-{'rle' if r else 'raw'}-{l}" for d, r, l in MATRIX])
def test_depth_compression_layout(psdgen, depth, rle, layout):
    doc = rich_doc(depth, seed=100 + depth, rle=rle, layout=layout)
    path = psdgen(doc)
    wk = check_file(path, doc, rle_expected=rle)
    assert wk.composite_compression == (1 if rle else 0)
    source = records_source(doc)
    assert source == ("section" if depth == 8 or layout == "in-section"
                      else f"Lr{depth}"), source
    check_psd_tools_layers(open_psd_tools(path), doc)
    if source == "section":
        check_oiio_file(path, doc)
        return
    # OIIO 2.4 and the Lr16/Lr32 block: composite only, RGB without alpha (see above).
    subs = oiio_subimages(path)
    assert len(subs) == 1, f"OIIO 2.4 saw {len(subs)} subimages in an {source} file"
    assert subs[0]["nch"] == 3 and subs[0]["channelnames"] == ["R", "G", "B"]
    # Without alpha nothing is un-matted: OIIO returns the stored (white-matted) colour.
    stored = psd_walk.decode_composite(wk)
    assert np.array_equal(subs[0]["pixels"], stored[:3].transpose(1, 2, 0))


@pytest.mark.parametrize("depth", [16, 32])
def test_layouts_hold_the_same_layers(psdgen, depth):
    """The two layouts differ only in where the layer-info body sits: same records, same
    channel bytes."""
    walks = [psd_walk.walk(psdgen(rich_doc(depth, seed=7, layout=lay), lay))
             for lay in ("photoshop", "in-section")]
    a, b = (w.layer_info for w in walks)
    assert (a.source, b.source) == (f"Lr{depth}", "section")
    assert a.count == b.count and a.length == b.length
    assert walks[0].buf[a.offset:a.offset + a.length] == walks[1].buf[b.offset:b.offset + b.length]
