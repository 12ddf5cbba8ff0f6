// blendOntoComposite (slabfarm/composite_blend.h).
#include "slabfarm/composite_blend.h"

#include <algorithm>
#include <memory>
#include <string>

#include "slabfarm/blend_math.h"
#include "slabfarm/channel_row_reader.h"
#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

// A layer's four channels read row by row over the part of its rectangle on the canvas.
struct LayerRows {
  const PsdLayer* layer;
  int32_t x0, x1, y0, y1;  // the rectangle clipped to the canvas
  std::unique_ptr<ChannelRowReader> channel[4];  // alpha, red, green, blue
  std::vector<float> row[4];

  // The next row of all four channels (readers go top down from the rectangle's top).
  Status readRow() {
    for (int c = 0; c < 4; ++c)
      if (Status st = channel[c]->next(row[c].data()); !st.isOk()) return st.withContext("layer '" + layer->name + "'");
    return Status::ok();
  }
};

Status checkLayer(const PsdLayer& l) {
  if (l.isGroup || l.clipped)
    return Status::invalidArgument("layer '" + l.name + "': groups and clipped layers are not blended into the composite");
  if (!canBlend(l.blendKey))
    return Status::invalidArgument("layer '" + l.name + "': blend mode '" + fourCCString(l.blendKey) + "' cannot be composited");
  return Status::ok();
}

// Samples of one channel in the document's native type, quantised by the one rule.
void quantizeRow(const float* in, uint32_t n, int depth, std::vector<uint8_t>& out) {
  out.resize(size_t(n) * size_t(psdBytesPerSample(depth)));
  for (uint32_t i = 0; i < n; ++i) {
    if (depth == 8) out[i] = quantize8(in[i]);
    else if (depth == 16) reinterpret_cast<uint16_t*>(out.data())[i] = quantize16(in[i]);
    else reinterpret_cast<float*>(out.data())[i] = quantize32(in[i]);
  }
}

}  // namespace

Status blendOntoComposite(PsdDocument& doc, const std::vector<const PsdLayer*>& layers, PsdCompression compression) {
  if (doc.compositeHasAlpha) return Status::invalidArgument("composite: blending layers needs an opaque composite");
  if (layers.empty()) return Status::ok();
  const uint32_t w = doc.width;
  std::vector<LayerRows> rows;
  for (const PsdLayer* l : layers) {
    if (Status st = checkLayer(*l); !st.isOk()) return st;
    LayerRows r{l, std::max(l->rect.left, 0), std::min<int32_t>(l->rect.right, int32_t(w)),
                std::max(l->rect.top, 0), std::min<int32_t>(l->rect.bottom, int32_t(doc.height)), {}, {}};
    if (r.x0 >= r.x1 || r.y0 >= r.y1) continue;
    const ChannelData* data[4] = {&l->channels.alpha, &l->channels.red, &l->channels.green, &l->channels.blue};
    for (int c = 0; c < 4; ++c) {
      r.channel[c] = std::make_unique<ChannelRowReader>(*data[c], uint32_t(l->rect.width()), doc.depth);
      r.row[c].resize(size_t(l->rect.width()));
    }
    for (int32_t above = l->rect.top; above < r.y0; ++above)  // rows above the canvas
      if (Status st = r.readRow(); !st.isOk()) return st;
    rows.push_back(std::move(r));
  }
  ChannelRowReader composite[3] = {{doc.composite.red, w, doc.depth}, {doc.composite.green, w, doc.depth},
                                   {doc.composite.blue, w, doc.depth}};
  std::vector<float> colour[3] = {std::vector<float>(w), std::vector<float>(w), std::vector<float>(w)};
  EncodedRows out[3];
  std::vector<uint8_t> samples;
  for (auto& o : out) o.compression = compression;
  for (int32_t y = 0; y < int32_t(doc.height); ++y) {
    for (int c = 0; c < 3; ++c)
      if (Status st = composite[c].next(colour[c].data()); !st.isOk()) return st.withContext("composite");
    for (LayerRows& r : rows) {
      if (y < r.y0 || y >= r.y1) continue;
      if (Status st = r.readRow(); !st.isOk()) return st;
      const float opacity = float(r.layer->opacity) / 255.0f;
      for (int32_t x = r.x0; x < r.x1; ++x) {
        const size_t i = size_t(x - r.layer->rect.left);
        float cb[3] = {colour[0][size_t(x)], colour[1][size_t(x)], colour[2][size_t(x)]};
        const float cs[3] = {r.row[1][i], r.row[2][i], r.row[3][i]};
        blendOver(r.layer->blendKey, cb, cs, std::clamp(r.row[0][i], 0.0f, 1.0f) * opacity);
        for (int c = 0; c < 3; ++c) colour[c][size_t(x)] = cb[c];
      }
    }
    for (int c = 0; c < 3; ++c) {
      quantizeRow(colour[c].data(), w, doc.depth, samples);
      encodePsdRow(samples.data(), w, doc.depth, compression, out[c]);
    }
  }
  auto block = [](EncodedRows& r) {
    std::vector<EncodedRows> v;
    v.push_back(std::move(r));
    return ChannelData::encoded(std::move(v));
  };
  doc.composite.red = block(out[0]);
  doc.composite.green = block(out[1]);
  doc.composite.blue = block(out[2]);
  return Status::ok();
}

}  // namespace slabfarm
