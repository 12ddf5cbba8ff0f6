// blendOntoComposite and the blend math (slabfarm/composite_blend.h, blend_math.h): layers
// blended onto the stored composite the way psd-tools' and the PDF specification's formulas do.
#include "slabfarm/composite_blend.h"

#include <gtest/gtest.h>

#include <cstring>

#include "slabfarm/blend_math.h"
#include "slabfarm/channel_row_reader.h"
#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

// One channel of `values` (w x h, 0..1, or floats at 32 bits) as encoded RLE rows.
ChannelData encodedChannel(const std::vector<float>& values, uint32_t w, int depth) {
  EncodedRows rows;
  rows.compression = PsdCompression::kRle;
  std::vector<uint8_t> samples(size_t(w) * size_t(psdBytesPerSample(depth)));
  for (size_t y = 0; y * w < values.size(); ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      const float v = values[y * w + x];
      if (depth == 8) samples[x] = quantize8(v);
      else if (depth == 16) reinterpret_cast<uint16_t*>(samples.data())[x] = quantize16(v);
      else reinterpret_cast<float*>(samples.data())[x] = quantize32(v);
    }
    encodePsdRow(samples.data(), w, depth, rows.compression, rows);
  }
  std::vector<EncodedRows> blocks;
  blocks.push_back(std::move(rows));
  return ChannelData::encoded(std::move(blocks));
}

std::vector<float> readChannel(const ChannelData& c, uint32_t w, uint32_t h, int depth) {
  std::vector<float> out(size_t(w) * h);
  ChannelRowReader reader(c, w, depth);
  for (uint32_t y = 0; y < h; ++y) EXPECT_TRUE(reader.next(out.data() + size_t(y) * w).isOk());
  return out;
}

PsdDocument twoByTwo(int depth, float grey) {
  PsdDocument doc;
  doc.width = doc.height = 2;
  doc.depth = depth;
  doc.compositeHasAlpha = false;
  const std::vector<float> g(4, grey);
  doc.composite.red = encodedChannel(g, 2, depth);
  doc.composite.green = encodedChannel(g, 2, depth);
  doc.composite.blue = encodedChannel(g, 2, depth);
  return doc;
}

TEST(BlendMath, SeparableModesFollowTheirFormulas) {
  const float b[3] = {0.25f, 0.5f, 0.8f}, s[3] = {0.5f, 0.75f, 0.4f};
  float out[3];
  blendPixel(kBlendMultiply, b, s, out);
  EXPECT_FLOAT_EQ(out[2], 0.8f * 0.4f);
  blendPixel(kBlendLinearDodge, b, s, out);
  EXPECT_FLOAT_EQ(out[1], 1.25f);  // unclamped: the quantiser clamps 8/16-bit samples
  blendPixel(fourCC("scrn"), b, s, out);
  EXPECT_FLOAT_EQ(out[0], 0.25f + 0.5f - 0.125f);
  blendPixel(fourCC("over"), b, s, out);  // backdrop 0.25 <= 0.5: multiply 2·b·s
  EXPECT_FLOAT_EQ(out[0], 2 * 0.25f * 0.5f);
  blendPixel(fourCC("diff"), b, s, out);
  EXPECT_FLOAT_EQ(out[2], 0.4f);
  EXPECT_FALSE(canBlend(kBlendPassThrough));
  for (const BlendMode& m : blendModes()) {
    if (m.key != kBlendPassThrough) {
      EXPECT_TRUE(canBlend(m.key)) << m.name;
    }
  }
}

TEST(BlendMath, LuminosityKeepsTheBackdropsHueAndTakesTheSourcesLuminance) {
  const float b[3] = {0.6f, 0.2f, 0.2f}, s[3] = {0.5f, 0.5f, 0.5f};
  float out[3];
  blendPixel(fourCC("lum "), b, s, out);
  EXPECT_NEAR(0.3f * out[0] + 0.59f * out[1] + 0.11f * out[2], 0.5f, 1e-6);
  EXPECT_GT(out[0], out[1]);
  EXPECT_FLOAT_EQ(out[1], out[2]);
}

TEST(CompositeBlend, LinearDodgeAddsAndClampsAt8And16BitsNotAt32) {
  for (int depth : {8, 16, 32}) {
    PsdDocument doc = twoByTwo(depth, 0.5f);
    PsdLayer glow{.name = "Glow", .blendKey = kBlendLinearDodge, .rect = {0, 0, 2, 2}};
    glow.channels.red = encodedChannel({0.75f, 0.0f, 0.25f, 0.0f}, 2, depth);
    ASSERT_TRUE(blendOntoComposite(doc, {&glow}, PsdCompression::kRle).isOk());
    const std::vector<float> r = readChannel(doc.composite.red, 2, 2, depth);
    const std::vector<float> g = readChannel(doc.composite.green, 2, 2, depth);
    const float tol = depth == 8 ? 1.5f / 255 : 1e-4f;  // both operands were quantised
    EXPECT_FLOAT_EQ(r[0], depth == 32 ? 1.25f : 1.0f) << depth;
    EXPECT_NEAR(r[1], 0.5f, tol) << depth;
    EXPECT_NEAR(r[2], 0.75f, tol) << depth;
    EXPECT_NEAR(g[0], 0.5f, tol) << depth;  // green of the layer is 0
  }
}

TEST(CompositeBlend, AlphaOpacityAndTheRectangleLimitTheBlend) {
  PsdDocument doc = twoByTwo(16, 0.2f);
  PsdLayer half{.name = "half", .blendKey = kBlendNormal, .opacity = 255, .rect = {1, 0, 3, 1}};
  half.channels.red = ChannelData::constant(1.0f);
  half.channels.alpha = ChannelData::constant(0.5f);
  PsdLayer faint{.name = "faint", .blendKey = kBlendNormal, .opacity = 51, .rect = {0, 1, 1, 2}};
  faint.channels.red = ChannelData::constant(0.7f);
  ASSERT_TRUE(blendOntoComposite(doc, {&half, &faint}, PsdCompression::kRaw).isOk());
  const std::vector<float> r = readChannel(doc.composite.red, 2, 2, 16);
  EXPECT_NEAR(r[0], 0.2f, 1e-4);                      // outside both rectangles
  EXPECT_NEAR(r[1], 0.2f + 0.5f * (1.0f - 0.2f), 1e-4);  // half alpha over (1, 0)
  EXPECT_NEAR(r[2], 0.2f + 0.2f * (0.7f - 0.2f), 1e-4);  // opacity 51 = 20 %
  EXPECT_NEAR(r[3], 0.2f, 1e-4);
  EXPECT_EQ(doc.composite.red.encodedBlocks().front().compression, PsdCompression::kRaw);
}

TEST(CompositeBlend, ALayerStartingAboveTheCanvasBlendsItsRowsOnTheCanvas) {
  PsdDocument doc = twoByTwo(8, 0.0f);
  PsdLayer tall{.name = "tall", .blendKey = kBlendLinearDodge, .rect = {0, -1, 2, 2}};
  tall.channels.red = encodedChannel({0.2f, 0.2f, 0.4f, 0.4f, 0.6f, 0.6f}, 2, 8);  // rows -1, 0, 1
  ASSERT_TRUE(blendOntoComposite(doc, {&tall}, PsdCompression::kRle).isOk());
  const std::vector<float> r = readChannel(doc.composite.red, 2, 2, 8);
  EXPECT_NEAR(r[0], 0.4f, 0.5f / 255);
  EXPECT_NEAR(r[2], 0.6f, 0.5f / 255);
}

TEST(CompositeBlend, RefusesWhatItCannotCompositeAndNamesTheLayer) {
  PsdDocument doc = twoByTwo(8, 0.5f);
  PsdLayer group = PsdLayer::group("Shading", {});
  Status st = blendOntoComposite(doc, {&group}, PsdCompression::kRle);
  EXPECT_NE(st.message().find("layer 'Shading'"), std::string::npos) << st.message();
  PsdLayer broken{.name = "broken", .blendKey = kBlendNormal, .rect = {0, 0, 2, 2}};
  EncodedRows rows;
  rows.rowLengths = {3, 3};
  rows.bytes = {0x05, 0x01, 0x02, 0x05, 0x01, 0x02};  // literal runs longer than the row
  std::vector<EncodedRows> blocks;
  blocks.push_back(std::move(rows));
  broken.channels.red = ChannelData::encoded(std::move(blocks));
  st = blendOntoComposite(doc, {&broken}, PsdCompression::kRle);
  EXPECT_EQ(st.code(), StatusCode::kCorrupt);
  EXPECT_NE(st.message().find("layer 'broken'"), std::string::npos) << st.message();
  doc.compositeHasAlpha = true;
  EXPECT_FALSE(blendOntoComposite(doc, {}, PsdCompression::kRle).isOk());
}

}  // namespace
}  // namespace slabfarm
