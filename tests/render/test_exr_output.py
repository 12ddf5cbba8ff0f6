"""`--format exr` (docs/exr-output.md): the demo rendered as one multi-layer OpenEXR and as a
32-bit PSD, the EXR read back by two readers — OpenImageIO's Python binding and
`oiiotool --info -v` — for its channel names and types, the compression and scanlines, and its
pixels against the PSD's layers (half's rounding for colour, exact for the float data layers)
and composite; slab heights and the job file's `format = "exr"` give the same bytes; the
combinations that cannot work are one-line errors before anything renders.
"""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest

from render_tools import ALL_LAYERS, COLOUR_LAYERS, RenderedPsd, render

W, H = 48, 27
# The demo's own defaults (every standard layer, the glow shader, shutter 0.5) at a small size.
OPTIONS = ["--size", f"{W}x{H}", "--depth", "32"]
HALF_RTOL = 2.0 ** -11  # half keeps 11 significant bits: round to nearest is within 2^-11


def exr_name(psd_name: str) -> str:
    return psd_name.replace(" ", "_")


# PSD layer -> (EXR channel suffix, PSD component index r=0 g=1 b=2 a=3) for the data layers.
DATA_CHANNELS = {
    "Coverage": [("A", 0)],
    "Group ID": [("id", 0)],
    "UV": [("U", 0), ("V", 1), ("natural", 3)],
    "Motion Blur": [("X", 0), ("Y", 1)],
    "Pixel Mask": [("R", 0), ("G", 1), ("B", 2), ("A", 3)],
    "Glow": [("R", 0), ("G", 1), ("B", 2), ("A", 3)],  # a shader's layer: float RGBA
}
RGBA = [("R", 0), ("G", 1), ("B", 2), ("A", 3)]


def expected_channels() -> dict[str, str]:
    out = {c: "half" for c in "RGBA"}
    for name in COLOUR_LAYERS:
        out.update({f"{exr_name(name)}.{s}": "half" for s, _ in RGBA})
    for name, channels in DATA_CHANNELS.items():
        out.update({f"{exr_name(name)}.{s}": "float" for s, _ in channels})
    return out


@pytest.fixture(scope="module")
def rendered(slabfarm_bin, tmp_path_factory):
    folder = tmp_path_factory.mktemp("exr")
    render(slabfarm_bin, None, folder / "d.exr", *OPTIONS, "--format", "exr", "--slab-rows", "10")
    render(slabfarm_bin, None, folder / "d.psd", *OPTIONS, "--slab-rows", "10")
    return folder


def read_exr(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(str(path))
    assert inp, oiio.geterror()
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
    inp.close()
    formats = spec.channelformats or [spec.format] * spec.nchannels
    types = {n: str(f) for n, f in zip(spec.channelnames, formats)}
    planes = {n: np.asarray(pixels[..., i], np.float32) for i, n in enumerate(spec.channelnames)}
    return spec, types, planes


def test_openimageio_reads_the_channels_types_and_compression(rendered):
    spec, types, _ = read_exr(rendered / "d.exr")
    assert (spec.width, spec.height) == (W, H)
    assert spec.tile_width == 0, "scanline file expected"
    assert spec.get_string_attribute("compression") == "zip"
    assert types == expected_channels()


def test_pixels_match_the_32_bit_psd(rendered):
    _, _, exr = read_exr(rendered / "d.exr")
    psd = RenderedPsd(rendered / "d.psd")
    assert psd.depth == 32
    assert sorted(psd.names) == sorted(ALL_LAYERS + ["Glow"])
    for name in COLOUR_LAYERS:
        want = psd.layer(name)
        for suffix, k in RGBA:
            np.testing.assert_allclose(exr[f"{exr_name(name)}.{suffix}"], want[..., k], rtol=HALF_RTOL,
                                       atol=1e-7, err_msg=f"{name}.{suffix}")
    for name, channels in DATA_CHANNELS.items():
        want = psd.layer(name)
        for suffix, k in channels:
            got = exr[f"{exr_name(name)}.{suffix}"].astype(np.float64)
            assert np.array_equal(got, want[..., k]), f"{name}.{suffix}: float data must be exact"
    colour, _ = psd.composite()
    for k, c in enumerate("RGB"):
        np.testing.assert_allclose(exr[c], colour[..., k], rtol=HALF_RTOL, atol=1e-7, err_msg=c)
    # The composite's alpha is the final image's (the Shade Color layer's); the demo is opaque.
    np.testing.assert_array_equal(exr["A"], psd.layer("Shade Color")[..., 3])
    assert np.all(exr["A"] == 1)
    # The data is not empty: the test would pass on zeros otherwise.
    assert exr["Group_ID.id"].max() >= 2 and np.abs(exr["Motion_Blur.X"]).max() > 0
    assert exr["Glow.R"].max() > 0


def test_oiiotool_lists_the_same_channels(rendered):
    oiiotool = shutil.which("oiiotool")
    assert oiiotool, "oiiotool (Debian openimageio-tools) is needed as the second reader"
    out = subprocess.run([oiiotool, "--info", "-v", str(rendered / "d.exr")], capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert re.search(rf"\b{W} x +{H}, {len(expected_channels())} channel, .* openexr", out), out
    m = re.search(r"channel list: (.*)", out)
    assert m, out
    listed = {}
    for item in m.group(1).split(", "):
        name, kind = re.fullmatch(r"(\S+) \((half|float)\)", item.strip()).groups()
        listed[name] = kind
    assert listed == expected_channels()
    assert re.search(r'compression: "zip"', out), out


def test_slab_heights_and_the_job_file_give_the_same_bytes(slabfarm_bin, rendered, tmp_path):
    render(slabfarm_bin, None, tmp_path / "slabs.exr", *OPTIONS, "--format", "exr", "--slab-rows", "4")
    assert (tmp_path / "slabs.exr").read_bytes() == (rendered / "d.exr").read_bytes()
    # The job file's key, and the demo's defaults (all layers, glow, shutter) given explicitly.
    job = tmp_path / "job.toml"
    job.write_text(f'demo = true\noutput = "job.exr"\n[render]\nsize = "{W}x{H}"\ndepth = 32\n'
                   'format = "exr"\nslab_rows = 7\nlayers = "all"\nshutter = 0.5\n'
                   '[[shader]]\nname = "glow"\n')
    proc = subprocess.run([slabfarm_bin, "render", "--job", str(job)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "job.exr").read_bytes() == (rendered / "d.exr").read_bytes()
    assert not list(tmp_path.glob(".*tmp*")), "a temporary file was left"


@pytest.mark.parametrize("args, error", [
    (["--format", "exr"], "format exr needs depth 32 (its layers are kept as 32-bit floats), not 8"),
    (["--format", "exr", "--depth", "16"],
     "format exr needs depth 32 (its layers are kept as 32-bit floats), not 16"),
    (["--format", "openexr"], "--format openexr: must be psd, psb, auto or exr"),
])
def test_bad_combinations_are_one_line_errors(slabfarm_bin, tmp_path, args, error):
    proc = render(slabfarm_bin, None, tmp_path / "x.exr", "--size", "8x8", *args, expect_ok=False)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("slabfarm: error: ") and lines[0].endswith(error), lines
    assert not list(tmp_path.iterdir()), "nothing may be written"


def test_a_job_file_with_exr_and_depth_8_is_refused(slabfarm_bin, tmp_path):
    job = tmp_path / "job.toml"
    job.write_text('demo = true\noutput = "x.exr"\n[render]\nformat = "exr"\n')
    proc = subprocess.run([slabfarm_bin, "render", "--job", str(job)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        "slabfarm: error: format exr needs depth 32 (its layers are kept as 32-bit floats), not 8"]
