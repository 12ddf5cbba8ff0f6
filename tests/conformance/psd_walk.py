"""A small, strict structure walker for the PSD/PSB files slabfarm writes (no library).

It parses every section of docs/psd-format.md §1-§5 and raises WalkError on anything that
does not add up: section lengths against the file size, each record's extra data against its
last tagged block, the channel data against the records' channel lengths and RLE row
counts, the merged image against the end of the file. It checks the rules that hold for any
valid file (plus the few that docs/psd-format.md §3.4 makes hard requirements for OIIO 2.4); the
test files assert the writer's profile on top of what walk() returns.

Also decodes channels (raw and PackBits RLE), so tests can compare stored samples against
their numpy sources without going through any reader library.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

import numpy as np

# Tagged-block keys whose length field is 8 bytes in PSB (docs/psd-format.md §0).
PSB_LONG_KEYS = {b"LMsk", b"Lr16", b"Lr32", b"Layr", b"Mt16", b"Mt32", b"Mtrn", b"Alph",
                 b"FMsk", b"lnk2", b"FEid", b"FXid", b"PxSD"}
# Keys some readers also treat as 8-byte in PSB: a writer must not emit them in PSB.
PSB_AMBIGUOUS_KEYS = {b"cinf", b"lnkE", b"pths"}
DEPTH_DTYPE = {8: np.dtype(">u1"), 16: np.dtype(">u2"), 32: np.dtype(">f4")}
NATIVE_DTYPE = {8: np.uint8, 16: np.uint16, 32: np.float32}


class WalkError(AssertionError):
    """The file is structurally invalid."""


def _fail(msg: str, off: int | None = None):
    raise WalkError(msg if off is None else f"{msg} (at offset {off})")


@dataclass
class TaggedBlock:
    signature: bytes
    key: bytes
    offset: int        # of the signature
    data_offset: int
    length: int        # as stored (includes any padding)

    def data(self, buf: bytes) -> bytes:
        return buf[self.data_offset:self.data_offset + self.length]


@dataclass
class Channel:
    id: int
    length: int                 # as stored in the record: 2 + payload
    compression: int = -1       # filled while reading the channel data
    data_offset: int = -1       # first byte after the compression word
    row_counts: list[int] | None = None   # RLE only


@dataclass
class Record:
    offset: int
    top: int
    left: int
    bottom: int
    right: int
    channels: list[Channel]
    signature: bytes
    blend_key: bytes
    opacity: int
    clipping: int
    flags: int
    filler: int
    extra_length: int
    mask_length: int
    ranges_length: int
    pascal_name: bytes
    extra_offset: int = 0   # first byte of the extra data (its u32 length is just before)
    blocks: list[TaggedBlock] = field(default_factory=list)
    unicode_name: str | None = None
    section_type: int | None = None     # lsct type
    section_blend: bytes | None = None  # lsct blend key, if present
    layer_id: int | None = None

    @property
    def width(self) -> int:
        return self.right - self.left

    @property
    def height(self) -> int:
        return self.bottom - self.top

    def block(self, key: bytes) -> TaggedBlock | None:
        found = [b for b in self.blocks if b.key == key]
        if len(found) > 1:
            _fail(f"record at {self.offset}: tagged block {key!r} appears {len(found)} times")
        return found[0] if found else None


@dataclass
class LayerInfo:
    source: str                 # "section", "Lr16" or "Lr32"
    offset: int                 # start of the body (the i16 count)
    length: int                 # body length including its padding
    count: int                  # signed, as stored
    records: list[Record]
    pad: int                    # zero bytes after the channel data


@dataclass
class Walk:
    path: str
    size: int
    version: int
    channels: int
    height: int
    width: int
    depth: int
    color_mode: int
    color_mode_length: int
    resources: list[tuple[int, bytes, int, int]]  # (id, name, data_offset, data_length)
    layer_section_offset: int
    layer_section_length: int
    layer_info_length: int      # of the standard layer-info section (0 = empty)
    global_mask_length: int
    global_blocks: list[TaggedBlock]
    layer_info: LayerInfo | None  # wherever the records were found
    composite_offset: int
    composite_compression: int
    composite_row_counts: list[int] | None
    buf: bytes = field(repr=False, default=b"")

    @property
    def psb(self) -> bool:
        return self.version == 2

    @property
    def records(self) -> list[Record]:
        return self.layer_info.records if self.layer_info else []

    def resource(self, rid: int) -> bytes | None:
        for r, _name, off, n in self.resources:
            if r == rid:
                return self.buf[off:off + n]
        return None


class _Reader:
    def __init__(self, buf: bytes, pos: int = 0, end: int | None = None):
        self.buf = buf
        self.pos = pos
        self.end = len(buf) if end is None else end

    def need(self, n: int, what: str):
        if n < 0 or self.pos + n > self.end:
            _fail(f"{what}: needs {n} bytes, {self.end - self.pos} left before {self.end}",
                  self.pos)

    def take(self, fmt: str, what: str):
        n = struct.calcsize(fmt)
        self.need(n, what)
        v = struct.unpack_from(fmt, self.buf, self.pos)
        self.pos += n
        return v if len(v) > 1 else v[0]

    def bytes(self, n: int, what: str) -> bytes:
        self.need(n, what)
        v = self.buf[self.pos:self.pos + n]
        self.pos += n
        return v

    def skip(self, n: int, what: str):
        self.need(n, what)
        self.pos += n


def _len_fmt(long: bool) -> str:
    return ">Q" if long else ">I"


def _read_tagged_blocks(buf: bytes, pos: int, end: int, psb: bool, where: str,
                        allow_pad: bool = False) -> list[TaggedBlock]:
    """Tagged blocks back to back from pos; the last must end exactly at end.

    allow_pad: up to 3 zero bytes may follow the last block (global blocks, which sit
    before the layer-and-mask section's 4-byte padding)."""
    blocks = []
    r = _Reader(buf, pos, end)
    while r.pos < end:
        if allow_pad and end - r.pos < 4 and not any(buf[r.pos:end]):
            break
        if end - r.pos < 12:
            _fail(f"{where}: {end - r.pos} bytes after the last tagged block "
                  f"(OIIO 2.4 fails on these)", r.pos)
        start = r.pos
        sig = r.bytes(4, where)
        if sig not in (b"8BIM", b"8B64"):
            _fail(f"{where}: tagged block signature {sig!r}", start)
        key = r.bytes(4, where)
        long = psb and key in PSB_LONG_KEYS
        if psb and key in PSB_AMBIGUOUS_KEYS:
            _fail(f"{where}: key {key!r} has a reader-dependent length size in PSB", start)
        length = r.take(_len_fmt(long), f"{where} {key!r} length")
        data_off = r.pos
        r.skip(length, f"{where} {key!r} data")
        blocks.append(TaggedBlock(sig, key, start, data_off, length))
    if r.pos != end:
        _fail(f"{where}: tagged blocks end at {r.pos}, expected {end}")
    return blocks


def _parse_record(r: _Reader, psb: bool) -> Record:
    off = r.pos
    top, left, bottom, right = r.take(">iiii", "record rectangle")
    n = r.take(">H", "record channel count")
    chans = []
    for _ in range(n):
        cid = r.take(">h", "channel id")
        clen = r.take(_len_fmt(psb), "channel length")
        chans.append(Channel(cid, clen))
    sig = r.bytes(4, "blend signature")
    if sig != b"8BIM":
        _fail(f"record at {off}: blend-mode signature {sig!r}", r.pos - 4)
    key = r.bytes(4, "blend key")
    opacity, clipping, flags, filler = r.take(">BBBB", "opacity/clipping/flags/filler")
    extra_len = r.take(">I", "extra data length")
    extra_start = r.pos
    extra_end = extra_start + extra_len
    r.need(extra_len, f"record at {off}: extra data")
    er = _Reader(r.buf, extra_start, extra_end)
    mask_len = er.take(">I", "mask data length")
    if mask_len not in (0, 20) and mask_len < 36:
        _fail(f"record at {off}: mask data length {mask_len}")
    er.skip(mask_len, "mask data")
    ranges_len = er.take(">I", "blending ranges length")
    if ranges_len % 8:
        _fail(f"record at {off}: blending ranges length {ranges_len} not a multiple of 8")
    er.skip(ranges_len, "blending ranges")
    name_len = er.take(">B", "Pascal name length")
    name = er.bytes(name_len, "Pascal name")
    padded = (1 + name_len + 3) // 4 * 4
    pad = er.bytes(padded - 1 - name_len, "Pascal name padding")
    if any(pad):
        _fail(f"record at {off}: non-zero Pascal name padding", er.pos - len(pad))
    blocks = _read_tagged_blocks(r.buf, er.pos, extra_end, psb, f"record at {off}")
    r.pos = extra_end
    rec = Record(off, top, left, bottom, right, chans, sig, key, opacity, clipping, flags,
                 filler, extra_len, mask_len, ranges_len, name, extra_start, blocks)
    _parse_known_blocks(r.buf, rec)
    return rec


def _parse_known_blocks(buf: bytes, rec: Record):
    for b in rec.blocks:
        d = b.data(buf)
        where = f"record at {rec.offset}: {b.key!r}"
        if b.length % 2:
            _fail(f"{where}: odd tagged-block length {b.length}")
        if b.key == b"luni":
            if b.length % 4:
                _fail(f"{where}: luni length {b.length} not a multiple of 4")
            if b.length < 4:
                _fail(f"{where}: luni too short")
            count = struct.unpack_from(">I", d, 0)[0]
            if 4 + 2 * count > b.length:
                _fail(f"{where}: luni count {count} overruns its length {b.length}")
            if b.length - (4 + 2 * count) > 3 or any(d[4 + 2 * count:]):
                _fail(f"{where}: luni padding wrong ({b.length - 4 - 2 * count} bytes)")
            try:
                rec.unicode_name = d[4:4 + 2 * count].decode("utf-16-be")
            except UnicodeDecodeError as e:
                _fail(f"{where}: invalid UTF-16: {e}")
        elif b.key in (b"lsct", b"lsdk"):
            if b.length not in (4, 12, 16):
                _fail(f"{where}: section divider length {b.length}")
            t = struct.unpack_from(">I", d, 0)[0]
            if t > 3:
                _fail(f"{where}: section divider type {t}")
            if b.length >= 12:
                if d[4:8] not in (b"8BIM",):
                    _fail(f"{where}: section divider signature {d[4:8]!r}")
                if b.key == b"lsct":
                    rec.section_blend = d[8:12]
            if b.key == b"lsct":
                rec.section_type = t
        elif b.key == b"lyid":
            if b.length != 4:
                _fail(f"{where}: lyid length {b.length}")
            rec.layer_id = struct.unpack_from(">I", d, 0)[0]


def _bps(depth: int) -> int:
    return {8: 1, 16: 2, 32: 4}[depth]


def _read_channel_data(r: _Reader, rec: Record, depth: int, psb: bool):
    w, h = max(rec.width, 0), max(rec.height, 0)
    for ch in rec.channels:
        start = r.pos
        if ch.length < 2:
            _fail(f"record at {rec.offset}: channel {ch.id} length {ch.length} < 2")
        r.need(ch.length, f"record at {rec.offset}: channel {ch.id} data")
        ch.compression = r.take(">H", "channel compression")
        ch.data_offset = r.pos
        payload = ch.length - 2
        if ch.id < -1:
            r.pos = start + ch.length  # mask channels: sized by the mask rectangle; not ours
            continue
        if w * h == 0:
            if payload != 0:
                _fail(f"record at {rec.offset}: empty layer channel {ch.id} has "
                      f"{payload} payload bytes")
        elif ch.compression == 0:
            if payload != w * h * _bps(depth):
                _fail(f"record at {rec.offset}: raw channel {ch.id} payload {payload}, "
                      f"expected {w * h * _bps(depth)}")
        elif ch.compression == 1:
            cfmt = ">I" if psb else ">H"
            csz = struct.calcsize(cfmt)
            if payload < h * csz:
                _fail(f"record at {rec.offset}: RLE channel {ch.id} shorter than its counts")
            counts = list(struct.unpack_from(f">{h}{cfmt[1]}", r.buf, r.pos))
            ch.row_counts = counts
            if h * csz + sum(counts) != payload:
                _fail(f"record at {rec.offset}: RLE channel {ch.id}: counts table "
                      f"{h * csz} + rows {sum(counts)} != payload {payload}")
        elif ch.compression in (2, 3):
            pass  # ZIP: valid PSD, not decodable here
        else:
            _fail(f"record at {rec.offset}: channel {ch.id} compression {ch.compression}")
        r.pos = start + ch.length


def _parse_layer_info_body(buf: bytes, start: int, end: int, depth: int, psb: bool,
                           source: str) -> LayerInfo:
    r = _Reader(buf, start, end)
    count = r.take(">h", "layer count")
    records = [_parse_record(r, psb) for _ in range(abs(count))]
    for rec in records:
        _read_channel_data(r, rec, depth, psb)
    pad = end - r.pos
    if pad < 0 or pad > 3:
        _fail(f"{source}: channel data ends at {r.pos}, layer info ends at {end} "
              f"({pad} bytes between)")
    if any(buf[r.pos:end]):
        _fail(f"{source}: non-zero padding after the channel data", r.pos)
    return LayerInfo(source, start, end - start, count, records, pad)


def walk(path) -> Walk:
    with open(path, "rb") as f:
        buf = f.read()
    size = len(buf)
    r = _Reader(buf)
    sig = r.bytes(4, "signature")
    if sig != b"8BPS":
        _fail(f"signature {sig!r}")
    version = r.take(">H", "version")
    if version not in (1, 2):
        _fail(f"version {version}")
    psb = version == 2
    if any(r.bytes(6, "reserved")):
        _fail("reserved header bytes not zero")
    channels, height, width, depth, mode = r.take(">HIIHH", "header")
    limit = 300000 if psb else 30000
    if not (1 <= width <= limit and 1 <= height <= limit):
        _fail(f"size {width}x{height} out of range for version {version}")
    if not 1 <= channels <= 56:
        _fail(f"header channels {channels}")
    if depth not in (8, 16, 32):
        _fail(f"depth {depth} (only 8/16/32 handled)")
    if mode != 3:
        _fail(f"colour mode {mode}, expected 3 (RGB)")

    cm_len = r.take(">I", "colour-mode length")
    r.skip(cm_len, "colour-mode data")

    res_len = r.take(">I", "image-resource length")
    res_end = r.pos + res_len
    r.need(res_len, "image resources")
    resources = []
    rr = _Reader(buf, r.pos, res_end)
    while rr.pos < res_end:
        boff = rr.pos
        if rr.bytes(4, "resource signature") != b"8BIM":
            _fail("image resource signature", boff)
        rid = rr.take(">H", "resource id")
        nlen = rr.take(">B", "resource name length")
        name = rr.bytes(nlen, "resource name")
        if (1 + nlen) % 2:
            rr.skip(1, "resource name pad")
        dlen = rr.take(">I", "resource data size")
        doff = rr.pos
        rr.skip(dlen + (dlen & 1), f"resource {rid} data")
        resources.append((rid, name, doff, dlen))
    r.pos = res_end

    lm_off = r.pos
    lm_len = r.take(_len_fmt(psb), "layer-and-mask length")
    lm_start = r.pos
    lm_end = lm_start + lm_len
    r.need(lm_len, "layer and mask section")
    li_len = 0
    layer_info = None
    global_mask_len = 0
    global_blocks: list[TaggedBlock] = []
    if lm_len:
        lr = _Reader(buf, lm_start, lm_end)
        li_len = lr.take(_len_fmt(psb), "layer-info length")
        li_start = lr.pos
        lr.need(li_len, "layer info")
        if li_len % 4:
            _fail(f"layer-info length {li_len} not a multiple of 4")
        if li_len:
            layer_info = _parse_layer_info_body(buf, li_start, li_start + li_len, depth,
                                                psb, "section")
            if layer_info.count == 0:
                _fail("non-empty layer-info section with layer count 0 (ImageMagick fails)")
        lr.pos = li_start + li_len
        if lr.pos < lm_end:
            global_mask_len = lr.take(">I", "global mask length")
            lr.skip(global_mask_len, "global mask info")
        global_blocks = _read_tagged_blocks(buf, lr.pos, lm_end, psb, "global tagged blocks",
                                            allow_pad=True)
        for b in global_blocks:
            if b.key in (b"Lr16", b"Lr32"):
                if b.length % 4:
                    _fail(f"{b.key!r} length {b.length} not a multiple of 4")
                if layer_info is not None:
                    _fail(f"both a layer-info section and a {b.key!r} block hold records")
                if (b.key == b"Lr16") != (depth == 16) or depth == 8:
                    _fail(f"{b.key!r} block in a {depth}-bit document")
                layer_info = _parse_layer_info_body(buf, b.data_offset,
                                                    b.data_offset + b.length, depth, psb,
                                                    b.key.decode())
    r.pos = lm_end

    comp_off = r.pos
    comp = r.take(">H", "composite compression")
    bps = _bps(depth)
    row_counts = None
    if comp == 0:
        expect = channels * height * width * bps
    elif comp == 1:
        cfmt = ">I" if psb else ">H"
        n = channels * height
        r.need(n * struct.calcsize(cfmt), "composite RLE counts")
        row_counts = list(struct.unpack_from(f">{n}{cfmt[1]}", buf, r.pos))
        expect = n * struct.calcsize(cfmt) + sum(row_counts)
    else:
        _fail(f"composite compression {comp}, must be 0 or 1")
    if r.pos + expect != size:
        _fail(f"composite data needs {expect} bytes from {r.pos}: file would end at "
              f"{r.pos + expect}, but it is {size} bytes")

    return Walk(str(path), size, version, channels, height, width, depth, mode, cm_len,
                resources, lm_off, lm_len, li_len, global_mask_len, global_blocks,
                layer_info, comp_off, comp, row_counts, buf)


# --- decoding -------------------------------------------------------------------------

def unpack_bits(src: bytes, out_size: int) -> bytes:
    """PackBits decode of one row; raises WalkError unless src decodes to exactly out_size."""
    out = bytearray()
    i, n = 0, len(src)
    while i < n:
        h = src[i]
        i += 1
        if h < 128:
            if i + h + 1 > n:
                _fail("PackBits literal overruns the row")
            out += src[i:i + h + 1]
            i += h + 1
        elif h > 128:
            if i >= n:
                _fail("PackBits run without its byte")
            out += bytes([src[i]]) * (257 - h)
            i += 1
        if len(out) > out_size:
            _fail(f"PackBits row decodes past {out_size} bytes")
    if len(out) != out_size:
        _fail(f"PackBits row decodes to {len(out)} bytes, expected {out_size}")
    return bytes(out)


def _decode_plane(buf: bytes, off: int, compression: int, counts, w: int, h: int,
                  depth: int, psb: bool) -> np.ndarray:
    bps = _bps(depth)
    row = w * bps
    if compression == 0:
        data = buf[off:off + row * h]
    elif compression == 1:
        pos = off + h * (4 if psb else 2)
        parts = []
        for c in counts:
            parts.append(unpack_bits(buf[pos:pos + c], row))
            pos += c
        data = b"".join(parts)
    else:
        _fail(f"cannot decode compression {compression}")
    return np.frombuffer(data, DEPTH_DTYPE[depth]).reshape(h, w).astype(NATIVE_DTYPE[depth])


def decode_channel(wk: Walk, rec: Record, channel_id: int) -> np.ndarray:
    """The stored samples of one channel of a record, (height, width), native dtype."""
    ch = next(c for c in rec.channels if c.id == channel_id)
    return _decode_plane(wk.buf, ch.data_offset, ch.compression, ch.row_counts,
                         rec.width, rec.height, wk.depth, wk.psb)


def decode_rgba(wk: Walk, rec: Record) -> np.ndarray:
    """(4, h, w) planes R, G, B, A of a record, native dtype."""
    return np.stack([decode_channel(wk, rec, i) for i in (0, 1, 2, -1)])


def decode_composite(wk: Walk) -> np.ndarray:
    """(channels, H, W) planes of the merged image as stored (matted), native dtype."""
    w, h, bps = wk.width, wk.height, _bps(wk.depth)
    off = wk.composite_offset + 2
    if wk.composite_compression == 0:
        raw = wk.buf[off:off + wk.channels * h * w * bps]
        return np.frombuffer(raw, DEPTH_DTYPE[wk.depth]).reshape(
            wk.channels, h, w).astype(NATIVE_DTYPE[wk.depth])
    csz = 4 if wk.psb else 2
    pos = off + wk.channels * h * csz
    rows = []
    for c in wk.composite_row_counts:
        rows.append(unpack_bits(wk.buf[pos:pos + c], w * bps))
        pos += c
    return np.frombuffer(b"".join(rows), DEPTH_DTYPE[wk.depth]).reshape(
        wk.channels, h, w).astype(NATIVE_DTYPE[wk.depth])
