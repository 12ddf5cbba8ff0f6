// PsdDocument: the in-memory description of a layered RGB Photoshop document to be written.
//
// A document is a canvas size, a depth (8, 16 or 32 bits per channel), a tree of layers and
// groups (bottom-most first, as in the file) and a composite image. Pixel data is given per
// channel either as a plane the caller owns (borrowed: it must outlive writePsd) or as rows
// already encoded for the file (owned: moved in). The second form lets workers encode their
// slab rows and the master only concatenate them (docs/farm.md); the writer never holds more
// than one encoded row of its own, so memory stays bounded by what the caller hands it. Encoded
// rows may also stay in a file until they are written (EncodedRows::source).
// Plain data: build it on one thread, then hand it to writePsd.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "slabfarm/blend_mode.h"
#include "slabfarm/encoded_bytes_source.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Channel compression codes of the PSD format (this writer emits 0 and 1 only).
enum class PsdCompression : uint16_t { kRaw = 0, kRle = 1 };

// Pixel rectangle; right and bottom are exclusive. May lie partly outside the canvas.
struct PixelRect {
  int32_t left = 0, top = 0, right = 0, bottom = 0;
  int64_t width() const { return int64_t(right) - left; }
  int64_t height() const { return int64_t(bottom) - top; }
  bool empty() const { return width() <= 0 || height() <= 0; }
};

// Consecutive rows of one channel, already in file form: each row is raw big-endian samples
// (kRaw) or one PackBits run (kRle) of them, as produced by encodePsdRow (psd_row_codec.h).
// The bytes are in `bytes`, or, when `source` is set, `sourceSize` bytes at `sourceOffset` of
// it (encoded_bytes_source.h: the farm's master streams slabs from its spool files), read only
// when the document is written.
struct EncodedRows {
  PsdCompression compression = PsdCompression::kRle;
  std::vector<uint32_t> rowLengths;  // bytes of each row, top to bottom
  std::vector<uint8_t> bytes;        // the rows back to back (empty with a source)
  std::shared_ptr<const EncodedBytesSource> source;
  uint64_t sourceOffset = 0, sourceSize = 0;

  uint64_t byteCount() const { return source ? sourceSize : bytes.size(); }
  // Bytes [offset, offset + size) of the rows into out, from memory or the source.
  Status readBytes(uint64_t offset, uint8_t* out, size_t size) const;
};

// The samples of one channel over its layer's rectangle (or the canvas for the composite).
class ChannelData {
 public:
  enum class Kind { kConstant, kPlane, kEncoded };

  // Every sample = value (0..1 of the depth's range; any float at 32 bits).
  static ChannelData constant(float value);
  // width x height samples of the document depth (uint8_t, uint16_t or float), native byte
  // order, rows strideSamples apart (0 = width). Borrowed: must outlive writePsd.
  static ChannelData plane(const void* samples, size_t strideSamples = 0);
  // Pre-encoded rows, in row order; the blocks' rows must add up to the rectangle's height,
  // all blocks must use psdChannelCompression() of the document (psd_row_codec.h).
  static ChannelData encoded(std::vector<EncodedRows> blocks);

  Kind kind() const { return kind_; }
  float constantValue() const { return constant_; }
  const void* planeSamples() const { return plane_; }
  size_t planeStride() const { return stride_; }
  const std::vector<EncodedRows>& encodedBlocks() const { return blocks_; }

 private:
  Kind kind_ = Kind::kConstant;
  float constant_ = 0;
  const void* plane_ = nullptr;
  size_t stride_ = 0;
  std::vector<EncodedRows> blocks_;
};

// The four channels every record carries (ids -1, 0, 1, 2). Unset colour is 0, alpha opaque.
struct RgbaChannels {
  ChannelData alpha = ChannelData::constant(1.0f);
  ChannelData red = ChannelData::constant(0.0f);
  ChannelData green = ChannelData::constant(0.0f);
  ChannelData blue = ChannelData::constant(0.0f);
};

struct PsdLayer {
  std::string name;                 // UTF-8; stored as ASCII Pascal name + Unicode 'luni'
  uint32_t blendKey = kBlendNormal; // any key of blendModes(); kBlendPassThrough for groups
  uint8_t opacity = 255;
  bool hidden = false;
  bool clipped = false;             // clipped to the layer below
  uint32_t id = 0;                  // 'lyid'; 0 = the writer assigns a unique one
  PixelRect rect{};                 // may be empty: a layer without pixels
  RgbaChannels channels{};          // straight (not premultiplied) colour over rect

  bool isGroup = false;             // a group folder: rect and channels are ignored
  bool groupClosed = false;         // shown collapsed in Photoshop's layer panel
  std::vector<PsdLayer> children{}; // bottom-most first

  static PsdLayer group(std::string name, std::vector<PsdLayer> children,
                        uint32_t blendKey = kBlendPassThrough);
};

struct PsdDocument {
  uint32_t width = 0, height = 0;
  int depth = 8;                    // bits per channel: 8, 16 or 32
  std::vector<PsdLayer> layers;     // bottom-most first
  // The final image over the whole canvas, straight colour; the writer mattes it over white
  // as the format asks (encoded composite rows must come matted: see psd_row_codec.h).
  RgbaChannels composite;
  bool compositeHasAlpha = true;    // false: an opaque document, composite stored as RGB
  double resolutionDpi = 72.0;
  std::vector<uint8_t> iccProfile;  // image resource 1039 when not empty (icc_profile.h)
};

}  // namespace slabfarm
