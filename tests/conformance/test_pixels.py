"""Check 6 (docs/psd-format.md §8.4, §8.6): layer pixel values per depth 8/16/32, read by
psd-tools (layer.numpy()) and by OIIO 2.4 (one subimage per record, UnassociatedAlpha)
against the numpy planes the document was made from.

The sources cover random samples with alpha 0 and full, a layer partly off the canvas and one
beyond it, an empty layer, constant channels, 32-bit values above 1.0 and 0.1 (inexact in
binary). OIIO 2.4 reads 16/32-bit layers only from the layer-info section
(docs/psd-format.md §3.7), so the OIIO half uses layout "in-section"; the Photoshop layout is
covered in test_depth_matrix.
"""

import numpy as np
import pytest

from psd_checks import check_oiio_file, check_psd_tools_layers
from psd_doc import Doc, Layer, oiio_subimages, open_psd_tools, rich_doc, strict_numpy


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_layer_pixels_psd_tools(psdgen, depth):
    doc = rich_doc(depth, seed=60 + depth)
    check_psd_tools_layers(open_psd_tools(psdgen(doc)), doc)


@pytest.mark.parametrize("depth", [8, 16, 32])
def test_layer_pixels_oiio(psdgen, depth):
    doc = rich_doc(depth, seed=70 + depth, layout="in-section")
    check_oiio_file(psdgen(doc), doc)


def test_32bit_special_floats(psdgen):
    """32-bit samples are stored as given: negative, > 1, tiny, exact binary fractions."""
    vals = np.array([-0.5, 0.0, 1e-30, 0.1, 0.5, 1.0, 3.75, 1e6], np.float32)
    px = np.stack([vals, vals[::-1], vals * 2, np.clip(vals, 0, 1)]).reshape(4, 1, 8)
    doc = Doc(8, 1, 32, [Layer("floats", (0, 0, 8, 1), px.copy())],
              composite=np.stack([np.clip(vals, 0, 1)] * 3 + [np.ones(8, np.float32)])
              .reshape(4, 1, 8), layout="in-section")
    path = psdgen(doc)
    got = strict_numpy(open_psd_tools(path)[0])
    assert np.array_equal(got.transpose(2, 0, 1), px)
    sub = oiio_subimages(path)[1]
    assert np.array_equal(sub["pixels"].transpose(2, 0, 1), px)


def test_oiio_premultiplies_without_unassociated_alpha(psdgen):
    """docs/psd-format.md §6: OIIO hands layer pixels back premultiplied unless asked not to;
    the file itself stores straight colour (the walker checks that in check_file)."""
    px = np.array([200, 100, 50, 128], np.uint8).reshape(4, 1, 1).repeat(2, axis=2)
    doc = Doc(2, 1, 8, [Layer("half", (0, 0, 2, 1), px.copy())])
    path = psdgen(doc)
    straight = oiio_subimages(path, unassociated=True)[1]["pixels"]
    assoc = oiio_subimages(path, unassociated=False)[1]["pixels"]
    assert straight[0, 0].tolist() == [200, 100, 50, 128]
    assert np.abs(assoc[0, 0, :3].astype(int) - np.rint(np.array([200, 100, 50]) * 128 / 255)
                  ).max() <= 1
