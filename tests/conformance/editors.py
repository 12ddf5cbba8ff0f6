"""GIMP 2.10 and Krita 5.1 as conformance readers of our PSDs (docs/editors.md).

- gimp_export(psd, png) / gimp_export_many([(psd, png), ...]): one headless GIMP
  (`gimp -i -b <Script-Fu> ... -b '(gimp-quit 0)'`) loads each PSD with file-psd-load, writes
  the layer tree it sees to a text file, flattens the image over white (what GIMP shows: the
  visible layers merged, the transparent parts over the white the stored composite is matted
  on) and writes a PNG with file-png-save2. Several files share one launch.
- krita_export(psd, png, home): `xvfb-run -a krita --export --export-filename out.png in.psd`
  (Krita needs an X server even for --export: it aborts under QT_QPA_PLATFORM=offscreen), then
  the same with `out.kra`, whose maindoc.xml holds the layer tree and the colour space Krita
  gave the document. Krita's first start in a fresh HOME builds its resource database
  (~30 s); later starts in the same HOME take ~4 s, so a test session shares one KritaHome.
- ours(slabfarm, psd): our layer tree from `slabfarm inspect --json`.
- stored_display(psd) / png_display(png): the stored composite and an editor's PNG as sRGB
  display values 0..1 (matrix/TRC ICC profiles converted: Krita gives 16-bit PSDs without
  a profile a linear one and converts to sRGB on PNG export); compare() their mean/max in
  /255 units.
- psd_tools_rebuild(psd): psd-tools' Photoshop-style compositing of the visible layers
  against the stored composite, in the document's own values.

Every editor call has a timeout and returns its wall time, its output and what it reported,
so a failure message can say what the editor said. `python editors.py --slabfarm BIN`
renders the test files and prints the figures of docs/editors.md.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import psd_walk  # noqa: E402

SETUP_HINT = "run `scripts/setup --test` as root (or `make test`) to install gimp, krita, xvfb, xauth"
GIMP_TIMEOUT = 300      # one launch for all files; ~7 s for three small files on an idle machine
KRITA_TIMEOUT = 240     # per launch; the first in a fresh HOME builds the resource database


class EditorMissing(RuntimeError):
    pass


def require_tool(name: str) -> str:
    path = shutil.which(name)
    if not path:
        raise EditorMissing(f"'{name}' is not installed: {SETUP_HINT}")
    return path


# --- layer trees ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Item:
    depth: int       # nesting level, 0 at the top
    kind: str        # "pixel" or "group"
    name: str
    visible: bool


def tree_names(tree: list[Item]) -> list[tuple[int, str, str]]:
    return [(i.depth, i.kind, i.name) for i in tree]


def ours(slabfarm_bin: str, psd) -> list[Item]:
    """Our layer tree, top first, a group before its children (the order editors list them),
    from `slabfarm inspect --json` (records are stored bottom first; group-end markers are
    not layers)."""
    proc = subprocess.run([slabfarm_bin, "inspect", "--json", str(psd)], capture_output=True,
                          text=True, timeout=60)
    if proc.returncode != 0:
        raise AssertionError(f"slabfarm inspect --json {psd} failed: {proc.stderr}")
    doc = json.loads(proc.stdout)
    out = []
    for rec in reversed(doc["layers"]):
        if rec["kind"] == "group-end":
            continue
        out.append(Item(rec["depth"], "group" if rec["kind"] == "group" else "pixel",
                        rec["name"], bool(rec["visible"])))
    return out


# --- running the editors --------------------------------------------------------------------

@dataclass
class Export:
    editor: str
    psd: Path
    png: Path
    ok: bool
    seconds: float                      # wall time of the launch(es) that produced it
    tree: list[Item] = field(default_factory=list)
    info: dict = field(default_factory=dict)   # GIMP: precision; Krita: colour space, profile
    log: str = ""                       # the editor's stdout + stderr (tail), for messages

    def why(self) -> str:
        tail = "\n".join(self.log.strip().splitlines()[-15:])
        return f"{self.editor} could not open/export {self.psd.name}:\n{tail}"


def _scheme_string(s: str) -> str:
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'


# Script-Fu: each -b is evaluated on its own (definitions do not carry over to the next -b),
# so every file's -b repeats the definitions. gimp-message goes to stderr in batch mode;
# the tree is written to a file instead (one line per item: depth kind visible "name", the
# name in Scheme's `write` syntax), and "done" last, so a half-written report is visible.
_GIMP_DEFS = r"""
(define (sf-tree port items depth)
  (for-each
    (lambda (item)
      (let ((group (= (car (gimp-item-is-group item)) 1)))
        (display depth port) (display " " port)
        (display (if group "group" "pixel") port) (display " " port)
        (display (car (gimp-item-get-visible item)) port) (display " " port)
        (write (car (gimp-item-get-name item)) port) (newline port)
        (if group
            (sf-tree port (vector->list (cadr (gimp-item-get-children item))) (+ depth 1)))))
    items))
(define (sf-export in out report)
  (let* ((image (car (file-psd-load RUN-NONINTERACTIVE in in)))
         (port (open-output-file report)))
    (display "precision " port) (display (car (gimp-image-get-precision image)) port)
    (newline port)
    (sf-tree port (vector->list (cadr (gimp-image-get-layers image))) 0)
    (gimp-context-set-background '(255 255 255))
    (let ((layer (car (gimp-image-flatten image))))
      (file-png-save2 RUN-NONINTERACTIVE image layer out out 0 9 0 0 0 0 0 0 0))
    (display "done" port) (newline port)
    (close-output-port port)
    (gimp-image-delete image)))
"""

# GimpPrecision (libgimpbase/gimpbaseenums.h, GIMP 2.10)
GIMP_PRECISIONS = {100: "u8 linear", 150: "u8 non-linear", 200: "u16 linear",
                   250: "u16 non-linear", 300: "u32 linear", 350: "u32 non-linear",
                   500: "half linear", 550: "half non-linear", 600: "float linear",
                   650: "float non-linear", 700: "double linear", 750: "double non-linear"}

_GIMP_LINE = re.compile(r'^(\d+) (group|pixel) (\d+) "((?:[^"\\]|\\.)*)"$')


def _parse_gimp_report(text: str) -> tuple[list[Item], dict, bool]:
    tree, info, done = [], {}, False
    for line in text.splitlines():
        if line.startswith("precision "):
            code = int(line.split()[1])
            info["precision"] = GIMP_PRECISIONS.get(code, str(code))
        elif line == "done":
            done = True
        elif m := _GIMP_LINE.match(line):
            name = re.sub(r"\\(.)", r"\1", m.group(4))
            tree.append(Item(int(m.group(1)), m.group(2), name, m.group(3) != "0"))
        elif line:
            raise AssertionError(f"GIMP report: unexpected line {line!r}")
    return tree, info, done


def gimp_export_many(jobs: list[tuple[Path, Path]], workdir: Path,
                     timeout: float = GIMP_TIMEOUT) -> list[Export]:
    """One GIMP launch for every (psd, png) pair. HOME and GIMP2_DIRECTORY point into
    workdir, so ~/.config plays no part and nothing is written outside it."""
    gimp = require_tool("gimp")
    workdir = Path(workdir)
    home = workdir / "gimp-home"
    home.mkdir(parents=True, exist_ok=True)
    cmd = [gimp, "-i", "-d", "-f", "--no-splash"]
    reports = []
    for n, (psd, png) in enumerate(jobs):
        report = workdir / f"gimp-report-{n}.txt"
        report.unlink(missing_ok=True)
        reports.append(report)
        call = f"(sf-export {_scheme_string(Path(psd).resolve())} " \
               f"{_scheme_string(Path(png).resolve())} {_scheme_string(report)})"
        cmd += ["-b", _GIMP_DEFS + call]
    cmd += ["-b", "(gimp-quit 0)"]
    env = dict(os.environ, HOME=str(home), GIMP2_DIRECTORY=str(home / "gimp-2.10"),
               XDG_CONFIG_HOME=str(home / ".config"), XDG_CACHE_HOME=str(home / ".cache"),
               XDG_DATA_HOME=str(home / ".local/share"), LC_ALL="C.UTF-8")
    env.pop("DISPLAY", None)
    t0 = time.monotonic()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env,
                              stdin=subprocess.DEVNULL)
        log = proc.stdout + proc.stderr
    except subprocess.TimeoutExpired as e:
        log = f"GIMP timed out after {timeout} s\n{e.stdout or ''}{e.stderr or ''}"
    seconds = time.monotonic() - t0
    out = []
    for (psd, png), report in zip(jobs, reports):
        tree, info, done = ([], {}, False)
        if report.exists():
            tree, info, done = _parse_gimp_report(report.read_text("utf-8"))
        ok = done and Path(png).exists()
        out.append(Export("GIMP", Path(psd), Path(png), ok, seconds, tree, info, log))
    return out


def gimp_export(psd, out_png, workdir=None, timeout: float = GIMP_TIMEOUT) -> Export:
    with tempfile.TemporaryDirectory() as tmp:
        return gimp_export_many([(Path(psd), Path(out_png))], Path(workdir or tmp), timeout)[0]


class KritaHome:
    """A private HOME (config, resource database, caches) shared by the Krita launches of a
    session: the first launch in it takes ~30 s, the next ones ~4 s."""

    def __init__(self, path: Path):
        self.path = Path(path)
        for sub in (".config", ".local/share", ".cache", "runtime"):
            (self.path / sub).mkdir(parents=True, exist_ok=True)
        os.chmod(self.path / "runtime", 0o700)

    def env(self) -> dict:
        env = dict(os.environ, HOME=str(self.path), XDG_CONFIG_HOME=str(self.path / ".config"),
                   XDG_DATA_HOME=str(self.path / ".local/share"),
                   XDG_CACHE_HOME=str(self.path / ".cache"),
                   XDG_RUNTIME_DIR=str(self.path / "runtime"), LC_ALL="C.UTF-8")
        for var in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"):
            env.pop(var, None)
        return env


def _krita_run(home: KritaHome, psd: Path, out: Path, timeout: float) -> tuple[bool, float, str]:
    xvfb_run = require_tool("xvfb-run")
    krita = require_tool("krita")
    require_tool("xauth")
    out.unlink(missing_ok=True)
    cmd = [xvfb_run, "-a", "-s", "-screen 0 1280x1024x24", krita, "--export",
           "--export-filename", str(out), str(psd)]
    t0 = time.monotonic()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout,
                              env=home.env(), stdin=subprocess.DEVNULL)
        log, rc = proc.stdout + proc.stderr, proc.returncode
    except subprocess.TimeoutExpired as e:
        log, rc = f"Krita timed out after {timeout} s\n{e.stdout or ''}{e.stderr or ''}", -1
    seconds = time.monotonic() - t0
    # Krita exits 0 on some failures; a written file is the test.
    return rc == 0 and out.exists() and out.stat().st_size > 0, seconds, log


def kra_tree(kra: Path) -> tuple[list[Item], dict]:
    """The layer tree (top first) and the image's colour space from a .kra's maindoc.xml."""
    with zipfile.ZipFile(kra) as z:
        root = ET.fromstring(z.read("maindoc.xml"))
    ns = {"k": "http://www.calligra.org/DTD/krita"}
    image = root.find("k:IMAGE", ns)
    info = {"colorspace": image.get("colorspacename"), "profile": image.get("profile")}
    tree: list[Item] = []

    def walk(layers, depth):
        for el in layers.findall("k:layer", ns):
            group = el.get("nodetype") == "grouplayer"
            tree.append(Item(depth, "group" if group else "pixel", el.get("name"),
                             el.get("visible") == "1"))
            if group and (sub := el.find("k:layers", ns)) is not None:
                walk(sub, depth + 1)

    walk(image.find("k:layers", ns), 0)
    return tree, info


def krita_export(psd, out_png, home: KritaHome, timeout: float = KRITA_TIMEOUT) -> Export:
    """Two launches: the PNG (the picture Krita shows) and a .kra beside it (the layers)."""
    psd, out_png = Path(psd).resolve(), Path(out_png).resolve()
    ok_png, s_png, log_png = _krita_run(home, psd, out_png, timeout)
    kra = out_png.with_suffix(".kra")
    ok_kra, s_kra, log_kra = False, 0.0, ""
    if ok_png:      # a file Krita refuses is refused again: no second launch for it
        ok_kra, s_kra, log_kra = _krita_run(home, psd, kra, timeout)
    tree, info = kra_tree(kra) if ok_kra else ([], {})
    info["seconds_png"], info["seconds_kra"] = s_png, s_kra
    log = log_png if not ok_png else log_kra
    return Export("Krita", psd, out_png, ok_png and ok_kra, s_png + s_kra, tree, info, log)


def krita_load_error(psd, home: KritaHome, timeout: float = KRITA_TIMEOUT) -> str:
    """Why Krita refuses a file: one more launch with krita.file debug output on."""
    env = home.env()
    env["QT_LOGGING_RULES"] = "krita.file.debug=true"
    out = home.path / "refused.png"
    cmd = [require_tool("xvfb-run"), "-a", require_tool("krita"), "--export",
           "--export-filename", str(out), str(Path(psd).resolve())]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env,
                          stdin=subprocess.DEVNULL)
    lines = [l for l in (proc.stdout + proc.stderr).splitlines()
             if "failed" in l.lower() or "could not load" in l.lower()]
    return "\n".join(lines)


def krita_version() -> str:
    """From `krita_version` (shipped beside krita; `krita --version` needs a display)."""
    require_tool("krita")
    tool = shutil.which("krita_version")
    if not tool:
        return "unknown"
    proc = subprocess.run([tool], capture_output=True, text=True, timeout=30)
    m = re.search(r"(\d+\.\d+\.\d+)", proc.stdout + proc.stderr)
    return m.group(1) if m else "unknown"


def gimp_version() -> str:
    proc = subprocess.run([require_tool("gimp"), "--version"], capture_output=True, text=True,
                          timeout=30)
    m = re.search(r"(\d+\.\d+\.\d+)", proc.stdout)
    return m.group(1) if m else "unknown"


# --- colour: matrix/TRC ICC profiles ---------------------------------------------------------

def _s15(b: bytes) -> float:
    return struct.unpack(">i", b)[0] / 65536.0


class Profile:
    """A matrix/TRC RGB ICC profile: linear = trc(value), XYZ(D50) = M @ linear. Enough for
    the profiles editors and our writer use (sRGB, linear sRGB, gamma curves, Rec. 709,
    Adobe RGB); LUT-based profiles raise."""

    def __init__(self, data: bytes | None, name: str = ""):
        self.name = name
        if data is None:          # the sRGB of IEC 61966-2-1 (ICC D50-adapted primaries)
            self.matrix = np.array([[0.4361, 0.3851, 0.1431], [0.2225, 0.7169, 0.0606],
                                    [0.0139, 0.0971, 0.7141]])
            self.curves = [("srgb",)] * 3
            self.name = name or "sRGB (assumed)"
            return
        data = bytes(data)
        if data[36:40] != b"acsp" or data[16:20] != b"RGB ":
            raise ValueError(f"{name}: not an RGB ICC profile")
        count = struct.unpack(">I", data[128:132])[0]
        tags = {}
        for i in range(count):
            sig, off, size = struct.unpack(">4sII", data[132 + 12 * i:144 + 12 * i])
            tags[sig] = data[off:off + size]
        need = [b"rXYZ", b"gXYZ", b"bXYZ", b"rTRC", b"gTRC", b"bTRC"]
        if not all(t in tags for t in need):
            raise ValueError(f"{name}: not a matrix/TRC profile (tags {sorted(tags)})")
        cols = [[_s15(tags[t][8 + 4 * k:12 + 4 * k]) for k in range(3)]
                for t in (b"rXYZ", b"gXYZ", b"bXYZ")]
        self.matrix = np.array(cols).T
        self.curves = [self._curve(tags[t]) for t in (b"rTRC", b"gTRC", b"bTRC")]
        if b"desc" in tags and not name:
            self.name = _icc_description(tags[b"desc"])

    @staticmethod
    def _curve(tag: bytes):
        kind = tag[:4]
        if kind == b"curv":
            n = struct.unpack(">I", tag[8:12])[0]
            if n == 0:
                return ("gamma", 1.0)
            if n == 1:
                return ("gamma", struct.unpack(">H", tag[12:14])[0] / 256.0)
            table = np.frombuffer(tag[12:12 + 2 * n], ">u2").astype(np.float64) / 65535.0
            return ("table", table)
        if kind == b"para":
            ftype = struct.unpack(">H", tag[8:10])[0]
            nparams = {0: 1, 1: 3, 2: 4, 3: 5, 4: 7}[ftype]
            p = [_s15(tag[12 + 4 * i:16 + 4 * i]) for i in range(nparams)]
            return ("para", ftype, p)
        raise ValueError(f"unknown TRC type {kind!r}")

    @staticmethod
    def _to_linear(v: np.ndarray, curve) -> np.ndarray:
        v = np.clip(v, 0.0, 1.0)
        if curve[0] == "srgb":
            return np.where(v <= 0.04045, v / 12.92, ((v + 0.055) / 1.055) ** 2.4)
        if curve[0] == "gamma":
            return v ** curve[1]
        if curve[0] == "table":
            t = curve[1]
            return np.interp(v, np.linspace(0, 1, len(t)), t)
        ftype, p = curve[1], curve[2]
        g, a, b, c, d, e, f = (p + [0.0] * 7)[:7]
        if ftype == 0:
            return v ** g
        if ftype == 1:
            return np.where(v >= -b / a, np.maximum(a * v + b, 0) ** g, 0.0)
        if ftype == 2:
            return np.where(v >= -b / a, np.maximum(a * v + b, 0) ** g + c, c)
        if ftype == 3:
            return np.where(v >= d, np.maximum(a * v + b, 0) ** g, c * v)
        return np.where(v >= d, np.maximum(a * v + b, 0) ** g + e, c * v + f)

    def linear(self, rgb: np.ndarray) -> np.ndarray:
        return np.stack([self._to_linear(rgb[..., k], self.curves[k]) for k in range(3)], -1)

    @property
    def is_linear(self) -> bool:
        return all(c[0] == "gamma" and abs(c[1] - 1.0) < 1e-3 or
                   c[0] == "para" and c[1] == 0 and abs(c[2][0] - 1.0) < 1e-3
                   for c in self.curves)


def _icc_description(tag: bytes) -> str:
    if tag[:4] == b"desc":
        n = struct.unpack(">I", tag[8:12])[0]
        return tag[12:12 + n].rstrip(b"\0").decode("latin-1")
    if tag[:4] == b"mluc":
        count, size = struct.unpack(">II", tag[8:16])
        if count:
            length, off = struct.unpack(">II", tag[20:28])
            return tag[off:off + length].decode("utf-16-be", "replace")
    return ""


SRGB = Profile(None, "sRGB")


def to_srgb_display(rgb: np.ndarray, profile: Profile, linear_input: bool = False) -> np.ndarray:
    """Values in `profile` (or already linear, with its primaries) -> sRGB-encoded 0..1,
    clipped to the display range."""
    lin = np.clip(rgb, 0.0, 1.0) if linear_input else profile.linear(rgb)
    xyz = lin @ profile.matrix.T
    srgb_lin = np.clip(xyz @ np.linalg.inv(SRGB.matrix).T, 0.0, 1.0)
    return np.where(srgb_lin <= 0.0031308, 12.92 * srgb_lin,
                    1.055 * srgb_lin ** (1 / 2.4) - 0.055)


# --- the pictures ------------------------------------------------------------------------------

@dataclass
class Picture:
    rgb: np.ndarray          # (h, w, 3) float64, as stored / as exported, 0..1 (32-bit: raw)
    alpha: np.ndarray | None
    profile: Profile
    bits: int
    linear: bool             # the values are linear light (32-bit documents)

    def display(self) -> np.ndarray:
        """sRGB display values 0..1, matted over white (as the stored composite is)."""
        rgb = self.rgb
        if self.alpha is not None:
            a = self.alpha[..., None]
            if self.linear:
                rgb = rgb * a + (1 - a)
            else:
                rgb = np.clip(rgb, 0, 1) * a + (1 - a)
        return to_srgb_display(rgb, self.profile, linear_input=self.linear)


def stored_composite(psd) -> Picture:
    """The composite as stored (matted over white), decoded by our own walker, with the
    document's ICC profile (resource 1039; sRGB when there is none). 32-bit documents hold
    linear values (Photoshop's 32-bit mode), with the profile's primaries."""
    wk = psd_walk.walk(psd)
    planes = psd_walk.decode_composite(wk).astype(np.float64)
    scale = 1.0 if wk.depth == 32 else float((1 << wk.depth) - 1)
    img = planes.transpose(1, 2, 0) / scale
    icc = wk.resource(1039)
    profile = Profile(icc, "") if icc else Profile(None, "no ICC profile: sRGB assumed")
    # The stored samples are already matted over white: no alpha to apply again.
    return Picture(img[..., :3], None, profile, wk.depth, wk.depth == 32)


def read_png(png) -> Picture:
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(str(png))
    if inp is None:
        raise AssertionError(f"OIIO cannot open {png}: {oiio.geterror()}")
    spec = inp.spec()
    px = inp.read_image(format=oiio.FLOAT).astype(np.float64)
    icc = spec.getattribute("ICCProfile")
    bits = {"uint8": 8, "uint16": 16}.get(str(spec.format), 0)
    inp.close()
    profile = Profile(bytes(icc), "") if icc is not None else Profile(None, "no iCCP: sRGB")
    alpha = px[..., 3] if spec.nchannels == 4 else None
    return Picture(px[..., :3], alpha, profile, bits, False)


@dataclass
class Diff:
    mean: float     # /255 units
    max: float

    def __str__(self):
        return f"mean {self.mean:.3f}/255, max {self.max:.3f}/255"


def compare(a: np.ndarray, b: np.ndarray) -> Diff:
    if a.shape != b.shape:
        raise AssertionError(f"picture sizes differ: {a.shape} vs {b.shape}")
    d = np.abs(a - b) * 255.0
    return Diff(float(d.mean()), float(d.max()))


def editor_vs_stored(export: Export) -> tuple[Diff, Diff, str]:
    """(display-space difference, raw-value difference, a note on the profiles)."""
    stored = stored_composite(export.psd)
    shown = read_png(export.png)
    display = compare(shown.display(), stored.display())
    raw_stored = np.clip(stored.rgb, 0, 1)
    raw_shown = shown.rgb if shown.alpha is None else \
        shown.rgb * shown.alpha[..., None] + (1 - shown.alpha[..., None])
    raw = compare(raw_shown, raw_stored)
    note = (f"PSD {stored.bits}-bit, {stored.profile.name}; {export.editor} PNG "
            f"{shown.bits}-bit, ICC '{shown.profile.name}'"
            f"{' (linear)' if shown.profile.is_linear else ''}; {export.info}")
    return display, raw, note


def psd_tools_rebuild(psd) -> tuple[Diff, Diff]:
    """psd-tools' compositing of the visible layers (composite(force=True): W3C/Photoshop
    blending in the document's values, bottom first, over white) against the stored
    composite: (document values clipped to 0..1, sRGB display values). psd-tools clips every
    blend to 0..1, so 32-bit values above 1 are compared as 1 (what a display shows)."""
    from psd_tools import PSDImage
    from psd_tools.composite import composite
    doc = PSDImage.open(psd)
    colour, _shape, alpha = composite(doc, color=1.0, alpha=0.0, force=True)
    rebuilt = colour[..., :3].astype(np.float64)
    a = alpha.astype(np.float64)
    if a.ndim == 3:
        a = a[..., 0]
    rebuilt = rebuilt * a[..., None] + (1 - a[..., None])      # matted over white
    stored = stored_composite(psd)
    values = compare(np.clip(rebuilt, 0, 1), np.clip(stored.rgb, 0, 1))
    again = Picture(rebuilt, None, stored.profile, stored.bits, stored.linear)
    return values, compare(again.display(), stored.display())


# --- the figures of docs/editors.md ----------------------------------------------------------

def _render(slabfarm: str, out: Path, *args) -> Path:
    proc = subprocess.run([slabfarm, "render", *args, "-o", str(out), "--size", "160x90"],
                          capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        raise AssertionError(f"slabfarm render {' '.join(args)} failed: {proc.stderr}")
    return out


def main(argv=None) -> int:
    import argparse
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--slabfarm", default=os.environ.get("SLABFARM_BIN"), required=False)
    ap.add_argument("--keep", help="folder for the files (default: a temporary one)")
    args = ap.parse_args(argv)
    if not args.slabfarm:
        ap.error("--slabfarm or SLABFARM_BIN is needed")
    tmp = Path(args.keep or tempfile.mkdtemp(prefix="slabfarm-editors-"))
    tmp.mkdir(parents=True, exist_ok=True)
    box = "/usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf"
    files = {}
    for d in (8, 16, 32):
        files[f"demo{d}"] = _render(args.slabfarm, tmp / f"demo{d}.psd", "--demo", "--depth", str(d))
        files[f"box{d}"] = _render(args.slabfarm, tmp / f"box{d}.psd", box, "--depth", str(d))
    for name, scene in (("demo16lin", "--demo"), ("box16lin", box)):
        files[name] = _render(args.slabfarm, tmp / f"{name}.psd", scene, "--depth", "16",
                              "--transfer", "linear")
    print(f"files in {tmp}; GIMP {gimp_version()}, Krita {krita_version()}")
    print("\npsd-tools composite(force=True) vs stored composite (values | display):")
    for k, f in files.items():
        v, disp = psd_tools_rebuild(f)
        print(f"  {k:7s} {v} | {disp}")
    eds = [k for k in files if k.startswith("demo")]
    gimp = gimp_export_many([(files[k], tmp / f"{k}.gimp.png") for k in eds], tmp)
    print(f"\nGIMP: one launch for {len(eds)} files: {gimp[0].seconds:.1f} s")
    home = KritaHome(tmp / "krita-home")
    for k, g in zip(eds, gimp):
        mine = ours(args.slabfarm, files[k])
        for e in (g, krita_export(files[k], tmp / f"{k}.krita.png", home)):
            if not e.ok:
                why = krita_load_error(files[k], home) if e.editor == "Krita" else e.why()
                print(f"  {k:7s} {e.editor:5s} {e.seconds:5.1f} s  FAILED: {why.strip()[-300:]}")
                continue
            disp, raw, note = editor_vs_stored(e)
            same = tree_names(e.tree) == tree_names(mine)
            vis = [i.visible for i in e.tree] == [i.visible for i in mine]
            print(f"  {k:7s} {e.editor:5s} {e.seconds:5.1f} s  display {disp} | raw {raw} | "
                  f"{len(e.tree)} layers (ours {len(mine)}), names {'=' if same else '!='}, "
                  f"visibility {'=' if vis else '!='} | {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
