// Layer-info body parsing: layer records, their extra data and tagged blocks, channel data
// placement, and the group tree (docs/psd-format.md §3, §3.6).
#include "psd_layer_records.h"

#include <cstdio>
#include <cstdlib>

#include "mac_roman.h"
#include "psd_channel_decode.h"
#include "slabfarm/blend_mode.h"
#include "slabfarm/utf8.h"

namespace slabfarm {
namespace {

constexpr uint32_t kSig8BIM = fourCC("8BIM");
constexpr uint32_t kSig8B64 = fourCC("8B64");
constexpr uint64_t kMinRecordBytes = 16 + 2 + 4 + 4 + 4 + 4;  // rect, count, sig, key, 4 bytes, extra
constexpr uint16_t kMaxChannels = 56;

// 'luni': u32 count, then that many UTF-16BE code units. A count that overruns the block (a
// block cut short, an odd number of unit bytes) and an unpaired surrogate are errors, not
// U+FFFD or a fall-back to the Pascal name: the walk reports damage, it does not repair it,
// and psd-tools refuses such a file too (docs/psd-format.md §3.5).
void readLuni(PsdByteCursor& data, std::string& name) {
  const uint64_t units = data.u32("name length");
  if (data.ok() && units > data.remaining() / 2) {
    data.fail("name of " + std::to_string(units) + " UTF-16 units exceeds the block");
    return;
  }
  const uint64_t at = data.offset();
  std::span<const uint8_t> bytes = data.bytes(units * 2, "name");
  if (!data.ok()) return;
  std::u16string text(units, u'\0');
  for (size_t i = 0; i < text.size(); ++i) text[i] = char16_t((bytes[2 * i] << 8) | bytes[2 * i + 1]);
  while (!text.empty() && text.back() == u'\0') text.pop_back();  // some writers add a NUL
  for (size_t i = 0; i < text.size(); ++i) {
    const bool high = text[i] >= 0xD800 && text[i] <= 0xDBFF;
    const bool low = text[i] >= 0xDC00 && text[i] <= 0xDFFF;
    if (high && i + 1 < text.size() && text[i + 1] >= 0xDC00 && text[i + 1] <= 0xDFFF) {
      ++i;
    } else if (high || low) {
      char unit[8];
      std::snprintf(unit, sizeof unit, "%04X", unsigned(text[i]));
      data.failAt(at + 2 * i, "name unit " + std::to_string(i) + " (0x" + unit +
                                  ") is an unpaired UTF-16 surrogate");
      return;
    }
  }
  name = utf16ToUtf8(text);
}

// Pascal names are a legacy 8-bit code page: MacRoman in Photoshop's files (psd-tools writes
// it too). Some writers (GIMP's exporter) store UTF-8 there, so valid UTF-8 is kept; MacRoman
// text with a byte >= 0x80 is almost never also valid UTF-8.
std::string pascalToUtf8(std::span<const uint8_t> bytes) {
  std::string text(bytes.begin(), bytes.end());
  return utf8ToUtf16(text) ? text : macRomanToUtf8(bytes);
}

bool wideKey(uint32_t key) {
  static constexpr uint32_t kWide[] = {fourCC("LMsk"), fourCC("Lr16"), fourCC("Lr32"),
                                       fourCC("Layr"), fourCC("Mt16"), fourCC("Mt32"),
                                       fourCC("Mtrn"), fourCC("Alph"), fourCC("FMsk"),
                                       fourCC("lnk2"), fourCC("FEid"), fourCC("FXid"),
                                       fourCC("PxSD")};
  for (uint32_t k : kWide)
    if (k == key) return true;
  return false;
}

PixelRect readRect(PsdByteCursor& c) {
  PixelRect r;
  r.top = c.i32("rectangle");
  r.left = c.i32("rectangle");
  r.bottom = c.i32("rectangle");
  r.right = c.i32("rectangle");
  return r;
}

// Mask data: rect, default colour, flags, then (with a -3 channel and room) the real mask.
void parseMask(PsdByteCursor c, PsdLayerInfo& layer) {
  if (c.remaining() == 0) return;
  layer.hasMask = true;
  layer.maskRect = readRect(c);
  c.skip(2, "mask colour and flags");
  bool hasReal = false;
  for (const PsdChannelInfo& ch : layer.channels) hasReal = hasReal || ch.id == -3;
  if (hasReal && c.remaining() >= 18) {
    c.skip(2, "real mask flags");
    layer.realMaskRect = readRect(c);
  }
}

// 'lsct' / 'lsdk': u32 type, optionally '8BIM' + blend key, optionally a sub-type.
void parseSection(PsdByteCursor c, uint32_t* type, uint32_t* key) {
  uint64_t at = c.offset();
  *type = c.u32("section type");
  if (c.ok() && *type > 3) {
    c.failAt(at, "section divider type " + std::to_string(*type) + " is not 0..3");
    return;
  }
  if (c.remaining() >= 8 && c.u32() == kSig8BIM) *key = c.u32("section blend key");
}

void parseTaggedBlock(PsdByteCursor& extra, bool psb, PsdLayerInfo& layer, bool& hasLuni,
                      bool& hasLsct) {
  uint64_t at = extra.offset();
  uint32_t sig = extra.u32("tagged block signature");
  if (extra.ok() && sig != kSig8BIM && sig != kSig8B64) {
    extra.failAt(at, "tagged block signature '" + fourCCString(sig) + "' is not 8BIM");
    return;
  }
  uint32_t key = extra.u32("tagged block key");
  PsdByteCursor data = extra.lengthWindow(psb && wideKey(key), "tagged block length");
  if (!extra.ok()) return;
  PsdParseContext ctx(extra.state(), extra.state().context() + ": '" + fourCCString(key) + "'");
  if (key == fourCC("luni")) {
    readLuni(data, layer.name);
    hasLuni = true;
  } else if (key == fourCC("lsct") || (key == fourCC("lsdk") && !hasLsct)) {
    uint32_t sectionKey = 0;
    parseSection(data, &layer.sectionType, &sectionKey);
    // A folder's real mode (pass-through included) lives here, the record says 'norm'.
    bool folder = layer.sectionType == 1 || layer.sectionType == 2;
    layer.blendKey = folder && sectionKey != 0 ? sectionKey : layer.recordBlendKey;
    hasLsct = hasLsct || key == fourCC("lsct");
  } else if (key == fourCC("lyid")) {
    layer.layerId = data.u32("layer id");
  }
}

bool parseRecord(PsdByteCursor& c, bool psb, PsdLayerInfo& layer) {
  layer.recordOffset = c.offset();
  layer.rect = readRect(c);
  if (c.ok() && (layer.rect.bottom < layer.rect.top || layer.rect.right < layer.rect.left)) {
    return c.failAt(layer.recordOffset,
                    "rectangle (top " + std::to_string(layer.rect.top) + ", left " +
                        std::to_string(layer.rect.left) + ", bottom " +
                        std::to_string(layer.rect.bottom) + ", right " +
                        std::to_string(layer.rect.right) + ") is inverted");
  }
  uint64_t at = c.offset();
  uint16_t count = c.u16("channel count");
  if (c.ok() && count > kMaxChannels) {
    return c.failAt(at, "channel count " + std::to_string(count) + " exceeds " +
                            std::to_string(kMaxChannels));
  }
  if (!c.need(uint64_t(count) * (psb ? 10 : 6), "channel list")) return false;
  layer.channels.resize(count);
  for (PsdChannelInfo& ch : layer.channels) {
    ch.id = c.i16("channel id");
    ch.length = c.length(psb, "channel length");
  }
  at = c.offset();
  uint32_t sig = c.u32("blend-mode signature");
  if (c.ok() && sig != kSig8BIM && sig != kSig8B64) {
    return c.failAt(at, "blend-mode signature '" + fourCCString(sig) + "' is not 8BIM");
  }
  layer.recordBlendKey = layer.blendKey = c.u32("blend key");
  layer.opacity = c.u8("opacity");
  layer.clipped = c.u8("clipping") != 0;
  layer.flags = c.u8("flags");
  layer.hidden = (layer.flags & 0x02) != 0;
  c.skip(1, "filler");

  PsdByteCursor extra = c.lengthWindow(false, "extra data");
  parseMask(extra.lengthWindow(false, "layer mask data"), layer);
  extra.lengthWindow(false, "blending ranges");
  uint8_t nameLength = extra.u8("name length");
  layer.pascalName = pascalToUtf8(extra.bytes(nameLength, "name"));
  extra.skipUpTo((4 - (1 + nameLength) % 4) % 4);  // pad 1 + length to a multiple of 4
  bool hasLuni = false, hasLsct = false;
  while (extra.ok() && extra.remaining() >= 12) parseTaggedBlock(extra, psb, layer, hasLuni, hasLsct);
  if (!hasLuni) layer.name = layer.pascalName;
  return c.ok();
}

}  // namespace

PixelRect psdChannelRect(const PsdLayerInfo& layer, int16_t id) {
  if (id == -2) return layer.maskRect;
  if (id == -3) return layer.realMaskRect;
  return layer.rect;
}

bool parsePsdLayerInfoBody(PsdByteCursor& cursor, bool psb, int depth, PsdLayerInfoBody& out) {
  uint64_t at = cursor.offset();
  int16_t count = cursor.i16("layer count");
  out.negativeCount = count < 0;
  uint64_t n = uint64_t(std::abs(int(count)));
  if (cursor.ok() && n * kMinRecordBytes > cursor.remaining()) {
    return cursor.failAt(at, "layer count " + std::to_string(n) + " needs at least " +
                                 std::to_string(n * kMinRecordBytes) + " bytes, " +
                                 std::to_string(cursor.remaining()) + " left");
  }
  out.layers.resize(n);
  for (uint64_t i = 0; i < n && cursor.ok(); ++i) {
    PsdParseContext ctx(cursor.state(), "layer record " + std::to_string(i));
    out.layers[i].index = i;
    parseRecord(cursor, psb, out.layers[i]);
  }
  // Channel data: every record's channels in record order, each compression word + payload.
  for (uint64_t i = 0; i < n && cursor.ok(); ++i) {
    PsdLayerInfo& layer = out.layers[i];
    for (size_t j = 0; j < layer.channels.size() && cursor.ok(); ++j) {
      PsdChannelInfo& ch = layer.channels[j];
      PsdParseContext ctx(cursor.state(), "layer record " + std::to_string(i) + " channel " +
                                              std::to_string(j) + " (id " +
                                              std::to_string(ch.id) + ")");
      ch.offset = cursor.offset();
      if (ch.length == 0) continue;  // no compression word: treated as absent data
      if (ch.length < 2) return cursor.fail("channel length 1 is shorter than its compression word");
      PsdByteCursor data = cursor.window(ch.length, "channel data");
      ch.compression = data.u16("compression");
      PixelRect rect = psdChannelRect(layer, ch.id);
      if (!data.ok() || rect.empty()) continue;
      if (ch.compression > kPsdZipPrediction) {
        return cursor.failAt(ch.offset, "compression " + std::to_string(ch.compression) +
                                            " is not 0..3");
      }
      checkPsdChannelPayload(data, ch.compression, uint64_t(rect.width()),
                             uint64_t(rect.height()), depth, psb);
    }
  }
  return cursor.ok();
}

void buildPsdLayerTree(std::vector<PsdLayerInfo>& layers) {
  std::vector<size_t> open;  // record indices of the enclosing folders, outermost first
  for (size_t k = layers.size(); k-- > 0;) {
    PsdLayerInfo& layer = layers[k];
    layer.parent = open.empty() ? -1 : int64_t(open.back());
    for (size_t g : open) layer.groupPath.push_back(layers[g].name);
    if (layer.sectionType == 1 || layer.sectionType == 2) {
      layer.kind = PsdLayerKind::kGroup;
      open.push_back(k);
    } else if (layer.sectionType == 3) {
      layer.kind = PsdLayerKind::kGroupEnd;  // belongs inside the group it closes
      if (!open.empty()) open.pop_back();
    } else {
      layer.kind = layer.rect.empty() ? PsdLayerKind::kEmpty : PsdLayerKind::kPixel;
    }
  }
}

}  // namespace slabfarm
