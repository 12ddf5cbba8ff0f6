"""Checks 2 and 3 (docs/psd-format.md §8.2): layer names, non-ASCII included, and a group
tree nested two deep, as psd-tools and OIIO 2.4 read them.

psd-tools takes names from 'luni' and builds the tree from 'lsct'; OIIO 2.4 has no tree and
shows every record (group markers too) in file order under its ASCII Pascal name, so for OIIO
the expected names are the writer's ASCII form ('_' per other code point), not the real ones.
"""

import numpy as np
import pytest

from psd_checks import check_file
from psd_doc import (Doc, Group, Layer, expected_tree, file_records, oiio_subimages,
                     open_psd_tools, pascal_name, psd_tools_tree, random_planes, rich_doc)

NAMES = ["plain", "Grp ü漢", "emoji 🎨 pair", "Ελληνικά", "x" * 300, "", "tab\there",
         "</Layer group>", "abcd"]


def _named_doc(depth: int) -> Doc:
    rng = np.random.default_rng(20)
    layers = [Layer(n, (i, 0, i + 2, 2), random_planes(rng, depth, 2, 2))
              for i, n in enumerate(NAMES)]
    layers.append(Group("Grp ü漢", [Layer("ñ inside", (0, 0, 1, 1), constant=(1, 0, 0, 1))]))
    return Doc(12, 3, depth, layers, layout="in-section")


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_names_psd_tools_and_oiio(psdgen, depth):
    doc = _named_doc(depth)
    path = psdgen(doc)
    check_file(path, doc)
    psd = open_psd_tools(path)
    # psd-tools: the real (Unicode) names, from luni, the 300-character one uncut.
    assert [l.name for l in psd.descendants()] == [n for _d, _k, n in expected_tree(doc.layers)]
    # OIIO 2.4: the Pascal bytes verbatim; ASCII-only, so the binding decodes them.
    subs = oiio_subimages(path, read_pixels=False)
    want = [("</Layer group>" if kind == "divider" else pascal_name(src.name).decode())
            for kind, src in file_records(doc.layers)]
    assert [s["name"] or "" for s in subs[1:]] == want
    assert "Grp __" in want and "emoji _ pair" in want and "x" * 255 in want


def _tree_doc(depth: int, layout=None) -> Doc:
    rng = np.random.default_rng(21)

    def lay(name, rect):
        return Layer(name, rect, random_planes(rng, depth, rect[2] - rect[0],
                                               rect[3] - rect[1]))

    layers = [
        lay("bottom", (0, 0, 8, 8)),
        Group("outer ü", [
            lay("o1", (0, 0, 4, 4)),
            Group("inner 漢", [lay("i1", (1, 1, 3, 3)), lay("i2", (2, 2, 6, 6))], closed=True),
            Group("inner empty", []),
            lay("o2", (4, 4, 8, 8)),
        ]),
        Group("second top-level", [lay("s1", (0, 4, 4, 8))], blend="multiply"),
        lay("top", (3, 3, 5, 5)),
    ]
    return Doc(8, 8, depth, layers, composite=random_planes(rng, depth, 8, 8), layout=layout)


@pytest.mark.parametrize("depth,layout", [(8, None), (16, None), (32, None),
                                          (16, "in-section"), (32, "in-section")])
def test_nested_groups_psd_tools(psdgen, depth, layout):
    doc = _tree_doc(depth, layout)
    path = psdgen(doc)
    check_file(path, doc)
    psd = open_psd_tools(path)
    assert psd_tools_tree(psd) == expected_tree(doc.layers)
    assert psd_tools_tree(psd) == [
        (0, "pixel", "bottom"), (0, "group", "outer ü"), (1, "pixel", "o1"),
        (1, "group", "inner 漢"), (2, "pixel", "i1"), (2, "pixel", "i2"),
        (1, "group", "inner empty"), (1, "pixel", "o2"),
        (0, "group", "second top-level"), (1, "pixel", "s1"), (0, "pixel", "top")]
    # psd-tools indexes bottom-first: psd[0] is the bottom layer, the last is the top.
    assert psd[0].name == "bottom" and psd[-1].name == "top"
    inner = psd[1][1]
    assert inner.name == "inner 漢" and [c.name for c in inner] == ["i1", "i2"]
    assert inner.parent.name == "outer ü" and inner.parent.parent is psd
    assert len(psd[1][2]) == 0, "empty group gained children"
    # lsct type 1 (open) / 2 (closed), as psd-tools reports it.
    assert psd[1].open_folder and not inner.open_folder


def test_nested_groups_oiio_order(psdgen):
    """OIIO 2.4 has no hierarchy: it lists the records, markers included, bottom first."""
    doc = _tree_doc(8)
    subs = oiio_subimages(psdgen(doc), read_pixels=False)
    assert [s["name"] for s in subs[1:]] == [
        "bottom", "</Layer group>", "o1", "</Layer group>", "i1", "i2", "inner _",
        "</Layer group>", "inner empty", "o2", "outer _", "</Layer group>", "s1",
        "second top-level", "top"]


def test_rich_tree_both_layouts_agree(psdgen):
    """16-bit: the Lr16 block and the in-section layout give psd-tools the same tree."""
    trees = [psd_tools_tree(open_psd_tools(psdgen(rich_doc(16, layout=lay), f"d{lay}")))
             for lay in (None, "in-section")]
    assert trees[0] == trees[1] == expected_tree(rich_doc(16).layers)
