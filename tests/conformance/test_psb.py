"""Check 8 (docs/psd-format.md §8.7, §0, §1): PSB.

- The same document as PSD and as PSB: identical psd-tools trees and pixels, identical OIIO
  subimages; the walker checks PSB's 8-byte lengths and 4-byte RLE counts.
- A 30001 x 2 document (auto format: PSB). psd-tools 1.26 parses it but refuses to decode
  pixels of anything over 30000 px, PSB included (a deliberate guard, docs/psd-format.md §1):
  the test asserts that refusal and decodes through its low-level ChannelData.get_data /
  ImageData.get_data instead, which docs/psd-format.md says work. OIIO 2.4 reads it whole.
- PSD asked for 30001 px: refused with a one-line error naming the file and the limit, and
  no file (nor temporary) left behind.
"""

import numpy as np
import pytest

import psd_walk
from psd_checks import check_file, check_oiio_file, check_psd_tools_layers
from psd_doc import (Doc, Layer, open_psd_tools, psd_tools_tree, random_planes, rich_doc,
                     strict_numpy)


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_psb_matches_psd(psdgen, depth):
    layout = None if depth == 8 else "in-section"
    docs = {fmt: rich_doc(depth, seed=80 + depth, format=fmt, layout=layout)
            for fmt in ("psd", "psb")}
    paths = {fmt: psdgen(d, fmt) for fmt, d in docs.items()}
    walks = {fmt: check_file(paths[fmt], docs[fmt]) for fmt in paths}
    assert (walks["psd"].version, walks["psb"].version) == (1, 2)
    assert paths["psb"].suffix == ".psb"
    psds = {fmt: open_psd_tools(p) for fmt, p in paths.items()}
    assert psds["psb"].version == 2
    assert psd_tools_tree(psds["psd"]) == psd_tools_tree(psds["psb"])
    check_psd_tools_layers(psds["psb"], docs["psb"])
    for a, b in zip(psds["psd"].descendants(), psds["psb"].descendants()):
        assert (a.name, a.blend_mode, a.opacity, a.visible, a.bbox) == \
            (b.name, b.blend_mode, b.opacity, b.visible, b.bbox)
    subs = {fmt: check_oiio_file(p, docs[fmt]) for fmt, p in paths.items()}
    assert len(subs["psd"]) == len(subs["psb"])
    for a, b in zip(subs["psd"], subs["psb"]):
        assert {k: v for k, v in a.items() if k != "pixels"} == \
            {k: v for k, v in b.items() if k != "pixels"}
        assert (a["pixels"] is None and b["pixels"] is None) or \
            np.array_equal(a["pixels"], b["pixels"])


def test_psb_photoshop_layout_lr16(psdgen):
    """Lr16 in PSB: its length field is 8 bytes by key (docs/psd-format.md §0); psd-tools
    reads it."""
    doc = rich_doc(16, seed=3, format="psb")
    path = psdgen(doc)
    wk = check_file(path, doc)
    assert wk.psb and wk.global_blocks[0].key == b"Lr16"
    assert wk.global_blocks[0].data_offset - wk.global_blocks[0].offset == 16
    check_psd_tools_layers(open_psd_tools(path), doc)


WIDE = 30001


@pytest.fixture(scope="module")
def wide(module_psdgen):
    rng = np.random.default_rng(30001)
    full = random_planes(rng, 8, WIDE, 2)
    full[:, :, 1000:9000] = 77          # long runs, so RLE rows differ from raw ones
    tail = random_planes(rng, 8, 11, 1)
    comp = random_planes(rng, 8, WIDE, 2)
    comp[3] = np.where(comp[3] > 127, 255, 128).astype(np.uint8)
    doc = Doc(WIDE, 2, 8, [Layer("full width", (0, 0, WIDE, 2), full),
                           Layer("at the far end", (WIDE - 11, 1, WIDE, 2), tail)],
              composite=comp)
    return doc, module_psdgen(doc, "wide")


def test_wide_psb_structure(wide):
    doc, path = wide
    assert doc.format is None                 # auto: PSB because 30001 > 30000
    wk = check_file(path, doc, rle_expected=True)
    assert wk.version == 2 and wk.width == WIDE
    assert max(c for rec in wk.records for ch in rec.channels
               for c in (ch.row_counts or [0])) < 30001 + 30001 // 128 + 1


def test_wide_psb_oiio(wide):
    doc, path = wide
    check_oiio_file(path, doc)


def test_wide_psb_psd_tools(wide):
    doc, path = wide
    psd = open_psd_tools(path)
    assert psd.version == 2 and psd.size == (WIDE, 2)
    assert [l.name for l in psd] == ["full width", "at the far end"]
    assert psd[1].bbox == (WIDE - 11, 1, WIDE, 2)
    # The high-level API refuses to decode more than 30000 px per axis (docs/psd-format.md §1).
    with pytest.raises(ValueError, match="30"):
        strict_numpy(psd[0])
    with pytest.raises(ValueError, match="30"):
        strict_numpy(psd)
    # Its low-level decoders do not, and give the exact samples.
    rec = psd._record
    info = rec.layer_and_mask_information.layer_info
    for i, src in enumerate(doc.layers):
        lr = info.layer_records[i]
        w, h = lr.width, lr.height
        ids = [c.id.value if hasattr(c.id, "value") else int(c.id) for c in lr.channel_info]
        assert ids == [-1, 0, 1, 2]
        planes = {cid: np.frombuffer(cd.get_data(w, h, 8, rec.header.version), np.uint8)
                  .reshape(h, w) for cid, cd in zip(ids, info.channel_image_data[i])}
        want = src.planes(8)
        for k, cid in enumerate((0, 1, 2, -1)):
            assert np.array_equal(planes[cid], want[k]), f"{src.name!r} channel {cid}"
    merged = rec.image_data.get_data(rec.header)
    stored = psd_walk.decode_composite(psd_walk.walk(path))
    assert [bytes(p) for p in merged] == [stored[c].tobytes() for c in range(4)]


def test_psd_refuses_30001(psdgen):
    for size in ((WIDE, 2), (2, WIDE)):
        doc = Doc(*size, 8, [Layer("x", (0, 0, 1, 1))], composite_constant=(0, 0, 0, 1),
                  format="psd")
        proc, target = psdgen.run(doc, f"refuse{size[0]}")
        assert proc.returncode == 1
        err = proc.stderr.strip()
        assert len(err.splitlines()) == 1, err
        assert str(target) in err and "30000" in err and "PSB" in err, err
        assert not any(target.parent.glob("*.ps*")) and \
            not any(p.name.startswith(".") for p in target.parent.iterdir()), \
            list(target.parent.iterdir())


def test_psb_limit(psdgen):
    """PSB sides stop at 300000 px (docs/psd-format.md §0); refused before any pixel is touched."""
    doc = Doc(300001, 1, 8, [], composite_constant=(0, 0, 0, 1))
    proc, target = psdgen.run(doc)
    assert proc.returncode == 1 and "300000" in proc.stderr and not target.exists()
