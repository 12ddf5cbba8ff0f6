// The writer's sample document (see psd_sample.h). Shaped like a renderer's layers
// (docs/psd-output.md): diffuse (normal) x lights (multiply) + specular (linear dodge) = final.
#include "slabfarm/psd_sample.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

// A float plane quantized to the document depth, stored as native samples.
class Plane {
 public:
  Plane(size_t w, size_t h, int depth) : w_(w), depth_(depth), bytes_(w * h * bytesPer(depth)) {}
  void set(size_t x, size_t y, float v) {
    const size_t i = y * w_ + x;
    if (depth_ == 8) bytes_[i] = quantize8(v);
    else if (depth_ == 16) store(i, quantize16(v));
    else store(i, quantize32(v));
  }
  float get(size_t x, size_t y) const {
    const size_t i = y * w_ + x;
    if (depth_ == 8) return bytes_[i] / 255.f;
    if (depth_ == 16) return load<uint16_t>(i) / 65535.f;
    return load<float>(i);
  }
  ChannelData data() const { return ChannelData::plane(bytes_.data()); }

 private:
  static size_t bytesPer(int depth) { return depth == 32 ? 4 : depth == 16 ? 2 : 1; }
  template <class T> void store(size_t i, T v) { std::memcpy(bytes_.data() + i * sizeof(T), &v, sizeof(T)); }
  template <class T> T load(size_t i) const {
    T v;
    std::memcpy(&v, bytes_.data() + i * sizeof(T), sizeof(T));
    return v;
  }
  size_t w_;
  int depth_;
  std::vector<uint8_t> bytes_;
};

struct RgbPlanes {
  RgbPlanes(size_t w, size_t h, int depth) : r(w, h, depth), g(w, h, depth), b(w, h, depth) {}
  Plane r, g, b;
  void set(size_t x, size_t y, float vr, float vg, float vb) {
    r.set(x, y, vr);
    g.set(x, y, vg);
    b.set(x, y, vb);
  }
  void attach(RgbaChannels& c) const {
    c.red = r.data();
    c.green = g.data();
    c.blue = b.data();
  }
};

}  // namespace

Status writeSamplePsd(const std::filesystem::path& path, uint32_t size, int depth,
                      const PsdWriteOptions& options) {
  // Refuse what the writer would refuse before allocating size^2 planes for it.
  if (Result<bool> psb = psdUsesPsb(size, size, options.format); !psb.ok())
    return psb.status().withContext(path.string());
  if (depth != 8 && depth != 16 && depth != 32)
    return Status::invalidArgument(path.string() + ": depth " + std::to_string(depth) +
                                   " is not 8, 16 or 32 bits");
  const size_t n = size, spot = n / 2;
  RgbPlanes diffuse(n, n, depth), lights(n, n, depth), specular(spot, spot, depth),
      notes(spot, spot / 4, depth), final(n, n, depth);
  Plane veilAlpha(n, n / 4, depth);
  for (size_t y = 0; y < n; ++y)
    for (size_t x = 0; x < n; ++x) {
      const float u = float(x) / float(n - 1), v = float(y) / float(n - 1);
      diffuse.set(x, y, 0.2f + 0.7f * u, 0.3f + 0.5f * v, 0.8f - 0.6f * u * v);
      const float d2 = (u - 0.35f) * (u - 0.35f) + (v - 0.3f) * (v - 0.3f);
      const float light = 1.0f / (1.0f + 6.0f * d2);
      lights.set(x, y, light, light, light);
    }
  // Specular: a soft highlight in the upper left quarter, offset by n/8.
  const size_t off = n / 8;
  for (size_t y = 0; y < spot; ++y)
    for (size_t x = 0; x < spot; ++x) {
      const float dx = (float(x) - spot / 2.f) / (spot / 6.f), dy = (float(y) - spot / 2.f) / (spot / 6.f);
      const float s = 0.8f * std::exp(-(dx * dx + dy * dy));
      specular.set(x, y, s, s, s * 0.9f);
    }
  for (size_t y = 0; y < spot / 4; ++y)
    for (size_t x = 0; x < spot; ++x) notes.set(x, y, (x / 8 + y / 8) % 2 ? 1.f : 0.f, 0.f, 0.f);
  // Veil: white at half opacity over the bottom quarter, alpha fading in from the left.
  for (size_t y = 0; y < n / 4; ++y)
    for (size_t x = 0; x < n; ++x) veilAlpha.set(x, y, float(x) / float(n - 1));

  // Final = diffuse * lights + specular, then the veil (normal, 50 %) over it; the hidden
  // "notes" layer does not count. Built from the quantized layer values, like a reader would.
  Plane* channels[3][4] = {{&diffuse.r, &lights.r, &specular.r, &final.r},
                           {&diffuse.g, &lights.g, &specular.g, &final.g},
                           {&diffuse.b, &lights.b, &specular.b, &final.b}};
  for (auto& ch : channels)
    for (size_t y = 0; y < n; ++y)
      for (size_t x = 0; x < n; ++x) {
        float c = ch[0]->get(x, y) * ch[1]->get(x, y);
        if (x >= off && x < off + spot && y >= off && y < off + spot)
          c += ch[2]->get(x - off, y - off);
        c = std::min(c, 1.0f);
        if (y >= n - n / 4) {
          const float a = veilAlpha.get(x, y - (n - n / 4)) * (128.f / 255.f);
          c = c * (1 - a) + a;
        }
        ch[3]->set(x, y, c);
      }

  PsdDocument doc;
  doc.width = doc.height = size;
  doc.depth = depth;
  const int32_t s = int32_t(size);
  PsdLayer d{.name = "diffuse", .rect = {0, 0, s, s}};
  diffuse.attach(d.channels);
  PsdLayer l{.name = "lights", .blendKey = kBlendMultiply, .rect = {0, 0, s, s}};
  lights.attach(l.channels);
  PsdLayer sp{.name = "specular", .blendKey = kBlendLinearDodge,
              .rect = {int32_t(off), int32_t(off), int32_t(off + spot), int32_t(off + spot)}};
  specular.attach(sp.channels);
  PsdLayer nt{.name = "notes — hidden", .hidden = true, .rect = {0, 0, int32_t(spot), int32_t(spot / 4)}};
  notes.attach(nt.channels);
  PsdLayer veil{.name = "veil ü漢", .opacity = 128, .rect = {0, s - s / 4, s, s}};
  veil.channels.red = veil.channels.green = veil.channels.blue = ChannelData::constant(1.0f);
  veil.channels.alpha = veilAlpha.data();
  PsdLayer empty{.name = "empty"};
  doc.layers = {d, PsdLayer::group("shading", {l, sp}), nt, veil, empty};
  final.attach(doc.composite);
  return writePsd(doc, path, options);
}

}  // namespace slabfarm
