"""Non-ASCII layer and group names in both directions (docs/psd-format.md §3.4, §3.5).

- psd-tools writes them (MacRoman Pascal names, '?' where MacRoman has no such character,
  plus 'luni'): `slabfarm inspect` must give the 'luni' names, and with every 'luni' block
  removed the MacRoman Pascal names, exactly as psd-tools reads them back;
- our writer (psdgen) writes them: psd-tools must read the real names of layers and groups,
  every record (group dividers included) must carry an ASCII Pascal name plus 'luni', and
  inspect must read the same names back.

One tree drives both writers. Its names use MacRoman's high half (0x80 Ä.., 0xA5 •, 0xCA
no-break space, 0xD2/0xD3 curly quotes, 0xDB €, 0xDE ﬁ, 0xF0 the Apple logo) and one name
MacRoman cannot hold.
Env: SLABFARM_BIN, PSDGEN_BIN (conftest.py).
"""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
from PIL import Image
from psd_tools import PSDImage
from psd_tools.constants import Tag
from psd_tools.psd import PSD

import psd_walk
from psd_doc import Doc, Group, Layer, expected_tree, file_records, pascal_name, psd_tools_tree

TIMEOUT = 20  # seconds per inspect run


def _tree() -> list:
    def lay(name, x):
        return Layer(name, (x, 0, x + 2, 2), constant=(0.25 * x % 1, 0.5, 1.0, 1.0))
    return [
        lay("Épaule", 0),
        Group("Gruppe “ß”", [
            lay("Ölfarbe €", 1),
            lay("日本", 2),  # not in MacRoman: psd-tools' Pascal name is '?'
            Group("ﬁx • ∆ Ω", [lay("Apple \uf8ff\u00a0nbsp", 3)]),
        ]),
        lay("‘single’ Ä", 4),
    ]


def _mac_roman_or_question_mark(name: str) -> str:
    """The Pascal name psd-tools writes (the `name` setter), as text."""
    try:
        name.encode("mac_roman")
        return name
    except UnicodeEncodeError:
        return "?"


def _record_names(layers) -> list[str]:
    """Names of the records a writer emits for a tree, in file order."""
    return ["</Layer group>" if kind == "divider" else src.name
            for kind, src in file_records(layers)]


def _psd_tools_file(path: Path, layers) -> Path:
    psd = PSDImage.new("RGBA", (8, 2), depth=8)

    def add(parent, items):
        for item in items:
            # Named through the setter: create_*(name=...) stores the name as the Pascal
            # name unchecked, and saving then fails on a name MacRoman cannot encode.
            if item.is_group:
                node = parent.create_group(name="g")
                node.name = item.name
                add(node, item.children)
            else:
                rgba = np.ascontiguousarray(np.moveaxis(item.planes(8), 0, -1))
                node = parent.create_pixel_layer(Image.fromarray(rgba, "RGBA"), name="l",
                                                 top=item.rect[1], left=item.rect[0])
                node.name = item.name
    add(psd, layers)
    psd.save(path)
    return path


def _without_luni(src: Path, out: Path) -> Path:
    """A copy of a psd-tools file with the 'luni' block of every record removed, rewritten
    by psd-tools' low-level writer: only the MacRoman Pascal names are left."""
    with open(src, "rb") as f:
        doc = PSD.read(f)
    for rec in doc.layer_and_mask_information.layer_info.layer_records:
        del rec.tagged_blocks[Tag.UNICODE_LAYER_NAME]
    with open(out, "wb") as f:
        doc.write(f)
    assert b"luni" not in out.read_bytes()
    return out


def _inspect(slabfarm_bin: str, path: Path) -> list[dict]:
    proc = subprocess.run([slabfarm_bin, "inspect", "--json", str(path)], capture_output=True,
                          text=True, timeout=TIMEOUT)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    return json.loads(proc.stdout)["layers"]


def _psd_tools_record_names(path: Path) -> list[str]:
    """psd-tools' low-level names per record: 'luni' when present, else the Pascal name."""
    with open(path, "rb") as f:
        doc = PSD.read(f)
    return [rec.tagged_blocks.get_data(Tag.UNICODE_LAYER_NAME, rec.name)
            if rec.tagged_blocks is not None else rec.name
            for rec in doc.layer_and_mask_information.layer_info.layer_records]


def test_psd_tools_names_with_luni(slabfarm_bin, tmp_path):
    layers = _tree()
    path = _psd_tools_file(tmp_path / "pt.psd", layers)
    mine = _inspect(slabfarm_bin, path)
    assert [r["name"] for r in mine] == _record_names(layers)
    assert [r["name"] for r in mine] == _psd_tools_record_names(path)
    # The Pascal name shows where it differs: only for the name MacRoman cannot hold.
    assert {r["name"]: r["pascalName"] for r in mine if "pascalName" in r} == {"日本": "?"}
    by_name = {r["name"]: r for r in mine}
    assert by_name["Apple \uf8ff\u00a0nbsp"]["path"] == "Gruppe “ß”/ﬁx • ∆ Ω/Apple \uf8ff\u00a0nbsp"
    assert by_name["日本"]["groupPath"] == ["Gruppe “ß”"]
    # Selection by a non-ASCII group path.
    out = tmp_path / "oel.png"
    proc = subprocess.run([slabfarm_bin, "inspect", str(path), "--extract", "Gruppe “ß”/Ölfarbe €",
                           "-o", str(out)], capture_output=True, text=True, timeout=TIMEOUT)
    assert proc.returncode == 0 and out.is_file(), proc.stderr


def test_psd_tools_mac_roman_pascal_names(slabfarm_bin, tmp_path):
    layers = _tree()
    path = _without_luni(_psd_tools_file(tmp_path / "pt.psd", layers), tmp_path / "pascal.psd")
    want = [_mac_roman_or_question_mark(n) for n in _record_names(layers)]
    assert "Ölfarbe €" in want and "?" in want
    # psd-tools decodes the Pascal bytes with Python's mac_roman codec; ours has its own table.
    assert [layer.name for layer in PSDImage.open(path).descendants()] == \
        [_mac_roman_or_question_mark(n) for _d, _k, n in expected_tree(layers)]
    mine = _inspect(slabfarm_bin, path)
    assert [r["name"] for r in mine] == want
    assert [r["name"] for r in mine] == _psd_tools_record_names(path)
    assert not any("pascalName" in r for r in mine)
    assert next(r for r in mine if r["name"] == "Apple \uf8ff\u00a0nbsp")["groupPath"] == \
        ["Gruppe “ß”", "ﬁx • ∆ Ω"]


def test_our_names_read_by_psd_tools_and_inspect(psdgen, slabfarm_bin):
    layers = _tree()
    path = psdgen(Doc(8, 2, 8, layers, layout="in-section"))
    # psd-tools: the real names of layers and groups, from 'luni'.
    assert psd_tools_tree(PSDImage.open(path)) == expected_tree(layers)
    # Every record, the group dividers too: an ASCII Pascal name and a 'luni'.
    records = psd_walk.walk(path).records
    want = _record_names(layers)
    assert [r.unicode_name for r in records] == want
    assert [r.pascal_name for r in records] == [n.encode() if n == "</Layer group>"
                                                else pascal_name(n) for n in want]
    # Our reader: the same names back, the ASCII form as the Pascal name.
    mine = _inspect(slabfarm_bin, path)
    assert [r["name"] for r in mine] == want
    assert [r.get("pascalName", r["name"]) for r in mine] == \
        [r.pascal_name.decode("ascii") for r in records]
