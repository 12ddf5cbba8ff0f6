// Layer encoding (see layer_encoding.h and docs/layer-encoding.md).
#include "slabfarm/layer_encoding.h"

#include <cmath>
#include <cstring>
#include <string>
#include <utility>

#include "slabfarm/psd_row_codec.h"
#include "slabfarm/srgb_quantize8.h"

namespace slabfarm {
namespace {

// One channel row of quantised samples per PSD channel (A, R, G, B), in the depth's type.
struct RowScratch {
  std::vector<uint8_t> channel[4];
  void resize(size_t bytes) {
    for (auto& c : channel) c.resize(bytes);
  }
};

template <class T>
void quantiseRow(const float* px, size_t width, LayerTransfer transfer, RowScratch& s) {
  T* a = reinterpret_cast<T*>(s.channel[0].data());
  T* c[3] = {reinterpret_cast<T*>(s.channel[1].data()), reinterpret_cast<T*>(s.channel[2].data()),
             reinterpret_cast<T*>(s.channel[3].data())};
  for (size_t x = 0; x < width; ++x, px += 4) {
    if constexpr (sizeof(T) == 4) {
      for (int k = 0; k < 3; ++k) c[k][x] = quantize32(px[k]);
      a[x] = quantize32(px[3]);
    } else {
      constexpr int depth = sizeof(T) == 1 ? 8 : 16;
      for (int k = 0; k < 3; ++k) c[k][x] = T(colourSample(px[k], depth, transfer));
      a[x] = T(colourSample(px[3], depth, LayerTransfer::kLinear));
    }
  }
}

Result<EncodedLayerChannels> encodeRows(const float* pixels, int width, int y0, int y1,
                                        const LayerEncodeFormat& format, bool matte,
                                        const char* what) {
  const std::string label = std::string(what) + ": ";
  if (format.depth != 8 && format.depth != 16 && format.depth != 32)
    return Status::invalidArgument(label + "depth " + std::to_string(format.depth) +
                                   " is not 8, 16 or 32 bits");
  if (width <= 0) return Status::invalidArgument(label + "width " + std::to_string(width) + " is not positive");
  if (y0 < 0 || y1 < y0)
    return Status::invalidArgument(label + "row range [" + std::to_string(y0) + ", " +
                                   std::to_string(y1) + ") is invalid");
  if (y1 > y0 && pixels == nullptr) return Status::invalidArgument(label + "no pixels");
  const size_t w = size_t(width);
  const int bps = psdBytesPerSample(format.depth);
  RowScratch s;
  s.resize(w * size_t(bps));
  EncodedLayerChannels out;
  EncodedRows* rows[4] = {&out.alpha, &out.red, &out.green, &out.blue};
  for (EncodedRows* r : rows) {
    r->compression = format.compression;
    r->rowLengths.reserve(size_t(y1 - y0));
  }
  for (int y = y0; y < y1; ++y) {
    const float* px = pixels + size_t(y - y0) * w * 4;
    if (format.depth == 8) quantiseRow<uint8_t>(px, w, format.transfer, s);
    else if (format.depth == 16) quantiseRow<uint16_t>(px, w, format.transfer, s);
    else quantiseRow<float>(px, w, format.transfer, s);
    if (matte)  // after quantisation, exactly as the writer mattes plane samples
      for (int k = 1; k < 4; ++k)
        matteRowOverWhite(s.channel[k].data(), s.channel[0].data(), w, format.depth);
    for (int k = 0; k < 4; ++k)
      encodePsdRow(s.channel[k].data(), w, format.depth, format.compression, *rows[k]);
  }
  return out;
}

}  // namespace

uint16_t colourSample(float linear, int depth, LayerTransfer transfer) {
  if (depth == 8 && transfer == LayerTransfer::kSrgb) return srgbQuantize8(linear);
  const float v = transfer == LayerTransfer::kSrgb ? srgbEncode(linear) : linear;
  return depth == 8 ? quantize8(v) : quantize16(v);
}

Result<EncodedLayerChannels> encodeLayerRows(const float* pixels, int width, int y0, int y1,
                                             const LayerEncodeFormat& format) {
  return encodeRows(pixels, width, y0, y1, format, false, "encodeLayerRows");
}

Result<EncodedLayerChannels> encodeCompositeRows(const float* pixels, int width, int y0,
                                                 int y1, const LayerEncodeFormat& format) {
  return encodeRows(pixels, width, y0, y1, format, true, "encodeCompositeRows");
}

RgbaChannels assembleEncodedChannels(std::vector<EncodedLayerChannels> slabs) {
  std::vector<EncodedRows> blocks[4];
  for (auto& b : blocks) b.reserve(slabs.size());
  for (EncodedLayerChannels& s : slabs) {
    blocks[0].push_back(std::move(s.alpha));
    blocks[1].push_back(std::move(s.red));
    blocks[2].push_back(std::move(s.green));
    blocks[3].push_back(std::move(s.blue));
  }
  RgbaChannels c;
  c.alpha = ChannelData::encoded(std::move(blocks[0]));
  c.red = ChannelData::encoded(std::move(blocks[1]));
  c.green = ChannelData::encoded(std::move(blocks[2]));
  c.blue = ChannelData::encoded(std::move(blocks[3]));
  return c;
}

uint32_t standardBlendKey(LayerContent content) {
  switch (content) {
    case LayerContent::kLights: return kBlendMultiply;
    case LayerContent::kLuminance:
    case LayerContent::kSpecular:
    case LayerContent::kAmbient:
    case LayerContent::kReflection:
    case LayerContent::kReflBm:
    case LayerContent::kRefraction:
    case LayerContent::kTransparency:
    case LayerContent::kFog: return kBlendLinearDodge;
    default: return kBlendNormal;  // diffuse, shade colour, data contents, custom
  }
}

std::string_view standardLayerName(LayerContent content) {
  static constexpr std::string_view kNames[kLayerContentCount] = {
      "Custom",      "Diffuse",    "Lights",     "Luminance",    "Specular", "Ambient",
      "Reflection",  "Reflection Bitmap", "Refraction", "Transparency", "Fog",
      "Shade Color", "Coverage",   "Group ID",   "UV",           "Pixel Mask", "Motion Blur"};
  const int i = int(content);
  return i >= 0 && i < kLayerContentCount ? kNames[i] : std::string_view("Unknown");
}

bool isDataContent(LayerContent content) {
  switch (content) {
    case LayerContent::kCoverage:
    case LayerContent::kGroupId:
    case LayerContent::kUv:
    case LayerContent::kPixelMask:
    case LayerContent::kMotionBlur: return true;
    default: return false;
  }
}

LayerTransfer contentTransfer(LayerContent content, LayerTransfer jobTransfer) {
  return isDataContent(content) ? LayerTransfer::kLinear : jobTransfer;
}

Rgba coverageVisible(float coverage) { return {coverage, coverage, coverage, 1.0f}; }

Rgba groupIdVisible(uint32_t id) {
  if (id == 0) return {0.0f, 0.0f, 0.0f, 0.0f};
  // Integer-only, so every machine gets the same colour. The hue steps by the golden ratio of
  // a turn per id (137.5°), so neighbouring ids always differ clearly; saturation and value
  // come from the lowbias32 hash (C. Wellons) to separate ids whose hues come close.
  uint32_t h = id;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  const uint32_t hue = (id * 0x9E3779B9u) >> 16;           // 16-bit fraction of a turn
  const uint32_t sat = 128u + (h & 0xFFu) * 127u / 255u;   // 128..255
  const uint32_t val = 160u + ((h >> 8) & 0xFFu) * 95u / 255u;  // 160..255: never near black
  const uint32_t sector = (hue * 6u) >> 16, f = (hue * 6u) & 0xFFFFu;
  const uint32_t p = val * (255u - sat) / 255u;
  const uint32_t q = val * (255u - ((sat * f) >> 16)) / 255u;
  const uint32_t t = val * (255u - ((sat * (65535u - f)) >> 16)) / 255u;
  uint32_t r = val, g = t, b = p;  // sector 0
  switch (sector) {
    case 1: r = q, g = val, b = p; break;
    case 2: r = p, g = val, b = t; break;
    case 3: r = p, g = q, b = val; break;
    case 4: r = t, g = p, b = val; break;
    case 5: r = val, g = p, b = q; break;
    default: break;
  }
  // Levels k/255: exact at 8 bits and at 16 (k·257).
  return {float(r) / 255.0f, float(g) / 255.0f, float(b) / 255.0f, 1.0f};
}

Rgba uvVisible(float u, float v, float natural) { return {u, v, 0.0f, natural}; }

Rgba motionVisible(float dx, float dy, float scale) {
  return {0.5f + dx / (2.0f * scale), 0.5f + dy / (2.0f * scale), 0.0f, 1.0f};
}

Rgba pixelMaskVisible(const uint8_t* bits, size_t bytes, int subpixels) {
  const int s = subpixels < 1 ? 1 : subpixels > 8 ? 8 : subpixels;
  const size_t total = size_t(s) * size_t(s);
  size_t set = 0;
  for (size_t i = 0; i < total && i / 8 < bytes; ++i) set += (bits[i / 8] >> (i % 8)) & 1u;
  const float grey = float(set) / float(total);
  return {grey, grey, grey, 1.0f};
}

Status makeDataRowVisible(LayerContent content, float* pixels, size_t width, float motionScale) {
  if (width > 0 && pixels == nullptr) return Status::invalidArgument("makeDataRowVisible: no pixels");
  if (!(motionScale > 0.0f) || std::isinf(motionScale))
    return Status::invalidArgument("makeDataRowVisible: motion scale " + std::to_string(motionScale) +
                                   " is not a positive finite number");
  for (size_t x = 0; x < width; ++x) {
    float* p = pixels + 4 * x;
    Rgba v;
    switch (content) {
      case LayerContent::kCoverage: v = coverageVisible(p[0]); break;
      case LayerContent::kGroupId: {
        // The id as the layer stores it; anything not a valid id shows as "no group".
        const float r = p[0];
        const uint32_t id = r >= 0.5f && r < 4294967296.0f ? uint32_t(std::lround(double(r))) : 0u;
        v = groupIdVisible(id);
        break;
      }
      case LayerContent::kUv: v = uvVisible(p[0], p[1], p[3]); break;
      case LayerContent::kMotionBlur: v = motionVisible(p[0], p[1], motionScale); break;
      default:
        return Status::invalidArgument(std::string("makeDataRowVisible: content '") +
                                       layerContentName(content) + "' has no float visible form");
    }
    std::memcpy(p, v.data(), sizeof(v));
  }
  return Status::ok();
}

}  // namespace slabfarm
