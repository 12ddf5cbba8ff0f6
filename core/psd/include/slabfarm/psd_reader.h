// The PSD/PSB reader: walks any Photoshop file (version 1 PSD or version 2 PSB) into a
// PsdInfo (header, sections, layer records, group tree) and decodes channel pixels.
//
// Layout rules follow docs/psd-format.md: PSB widens some lengths by key; 16/32-bit files may
// keep their layers in a global 'Lr16'/'Lr32' block behind an empty layer-info section.
// Every length and count is checked against the bytes that remain before anything is
// allocated, so a malformed file yields a one-line Status naming the source and the byte
// offset where it broke ("x.psd: offset 1234: layer record 3: channel count 9000 exceeds
// 56"), never a crash or an unbounded allocation.
// Ownership: PsdFile owns its bytes (a read-only memory map, or a moved-in buffer); PsdInfo
// and PsdPlane are plain values. A PsdFile is immutable once opened: the decode functions
// may run on several threads on the same file at once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "slabfarm/psd_document.h"
#include "slabfarm/status.h"

namespace slabfarm {

enum class PsdLayerKind {
  kPixel,     // a layer with a non-empty rectangle
  kEmpty,     // a layer without pixels (empty rectangle)
  kGroup,     // a group folder record ('lsct' type 1 open / 2 closed)
  kGroupEnd,  // the hidden divider closing a group ('lsct' type 3)
};
std::string_view psdLayerKindName(PsdLayerKind kind);  // "pixel" "empty" "group" "group-end"

// Where the layer records were found.
enum class PsdLayerSource { kNone, kLayerInfo, kLr16, kLr32, kLayr };
std::string_view psdLayerSourceName(PsdLayerSource source);  // "none" "layer-info" "Lr16" ...

std::string_view psdCompressionName(uint16_t code);  // "raw" "rle" "zip" "zip-prediction"
std::string_view psdColorModeName(uint16_t mode);    // "bitmap" "grey" ... "RGB" ... "Lab"

struct PsdChannelInfo {
  int16_t id = 0;            // -1 alpha, 0.. colour, -2 user mask, -3 real user mask
  uint16_t compression = 0;  // 0 raw, 1 RLE, 2 ZIP, 3 ZIP + prediction
  uint64_t length = 0;       // bytes in the file, the 2-byte compression word included
  uint64_t offset = 0;       // file offset of the compression word
};

struct PsdLayerInfo {
  size_t index = 0;          // record index in file order (0 = bottom-most)
  std::string name;          // UTF-8: from 'luni' when present, else the Pascal name
  std::string pascalName;    // the record's Pascal name: valid UTF-8 kept, else MacRoman
  PsdLayerKind kind = PsdLayerKind::kEmpty;
  uint32_t blendKey = 0;     // effective key: a group's comes from 'lsct' when it has one
  uint32_t recordBlendKey = 0;  // the key in the record itself
  uint8_t opacity = 255;
  uint8_t flags = 0;
  bool hidden = false;       // flags bit 0x02
  bool clipped = false;      // clipping byte non-zero
  PixelRect rect;            // the layer's pixels (right/bottom exclusive)
  bool hasMask = false;
  PixelRect maskRect;        // channel -2
  PixelRect realMaskRect;    // channel -3
  uint32_t layerId = 0;      // 'lyid'; 0 when absent
  uint32_t sectionType = 0;  // 'lsct' (else 'lsdk') type: 0 layer, 1/2 folder, 3 divider
  std::vector<PsdChannelInfo> channels;
  int64_t parent = -1;       // record index of the enclosing group's folder; -1 = top level
  std::vector<std::string> groupPath;  // enclosing groups' names, outermost first
  uint64_t recordOffset = 0;
};

struct PsdInfo {
  std::string source;        // the name used in messages (the path as given)
  uint64_t fileSize = 0;
  uint16_t version = 1;      // 1 PSD, 2 PSB
  uint32_t width = 0, height = 0;
  uint16_t depth = 8;        // 1, 8, 16 or 32
  uint16_t channels = 0;     // composite channels in the header
  uint16_t colorMode = 3;    // 3 = RGB
  bool compositeHasAlpha = false;  // the layer count was negative
  uint16_t compositeCompression = 0;
  uint64_t compositeOffset = 0;    // file offset of the composite's compression word
  PsdLayerSource layerSource = PsdLayerSource::kNone;
  std::vector<PsdLayerInfo> layers;  // file order, bottom-most first

  bool psb() const { return version == 2; }
};

// Walks a whole file held in memory. `source` names it in error messages.
Result<PsdInfo> parsePsd(std::span<const uint8_t> bytes, const std::string& source);

// An open PSD/PSB: its bytes and its walked structure. Move-only.
class PsdFile {
 public:
  // Maps the file read-only (pages load on demand, so big files cost no upfront read).
  static Result<PsdFile> open(const std::filesystem::path& path);
  static Result<PsdFile> fromBytes(std::vector<uint8_t> bytes, const std::string& source);

  PsdFile(PsdFile&&) noexcept;
  PsdFile& operator=(PsdFile&&) noexcept;
  ~PsdFile();

  const PsdInfo& info() const { return info_; }
  std::span<const uint8_t> bytes() const;

  struct Storage;  // the map or the buffer

 private:
  PsdFile(std::unique_ptr<Storage> storage, PsdInfo info);
  std::unique_ptr<Storage> storage_;
  PsdInfo info_;
};

// The decoded samples of one channel over its rectangle, native byte order. Exactly one
// vector is filled: u8 for depth 8 (and depth 1, expanded to 0 black / 255 white), u16 for
// depth 16, f32 for depth 32.
struct PsdPlane {
  int16_t channelId = 0;  // composite planes: their index in the header order
  PixelRect rect;         // layer/mask rectangle, or the canvas for the composite
  int depth = 8;          // 8, 16 or 32 (depth-1 files decode to 8)
  std::vector<uint8_t> u8;
  std::vector<uint16_t> u16;
  std::vector<float> f32;

  size_t width() const { return size_t(rect.width()); }
  size_t height() const { return size_t(rect.height()); }
  // Sample i as 0..1 (32-bit: the float itself).
  float normalized(size_t i) const;
};

// Decodes channel `channel` of layer record `layer` (indices into info().layers/channels).
Result<PsdPlane> decodePsdLayerChannel(const PsdFile& file, size_t layer, size_t channel);
// Every channel of a layer record, in record order.
Result<std::vector<PsdPlane>> decodePsdLayer(const PsdFile& file, size_t layer);
// The composite (merged image), one plane per header channel, as stored: colour matted over
// white when the composite has alpha.
Result<std::vector<PsdPlane>> decodePsdComposite(const PsdFile& file);

}  // namespace slabfarm
