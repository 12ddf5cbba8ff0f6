"""Check 10, cross-reader (docs/psd-format.md §8.10, §6): ImageMagick 6 (`identify`,
`convert`) reads the files: frame 0 is the composite, then one frame per non-empty layer
record (group markers and empty layers dropped), labelled with the Pascal name, with the
layer's size and offset; hidden layers get compose None. IM reads both 16/32-bit layouts
(docs/psd-format.md §3.7).

GIMP is not installed on this machine: docs/psd-format.md's GIMP claims stay untested here.
Debian's ImageMagick policy caps sides at 16K px (docs/psd-format.md §1), so the documents
are small.
"""

import os
import subprocess

import numpy as np
import pytest

from psd_doc import (composite_tolerance, pascal_name, rich_doc, to_unit, walk_layers)


@pytest.fixture(scope="module")
def identify_bin(convert_bin):
    path = os.path.join(os.path.dirname(convert_bin), "identify")
    assert os.access(path, os.X_OK), f"no identify beside {convert_bin}"
    return path


def _identify(identify_bin, path):
    proc = subprocess.run([identify_bin, "-format", "%s|%l|%W|%H|%X|%Y|%z|%[compose]\n",
                           str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "error" not in proc.stderr.lower(), proc.stderr
    return [line.split("|") for line in proc.stdout.splitlines()]


CASES = [(8, None, None), (16, None, None), (16, "in-section", None), (32, None, None),
         (32, "in-section", None), (8, None, "psb"), (16, None, "psb")]


@pytest.mark.parametrize("depth,layout,fmt", CASES,
                         ids=[f"{d}-{l or 'photoshop'}-{f or 'psd'}" for d, l, f in CASES])
def test_identify_lists_layers(psdgen, identify_bin, depth, layout, fmt):
    doc = rich_doc(depth, seed=90 + depth, layout=layout, format=fmt)
    frames = _identify(identify_bin, psdgen(doc))
    layers = [l for _d, l in walk_layers(doc.layers) if not l.is_group and not l.empty]
    assert len(frames) == 1 + len(layers), [f[1] for f in frames]
    assert frames[0][2:7] == [str(doc.width), str(doc.height), "+0", "+0", str(depth)]
    for f, src in zip(frames[1:], layers):
        l, t, r, b = src.rect
        assert f[1] == pascal_name(src.name).decode(), f
        assert f[2:7] == [str(r - l), str(b - t), f"{l:+d}", f"{t:+d}", str(depth)], \
            (src.name, f)
        assert (f[7] == "None") == src.hidden, (src.name, f[7])


def test_convert_pixels_8bit(psdgen, convert_bin):
    """Every frame's pixels, as `convert` writes them to raw RGBA, against the sources."""
    doc = rich_doc(8, seed=95)
    path = psdgen(doc)
    proc = subprocess.run([convert_bin, str(path), "-depth", "8", "rgba:-"],
                          capture_output=True, timeout=60)
    assert proc.returncode == 0, proc.stderr.decode(errors="replace")
    data = np.frombuffer(proc.stdout, np.uint8)
    layers = [l for _d, l in walk_layers(doc.layers) if not l.is_group and not l.empty]
    n0 = doc.width * doc.height * 4
    assert data.size == n0 + sum(l.width * l.height * 4 for l in layers)
    comp = data[:n0].reshape(doc.height, doc.width, 4)
    src = to_unit(doc.composite_planes(), 8).transpose(1, 2, 0)
    a = src[..., 3]
    assert np.array_equal(comp[..., 3], doc.composite_planes()[3])
    diff = np.abs(comp[..., :3] / 255.0 - src[..., :3]).max(axis=-1)
    assert not ((a > 0) & (diff > composite_tolerance(8, a))).any(), "IM composite colour"
    pos = n0
    for src_layer in layers:
        n = src_layer.width * src_layer.height * 4
        got = data[pos:pos + n].reshape(src_layer.height, src_layer.width, 4).astype(int)
        want = src_layer.planes(8).transpose(1, 2, 0).astype(int)
        assert np.array_equal(got[..., :3], want[..., :3]), src_layer.name
        # IM folds the layer opacity into the frame's alpha (a * opacity / 255, rounded).
        scaled = want[..., 3] * src_layer.opacity / 255.0
        assert np.abs(got[..., 3] - scaled).max() <= 1, src_layer.name
        pos += n
