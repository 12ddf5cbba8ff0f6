// Layer encoding: the sRGB curve, quantisation, slab rows that concatenate into exactly the
// file writePsd makes from planes, data-content visible forms and the standard blend modes.
#include "slabfarm/layer_encoding.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>

#include "slabfarm/psd_writer.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

TEST(LayerEncodingTest, SrgbKnownValues) {
  // Both branches meet at the knee: 12.92 · 0.0031308 = 0.04045.
  EXPECT_NEAR(srgbEncode(0.0031308f), 0.04045f, 1e-6f);
  EXPECT_NEAR(srgbEncode(0.00313081f), 0.04045f, 1e-6f);
  EXPECT_FLOAT_EQ(srgbEncode(0.001f), 0.01292f);
  EXPECT_NEAR(srgbEncode(0.5f), 0.735357f, 1e-5f);
  EXPECT_NEAR(srgbEncode(0.18f), 0.461356f, 1e-5f);
  EXPECT_FLOAT_EQ(srgbEncode(0.0f), 0.0f);
  EXPECT_NEAR(srgbEncode(1.0f), 1.0f, 1e-6f);
  EXPECT_NEAR(srgbDecode(0.04045f), 0.0031308f, 1e-7f);
  EXPECT_NEAR(srgbDecode(0.735357f), 0.5f, 1e-5f);
  EXPECT_NEAR(srgbDecode(1.0f), 1.0f, 1e-6f);
  EXPECT_TRUE(std::isnan(srgbEncode(std::numeric_limits<float>::quiet_NaN())));
  for (float v = 0.0f; v <= 1.0f; v += 1.0f / 512) EXPECT_NEAR(srgbDecode(srgbEncode(v)), v, 2e-6f);
}

TEST(LayerEncodingTest, SixteenBitRoundTrip) {
  // Every 16-bit sRGB code survives decode to linear float and re-encoding.
  for (uint32_t k = 0; k <= 65535; ++k) {
    const float linear = srgbDecode(float(k) / 65535.0f);
    ASSERT_EQ(colourSample(linear, 16, LayerTransfer::kSrgb), k) << "code " << k;
  }
  // And linear values come back within half a 16-bit step of the encoded curve.
  for (float v = 0.0f; v <= 1.0f; v += 1.0f / 997) {
    const float back = srgbDecode(float(colourSample(v, 16, LayerTransfer::kSrgb)) / 65535.0f);
    const float slope = v < 0.0031308f ? 1.0f / 12.92f : 2.4f * std::pow(v, 1.0f - 1.0f / 2.4f) / 1.055f;
    EXPECT_NEAR(back, v, 0.5f / 65535.0f * slope * 1.05f + 1e-7f) << v;
  }
}

TEST(LayerEncodingTest, QuantisationEdges) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_EQ(quantize8(0.0f), 0);
  EXPECT_EQ(quantize8(1.0f), 255);
  EXPECT_EQ(quantize8(-0.5f), 0);
  EXPECT_EQ(quantize8(7.0f), 255);
  EXPECT_EQ(quantize8(inf), 255);
  EXPECT_EQ(quantize8(-inf), 0);
  EXPECT_EQ(quantize8(nan), 0);
  EXPECT_EQ(quantize8(0.5f / 255.0f - 1e-6f), 0);  // just below half a step rounds down
  EXPECT_EQ(quantize8(0.5f / 255.0f + 1e-6f), 1);
  EXPECT_EQ(quantize8(254.4f / 255.0f), 254);
  EXPECT_EQ(quantize8(254.6f / 255.0f), 255);
  for (int k = 0; k <= 255; ++k) EXPECT_EQ(quantize8(float(k) / 255.0f), k);
  EXPECT_EQ(quantize16(0.0f), 0);
  EXPECT_EQ(quantize16(1.0f), 65535);
  EXPECT_EQ(quantize16(nan), 0);
  EXPECT_EQ(quantize16(2.0f), 65535);
  EXPECT_EQ(quantize16(-1e-9f), 0);
  EXPECT_EQ(quantize16(0.5f), 32768);  // 32767.5 rounds up
  EXPECT_EQ(quantize32(nan), 0.0f);
  EXPECT_EQ(quantize32(3.5f), 3.5f);  // HDR stays
  EXPECT_EQ(quantize32(-2.0f), -2.0f);
  // Transfer: linear mode quantises directly, sRGB lifts the mid-tones.
  EXPECT_EQ(colourSample(0.5f, 8, LayerTransfer::kLinear), 128);
  EXPECT_EQ(colourSample(0.5f, 8, LayerTransfer::kSrgb), 188);  // 0.7354 · 255 = 187.5
  EXPECT_EQ(colourSample(nan, 16, LayerTransfer::kSrgb), 0);
}

// A frame whose pixels have flat runs (PackBits repeats), noise (literals) and out-of-range
// values (negative, > 1, NaN).
std::vector<float> testFrame(int w, int h) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> u(-0.1f, 1.2f);
  std::vector<float> px(size_t(w) * size_t(h) * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = &px[(size_t(y) * size_t(w) + size_t(x)) * 4];
      if (x < w / 3) {
        p[0] = 0.25f, p[1] = 0.5f, p[2] = 0.75f, p[3] = 1.0f;
      } else {
        for (int k = 0; k < 4; ++k) p[k] = u(rng);
      }
    }
  px[5] = std::numeric_limits<float>::quiet_NaN();
  px[size_t(w) * 4 + 2] = 40.0f;
  return px;
}

class LayerEncodingFileTest : public ::testing::TestWithParam<int> {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("layer_encoding_test_" + std::to_string(::getpid()) + "_" + std::to_string(GetParam()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::vector<uint8_t> read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  fs::path dir_;
};

// Planes of the samples the encoder should produce, built from the scalar functions.
struct Planes {
  std::vector<uint8_t> c[4];  // A, R, G, B in the depth's native type
};
Planes quantisedPlanes(const std::vector<float>& px, size_t count, int depth, LayerTransfer t) {
  Planes p;
  const size_t bps = depth == 8 ? 1 : depth == 16 ? 2 : 4;
  for (auto& c : p.c) c.resize(count * bps);
  for (size_t i = 0; i < count; ++i)
    for (int k = 0; k < 4; ++k) {
      const float v = px[i * 4 + size_t(k == 0 ? 3 : k - 1)];
      const LayerTransfer tk = k == 0 ? LayerTransfer::kLinear : t;
      if (depth == 32) {
        const float q = quantize32(v);
        std::memcpy(&p.c[k][i * 4], &q, 4);
      } else if (depth == 16) {
        const uint16_t q = colourSample(v, 16, tk);
        std::memcpy(&p.c[k][i * 2], &q, 2);
      } else {
        p.c[k][i] = uint8_t(colourSample(v, 8, tk));
      }
    }
  return p;
}

PsdDocument documentOf(int w, int h, int depth, RgbaChannels layer, RgbaChannels composite) {
  PsdDocument doc;
  doc.width = uint32_t(w);
  doc.height = uint32_t(h);
  doc.depth = depth;
  PsdLayer l;
  l.name = "Diffuse";
  l.rect = {0, 0, w, h};
  l.channels = std::move(layer);
  doc.layers.push_back(std::move(l));
  doc.composite = std::move(composite);
  return doc;
}

TEST_P(LayerEncodingFileTest, SlabsConcatenateToTheWriterBytes) {
  const int depth = GetParam();
  const int w = 37, h = 23;
  const std::vector<float> px = testFrame(w, h);
  for (LayerTransfer transfer : {LayerTransfer::kSrgb, LayerTransfer::kLinear}) {
    for (bool rle : {true, false}) {
      PsdWriteOptions options;
      options.rle = rle;
      options.threads = 1;
      const LayerEncodeFormat format{depth, transfer, psdChannelCompression(w, depth, false, options)};
      // Reference: planes of the quantised samples; the writer mattes the composite itself.
      const Planes planes = quantisedPlanes(px, size_t(w) * size_t(h), depth, transfer);
      auto planeChannels = [&] {
        RgbaChannels c;
        c.alpha = ChannelData::plane(planes.c[0].data());
        c.red = ChannelData::plane(planes.c[1].data());
        c.green = ChannelData::plane(planes.c[2].data());
        c.blue = ChannelData::plane(planes.c[3].data());
        return c;
      };
      const fs::path reference = dir_ / "planes.psd";
      ASSERT_TRUE(writePsd(documentOf(w, h, depth, planeChannels(), planeChannels()), reference, options).isOk());
      const std::vector<uint8_t> expected = read(reference);
      ASSERT_GT(expected.size(), 0u);

      for (int slabRows : {1, 7, h}) {
        std::vector<EncodedLayerChannels> layerSlabs, compositeSlabs;
        for (int y0 = 0; y0 < h; y0 += slabRows) {
          const int y1 = std::min(h, y0 + slabRows);
          const float* rows = px.data() + size_t(y0) * size_t(w) * 4;
          Result<EncodedLayerChannels> l = encodeLayerRows(rows, w, y0, y1, format);
          Result<EncodedLayerChannels> c = encodeCompositeRows(rows, w, y0, y1, format);
          ASSERT_TRUE(l.ok()) << l.status().message();
          ASSERT_TRUE(c.ok()) << c.status().message();
          ASSERT_EQ(l.value().alpha.rowLengths.size(), size_t(y1 - y0));
          layerSlabs.push_back(std::move(l).value());
          compositeSlabs.push_back(std::move(c).value());
        }
        const fs::path slabbed = dir_ / "slabs.psd";
        Status s = writePsd(documentOf(w, h, depth, assembleEncodedChannels(std::move(layerSlabs)),
                                       assembleEncodedChannels(std::move(compositeSlabs))),
                            slabbed, options);
        ASSERT_TRUE(s.isOk()) << s.message();
        EXPECT_EQ(read(slabbed), expected)
            << "depth " << depth << " slab rows " << slabRows << " rle " << rle << " srgb "
            << (transfer == LayerTransfer::kSrgb);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Depths, LayerEncodingFileTest, ::testing::Values(8, 16, 32));

TEST(LayerEncodingTest, RowsAreTheDocumentSamples) {
  // One 8-bit row: sRGB colour, linear alpha, composite matted over white.
  const float px[8] = {0.5f, 0.0f, 1.0f, 1.0f, 0.5f, 0.5f, 0.5f, 0.0f};
  const LayerEncodeFormat raw{8, LayerTransfer::kSrgb, PsdCompression::kRaw};
  Result<EncodedLayerChannels> l = encodeLayerRows(px, 2, 4, 5, raw);
  ASSERT_TRUE(l.ok());
  EXPECT_EQ(l.value().alpha.bytes, (std::vector<uint8_t>{255, 0}));
  EXPECT_EQ(l.value().red.bytes, (std::vector<uint8_t>{188, 188}));
  EXPECT_EQ(l.value().green.bytes, (std::vector<uint8_t>{0, 188}));
  EXPECT_EQ(l.value().blue.bytes, (std::vector<uint8_t>{255, 188}));
  Result<EncodedLayerChannels> c = encodeCompositeRows(px, 2, 4, 5, raw);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.value().red.bytes, (std::vector<uint8_t>{188, 255}));  // transparent → white
  EXPECT_EQ(c.value().alpha.bytes, (std::vector<uint8_t>{255, 0}));
  // 16 bits are big-endian in the file.
  Result<EncodedLayerChannels> b = encodeLayerRows(px, 1, 0, 1, {16, LayerTransfer::kLinear, PsdCompression::kRaw});
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b.value().red.bytes, (std::vector<uint8_t>{0x80, 0x00}));  // 32768
  // An empty range is no rows, not an error.
  Result<EncodedLayerChannels> e = encodeLayerRows(nullptr, 3, 2, 2, raw);
  ASSERT_TRUE(e.ok());
  EXPECT_TRUE(e.value().red.rowLengths.empty());
}

TEST(LayerEncodingTest, BadArgumentsNameTheArgument) {
  const float px[4] = {0, 0, 0, 0};
  auto message = [&](int width, int y0, int y1, int depth, const float* p) {
    return encodeLayerRows(p, width, y0, y1, {depth, LayerTransfer::kSrgb, PsdCompression::kRle})
        .status().message();
  };
  EXPECT_EQ(message(1, 0, 1, 12, px), "encodeLayerRows: depth 12 is not 8, 16 or 32 bits");
  EXPECT_EQ(message(0, 0, 1, 8, px), "encodeLayerRows: width 0 is not positive");
  EXPECT_EQ(message(1, 3, 2, 8, px), "encodeLayerRows: row range [3, 2) is invalid");
  EXPECT_EQ(message(1, 0, 1, 8, nullptr), "encodeLayerRows: no pixels");
  EXPECT_FALSE(encodeCompositeRows(px, 1, -1, 0, {}).ok());
}

TEST(LayerEncodingTest, GroupIdColoursArePinnedAndDistinct) {
  EXPECT_EQ(groupIdVisible(0), (Rgba{0, 0, 0, 0}));
  // Pinned: a change here changes every group-ID layer ever written.
  auto bytes = [](uint32_t id) {
    const Rgba c = groupIdVisible(id);
    EXPECT_EQ(c[3], 1.0f);
    return std::array<int, 3>{quantize8(c[0]), quantize8(c[1]), quantize8(c[2])};
  };
  EXPECT_EQ(bytes(1), (std::array<int, 3>{26, 81, 213}));
  EXPECT_EQ(bytes(2), (std::array<int, 3>{118, 172, 42}));
  EXPECT_EQ(bytes(1000), (std::array<int, 3>{200, 95, 68}));
  // Exact at 16 bits too (levels are k/255 = k·257/65535).
  const Rgba c = groupIdVisible(7);
  EXPECT_EQ(quantize16(c[0]), quantize8(c[0]) * 257);
  std::set<std::array<int, 3>> seen;
  for (uint32_t id = 1; id <= 256; ++id) {
    const std::array<int, 3> b = bytes(id);
    EXPECT_TRUE(seen.insert(b).second) << "id " << id << " repeats a colour";
    EXPECT_GE(std::max({b[0], b[1], b[2]}), 160) << "id " << id << " is near black";
    if (id > 1) {  // neighbours differ clearly, not by a shade
      const std::array<int, 3> p = bytes(id - 1);
      const int d = std::abs(b[0] - p[0]) + std::abs(b[1] - p[1]) + std::abs(b[2] - p[2]);
      EXPECT_GE(d, 96) << "ids " << id - 1 << " and " << id;
    }
  }
}

TEST(LayerEncodingTest, DataVisibleForms) {
  EXPECT_EQ(coverageVisible(0.25f), (Rgba{0.25f, 0.25f, 0.25f, 1.0f}));
  EXPECT_EQ(uvVisible(0.25f, 0.75f, 1.0f), (Rgba{0.25f, 0.75f, 0.0f, 1.0f}));
  EXPECT_EQ(motionVisible(0, 0), (Rgba{0.5f, 0.5f, 0.0f, 1.0f}));
  EXPECT_EQ(motionVisible(kMotionVisibleScale, -kMotionVisibleScale), (Rgba{1.0f, 0.0f, 0.0f, 1.0f}));
  EXPECT_EQ(motionVisible(4, 8, 8), (Rgba{0.75f, 1.0f, 0.0f, 1.0f}));
  const uint8_t mask[2] = {0xFF, 0x01};  // 9 bits set of a 3x3 mask, then ignored bits
  EXPECT_EQ(pixelMaskVisible(mask, 2, 3)[0], 1.0f);
  const uint8_t half[8] = {0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F, 0x0F};
  EXPECT_EQ(pixelMaskVisible(half, 8, 8)[0], 0.5f);
  EXPECT_EQ(pixelMaskVisible(half, 1, 2)[0], 1.0f);  // 2x2: bits 0..3 all set
  EXPECT_EQ(pixelMaskVisible(half, 1, 4)[0], 0.25f); // 4 of 16; the missing bytes count as 0

  float row[12] = {3.0f, 0, 0, 1, 0.0f, 0, 0, 1, -5.0f, 0, 0, 1};
  ASSERT_TRUE(makeDataRowVisible(LayerContent::kGroupId, row, 3).isOk());
  EXPECT_EQ((Rgba{row[0], row[1], row[2], row[3]}), groupIdVisible(3));
  EXPECT_EQ((Rgba{row[4], row[5], row[6], row[7]}), groupIdVisible(0));
  EXPECT_EQ((Rgba{row[8], row[9], row[10], row[11]}), groupIdVisible(0));
  float uv[4] = {0.1f, 0.2f, 0.9f, 0.0f};
  ASSERT_TRUE(makeDataRowVisible(LayerContent::kUv, uv, 1).isOk());
  EXPECT_EQ((Rgba{uv[0], uv[1], uv[2], uv[3]}), (Rgba{0.1f, 0.2f, 0.0f, 0.0f}));
  float mv[4] = {-16.0f, 32.0f, 0, 0};
  ASSERT_TRUE(makeDataRowVisible(LayerContent::kMotionBlur, mv, 1, 32.0f).isOk());
  EXPECT_EQ((Rgba{mv[0], mv[1], mv[2], mv[3]}), (Rgba{0.25f, 1.0f, 0.0f, 1.0f}));
  EXPECT_EQ(makeDataRowVisible(LayerContent::kPixelMask, mv, 1).message(),
            "makeDataRowVisible: content 'pixel_mask' has no float visible form");
  EXPECT_FALSE(makeDataRowVisible(LayerContent::kMotionBlur, mv, 1, 0.0f).isOk());
}

TEST(LayerEncodingTest, StandardBlendKeysAndNames) {
  EXPECT_EQ(standardBlendKey(LayerContent::kDiffuse), fourCC("norm"));
  EXPECT_EQ(standardBlendKey(LayerContent::kLights), fourCC("mul "));
  EXPECT_EQ(standardBlendKey(LayerContent::kShadeColor), fourCC("norm"));
  for (LayerContent c : {LayerContent::kLuminance, LayerContent::kSpecular, LayerContent::kAmbient,
                         LayerContent::kReflection, LayerContent::kReflBm, LayerContent::kRefraction,
                         LayerContent::kTransparency, LayerContent::kFog})
    EXPECT_EQ(standardBlendKey(c), fourCC("lddg")) << layerContentName(c);
  for (LayerContent c : {LayerContent::kCoverage, LayerContent::kGroupId, LayerContent::kUv,
                         LayerContent::kPixelMask, LayerContent::kMotionBlur, LayerContent::kCustom}) {
    EXPECT_EQ(standardBlendKey(c), fourCC("norm")) << layerContentName(c);
    EXPECT_EQ(isDataContent(c), c != LayerContent::kCustom);
    EXPECT_EQ(contentTransfer(c, LayerTransfer::kSrgb),
              c == LayerContent::kCustom ? LayerTransfer::kSrgb : LayerTransfer::kLinear);
  }
  EXPECT_EQ(contentTransfer(LayerContent::kDiffuse, LayerTransfer::kSrgb), LayerTransfer::kSrgb);
  std::set<std::string_view> names;
  for (int i = 0; i < kLayerContentCount; ++i) {
    const std::string_view n = standardLayerName(LayerContent(i));
    EXPECT_FALSE(n.empty());
    EXPECT_LE(n.size(), kLayerNameMaxBytes);
    EXPECT_TRUE(names.insert(n).second) << n;
  }
  EXPECT_EQ(standardLayerName(LayerContent::kGroupId), "Group ID");
  EXPECT_EQ(standardLayerName(LayerContent::kLights), "Lights");
}

}  // namespace
}  // namespace slabfarm
