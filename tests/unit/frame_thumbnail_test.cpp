// Frame thumbnails (slabfarm/frame_thumbnail.h): the size rule, the box filter's means from
// plane, constant and encoded composites (8, 16 and 32 bits; sRGB and linear), matting, and the
// error paths. A thumbnail of a real job's frame against its PSD is tests/farm/test_monitor.py.
#include "slabfarm/frame_thumbnail.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <vector>

#include "slabfarm/psd_row_codec.h"
#include "slabfarm/srgb.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

class FrameThumbnailTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("frame_thumbnail_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  struct Png {
    int width = 0, height = 0, channels = 0;
    std::vector<uint8_t> pixels;
  };
  static Png read(const fs::path& p) {
    Png png;
    auto in = OIIO::ImageInput::open(p.string());
    if (!in) return png;
    const OIIO::ImageSpec& spec = in->spec();
    png.width = spec.width;
    png.height = spec.height;
    png.channels = spec.nchannels;
    png.pixels.resize(size_t(spec.width) * spec.height * spec.nchannels);
    EXPECT_EQ(spec.format, OIIO::TypeDesc::UINT8);
    in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, png.pixels.data());
    return png;
  }
  fs::path dir_;
};

TEST(ThumbnailSize, TheLongestSideBecomes256AndSmallFramesKeepTheirSize) {
  EXPECT_EQ(thumbnailSize(1920, 1080).width, 256u);
  EXPECT_EQ(thumbnailSize(1920, 1080).height, 144u);
  EXPECT_EQ(thumbnailSize(1080, 1920).width, 144u);
  EXPECT_EQ(thumbnailSize(1080, 1920).height, 256u);
  EXPECT_EQ(thumbnailSize(200, 100).width, 200u);   // no upscaling
  EXPECT_EQ(thumbnailSize(200, 100).height, 100u);
  EXPECT_EQ(thumbnailSize(100000, 10).height, 1u);  // at least one pixel
  EXPECT_EQ(thumbnailSize(640, 480, 64).width, 64u);
  EXPECT_EQ(thumbnailSize(640, 480, 64).height, 48u);
}

// A 512x256 8-bit sRGB composite: left half red 200, right half red 40; green a ramp; blue 0.
TEST_F(FrameThumbnailTest, TheBoxFilterAveragesStoredSrgbValues) {
  const uint32_t w = 512, h = 256;
  std::vector<uint8_t> red(size_t(w) * h), green(size_t(w) * h);
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      red[size_t(y) * w + x] = x < w / 2 ? 200 : 40;
      green[size_t(y) * w + x] = uint8_t(x % 2 ? 100 : 50);  // pairs of columns average to 75
    }
  PsdDocument doc;
  doc.width = w;
  doc.height = h;
  doc.compositeHasAlpha = false;
  doc.composite.red = ChannelData::plane(red.data());
  doc.composite.green = ChannelData::plane(green.data());
  doc.composite.blue = ChannelData::constant(0.0f);
  const fs::path png = dir_ / "t.png";
  ASSERT_TRUE(writeFrameThumbnail(doc, LayerTransfer::kSrgb, png).isOk());
  const Png t = read(png);
  ASSERT_EQ(t.width, 256);
  ASSERT_EQ(t.height, 128);
  ASSERT_EQ(t.channels, 3);
  for (int x : {0, 100, 127}) EXPECT_EQ(t.pixels[size_t(x) * 3], 200) << x;
  for (int x : {128, 200, 255}) EXPECT_EQ(t.pixels[size_t(x) * 3], 40) << x;
  EXPECT_EQ(t.pixels[1], 75);
  EXPECT_EQ(t.pixels[2], 0);
  EXPECT_EQ(t.pixels[(size_t(127) * 256 + 255) * 3 + 1], 75);  // the last row and column too
}

// 32-bit composites are linear: averaged in light, then sRGB-encoded to 8 bits.
TEST_F(FrameThumbnailTest, ALinearCompositeIsAveragedInLightAndEncodedAsSrgb) {
  const uint32_t w = 4, h = 2;
  std::vector<float> red = {0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f};
  PsdDocument doc;
  doc.width = w;
  doc.height = h;
  doc.depth = 32;
  doc.compositeHasAlpha = false;
  doc.composite.red = ChannelData::plane(red.data());
  doc.composite.green = ChannelData::constant(0.2f);
  doc.composite.blue = ChannelData::constant(4.0f);  // over 1: clamped, as a viewer shows it
  const fs::path png = dir_ / "t.png";
  ASSERT_TRUE(writeFrameThumbnail(doc, LayerTransfer::kSrgb, png, 2).isOk());
  const Png t = read(png);
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 1);
  EXPECT_EQ(t.pixels[0], quantize8(srgbEncode(0.5f)));  // 188, not 128
  EXPECT_EQ(t.pixels[1], quantize8(srgbEncode(0.2f)));
  EXPECT_EQ(t.pixels[2], 255);
}

// Encoded rows (how the master's composites come, from the spool) read back the same.
TEST_F(FrameThumbnailTest, EncodedCompositeRowsGiveTheSameThumbnailAsPlanes) {
  const uint32_t w = 300, h = 30;
  std::vector<uint16_t> samples(size_t(w) * h);
  for (size_t i = 0; i < samples.size(); ++i) samples[i] = uint16_t((i * 37) % 65536);
  EncodedRows rows;
  rows.compression = PsdCompression::kRle;
  for (uint32_t y = 0; y < h; ++y) encodePsdRow(samples.data() + size_t(y) * w, w, 16, rows.compression, rows);
  auto docWith = [&](ChannelData red) {
    PsdDocument doc;
    doc.width = w;
    doc.height = h;
    doc.depth = 16;
    doc.compositeHasAlpha = false;
    doc.composite.red = std::move(red);
    return doc;
  };
  ASSERT_TRUE(writeFrameThumbnail(docWith(ChannelData::plane(samples.data())), LayerTransfer::kSrgb, dir_ / "a.png", 64)
                  .isOk());
  ASSERT_TRUE(writeFrameThumbnail(docWith(ChannelData::encoded({rows})), LayerTransfer::kSrgb, dir_ / "b.png", 64).isOk());
  const Png a = read(dir_ / "a.png"), b = read(dir_ / "b.png");
  EXPECT_EQ(a.width, 64);
  EXPECT_EQ(a.height, 6);
  EXPECT_EQ(a.pixels, b.pixels);
}

TEST_F(FrameThumbnailTest, AStraightCompositeWithAlphaIsMattedOverWhite) {
  PsdDocument doc;
  doc.width = 2;
  doc.height = 2;
  doc.compositeHasAlpha = true;
  doc.composite.red = ChannelData::constant(1.0f);
  doc.composite.green = ChannelData::constant(0.0f);
  doc.composite.blue = ChannelData::constant(0.0f);
  doc.composite.alpha = ChannelData::constant(0.0f);  // transparent: white
  ASSERT_TRUE(writeFrameThumbnail(doc, LayerTransfer::kSrgb, dir_ / "t.png").isOk());
  const Png t = read(dir_ / "t.png");
  ASSERT_EQ(t.pixels.size(), 12u);
  for (uint8_t v : t.pixels) EXPECT_EQ(v, 255);
}

TEST_F(FrameThumbnailTest, ShortRowsFailNamingTheFileAndLeaveNoFile) {
  EncodedRows rows;
  rows.compression = PsdCompression::kRaw;
  std::vector<uint8_t> one(8, 7);
  encodePsdRow(one.data(), one.size(), 8, rows.compression, rows);  // one row of four
  PsdDocument doc;
  doc.width = 8;
  doc.height = 4;
  doc.compositeHasAlpha = false;
  doc.composite.red = ChannelData::encoded({rows});
  const Status st = writeFrameThumbnail(doc, LayerTransfer::kSrgb, dir_ / "t.png");
  EXPECT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("t.png"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("row 1"), std::string::npos) << st.message();
  EXPECT_FALSE(fs::exists(dir_ / "t.png"));
  EXPECT_TRUE(fs::is_empty(dir_));  // no temporary left either
}

TEST_F(FrameThumbnailTest, AFolderThatIsNotThereFailsNamingIt) {
  PsdDocument doc;
  doc.width = 2;
  doc.height = 2;
  const Status st = writeFrameThumbnail(doc, LayerTransfer::kSrgb, dir_ / "missing" / "t.png");
  EXPECT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("missing"), std::string::npos) << st.message();
}

}  // namespace
}  // namespace slabfarm
