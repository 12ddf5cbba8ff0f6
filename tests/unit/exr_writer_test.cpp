// The EXR frame writer: channel names and types (exrChannelLayout, exrLayerName), the values
// read back through OpenImageIO, fixed bytes, and the error paths (docs/exr-output.md).
// The whole path through `slabfarm render --format exr` is tests/render/test_exr_output.py.
#include "slabfarm/exr_writer.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "slabfarm/exr_channel_layout.h"
#include "slabfarm/layer_encoding.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

class ExrWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("exr_writer_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  static std::vector<uint8_t> read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  size_t filesIn(const fs::path& d) const {
    return size_t(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
  }
  fs::path dir_;
};

std::vector<std::string> names(const std::vector<ExrLayerChannels>& layout) {
  std::vector<std::string> out;
  for (const ExrLayerChannels& l : layout)
    for (const ExrChannel& c : l.channels) out.push_back(c.name);
  return out;
}

uint32_t add(LayerRegistry& r, const std::string& name, LayerContent content, uint32_t flags = kLayerFlagLayer,
             uint32_t parent = 0, LayerDataType type = LayerDataType::kArgbReal) {
  LayerDescription d;
  d.name = name;
  d.content = content;
  d.flags = flags;
  d.parentId = parent;
  d.dataType = type;
  Result<uint32_t> id = r.create(d);
  EXPECT_TRUE(id.ok()) << id.status().message();
  return id.ok() ? id.value() : 0;
}

TEST(ExrLayerName, KeepsSafeAsciiAndReplacesEachOtherCodePoint) {
  EXPECT_EQ(exrLayerName("Diffuse"), "Diffuse");
  EXPECT_EQ(exrLayerName("Shade Color"), "Shade_Color");
  EXPECT_EQ(exrLayerName("a.b-c_d9"), "a_b-c_d9");
  EXPECT_EQ(exrLayerName("Gr\xC3\xB6\xC3\x9F" "e"), "Gr__e");  // two 2-byte code points
  EXPECT_EQ(exrLayerName("\xF0\x9F\x99\x82"), "_");             // one 4-byte code point
  EXPECT_EQ(exrLayerName(""), "layer");
}

TEST(ExrChannelLayout, NamesAndTypesPerContent) {
  LayerRegistry r;
  add(r, "Diffuse", LayerContent::kDiffuse);
  const uint32_t group = add(r, "Data", LayerContent::kCustom, kLayerFlagLayer, 0, LayerDataType::kCustom);
  add(r, "Coverage", LayerContent::kCoverage, kLayerFlagLayer | kLayerFlagHidden, group);
  add(r, "Group ID", LayerContent::kGroupId, kLayerFlagLayer | kLayerFlagHidden, group);
  add(r, "UV", LayerContent::kUv, kLayerFlagLayer, group);
  add(r, "Motion Blur", LayerContent::kMotionBlur, kLayerFlagLayer, group);
  add(r, "kept, not written", LayerContent::kCustom, 0);
  add(r, "Depth", LayerContent::kCustom);
  add(r, "Depth", LayerContent::kSpecular);  // the same name again: numbered
  const std::vector<ExrLayerChannels> layout = exrChannelLayout(r);
  EXPECT_EQ(names(layout), (std::vector<std::string>{
                               "R", "G", "B", "A",                                  // composite
                               "Diffuse.R", "Diffuse.G", "Diffuse.B", "Diffuse.A",  // no group prefix
                               "Coverage.A", "Group_ID.id", "UV.U", "UV.V", "UV.natural",
                               "Motion_Blur.X", "Motion_Blur.Y",
                               "Depth.R", "Depth.G", "Depth.B", "Depth.A",
                               "Depth_2.R", "Depth_2.G", "Depth_2.B", "Depth_2.A"}));
  ASSERT_EQ(layout.size(), 8u);
  EXPECT_TRUE(layout[0].composite);
  for (const ExrChannel& c : layout[0].channels) EXPECT_EQ(c.type, ExrSampleType::kHalf);
  for (const ExrChannel& c : layout[1].channels) EXPECT_EQ(c.type, ExrSampleType::kHalf);  // colour
  for (size_t l : {2, 3, 4, 5, 6}) {  // data and custom: float
    for (const ExrChannel& c : layout[l].channels) EXPECT_EQ(c.type, ExrSampleType::kFloat) << c.name;
  }
  for (const ExrChannel& c : layout[7].channels) EXPECT_EQ(c.type, ExrSampleType::kHalf);  // specular
  EXPECT_EQ(layout[2].channels[0].component, PsdComponent::kRed);    // coverage is in r
  EXPECT_EQ(layout[4].channels[2].component, PsdComponent::kAlpha);  // UV's natural flag is a
}

// A 32-bit document of one layer per layout entry, rows encoded in slabs as the renderer does.
struct EncodedFrame {
  EncodedFrame(uint32_t w, uint32_t h, uint32_t slabRows) : width(w), height(h) {
    doc.width = w, doc.height = h, doc.depth = 32, doc.compositeHasAlpha = false;
    composite = pixels(0.25f);
    diffuse = pixels(1.0f / 3.0f);
    coverage = pixels(0.5f);
    doc.composite = encode(composite, slabRows);
    PsdLayer d{.name = "Diffuse", .id = 1, .rect = {0, 0, int32_t(w), int32_t(h)}};
    d.channels = encode(diffuse, slabRows);
    PsdLayer c{.name = "Coverage", .hidden = true, .id = 2, .rect = d.rect};
    c.channels = encode(coverage, slabRows);
    std::vector<PsdLayer> kids;
    kids.push_back(std::move(c));
    doc.layers.push_back(std::move(d));
    doc.layers.push_back(PsdLayer::group("Data", std::move(kids)));
    layout.push_back({.composite = true, .layerId = 0, .channels = {{"R", PsdComponent::kRed, ExrSampleType::kHalf},
                                                                     {"G", PsdComponent::kGreen, ExrSampleType::kHalf},
                                                                     {"B", PsdComponent::kBlue, ExrSampleType::kHalf},
                                                                     {"A", PsdComponent::kAlpha, ExrSampleType::kHalf}}});
    layout.push_back({.composite = false, .layerId = 1, .channels = {{"Diffuse.R", PsdComponent::kRed, ExrSampleType::kHalf},
                                                                      {"Diffuse.B", PsdComponent::kBlue, ExrSampleType::kHalf}}});
    layout.push_back({.composite = false, .layerId = 2, .channels = {{"Coverage.A", PsdComponent::kRed, ExrSampleType::kFloat}}});
  }
  // RGBA pixels that differ per pixel and channel (values a half cannot hold exactly).
  std::vector<float> pixels(float scale) const {
    std::vector<float> p(size_t(width) * height * 4);
    for (size_t i = 0; i < p.size(); ++i)  // a hash, so ZIP cannot shrink the file to nothing
      p[i] = scale * float(uint32_t(i * 2654435761u) % 1000u) / 7.0f + (i % 4 == 3 ? 1.0f : 0.001f);
    return p;
  }
  RgbaChannels encode(const std::vector<float>& p, uint32_t slabRows) const {
    std::vector<EncodedLayerChannels> slabs;
    const LayerEncodeFormat format{.depth = 32, .transfer = LayerTransfer::kLinear, .compression = PsdCompression::kRle};
    for (uint32_t y0 = 0; y0 < height; y0 += slabRows) {
      const uint32_t y1 = std::min(height, y0 + slabRows);
      Result<EncodedLayerChannels> e =
          encodeLayerRows(p.data() + size_t(y0) * width * 4, int(width), int(y0), int(y1), format);
      EXPECT_TRUE(e.ok());
      slabs.push_back(std::move(e).value());
    }
    return assembleEncodedChannels(std::move(slabs));
  }
  uint32_t width, height;
  std::vector<float> composite, diffuse, coverage;
  PsdDocument doc;
  std::vector<ExrLayerChannels> layout;
};

TEST_F(ExrWriterTest, ChannelsReadBackThroughOpenImageIO) {
  EncodedFrame f(21, 37, 7);  // rows in slabs of 7; 37 rows: strips of 16 and a short one
  const fs::path path = dir_ / "frame.exr";
  ASSERT_TRUE(writeExr(f.doc, f.layout, path.string()).isOk());
  auto in = OIIO::ImageInput::open(path.string());
  ASSERT_TRUE(in) << OIIO::geterror();
  const OIIO::ImageSpec& spec = in->spec();
  EXPECT_EQ(spec.width, 21);
  EXPECT_EQ(spec.height, 37);
  EXPECT_EQ(spec.tile_width, 0);  // scanlines
  EXPECT_EQ(spec.get_string_attribute("compression"), "zip");
  std::map<std::string, int> index;
  for (int c = 0; c < spec.nchannels; ++c) index[spec.channelnames[size_t(c)]] = c;
  ASSERT_EQ(index.size(), 7u);
  for (const char* n : {"R", "G", "B", "A", "Diffuse.R", "Diffuse.B"})
    EXPECT_EQ(spec.channelformat(index.at(n)), OIIO::TypeDesc::HALF) << n;
  EXPECT_EQ(spec.channelformat(index.at("Coverage.A")), OIIO::TypeDesc::FLOAT);
  std::vector<float> px(size_t(spec.width) * spec.height * size_t(spec.nchannels));
  ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
  in->close();
  const size_t n = size_t(spec.nchannels);
  for (size_t p = 0; p < size_t(f.width) * f.height; ++p) {
    auto at = [&](const char* name) { return px[p * n + size_t(index.at(name))]; };
    auto half = [](float v) { return std::abs(v) * 0x1p-10f + 1e-7f; };  // half's rounding
    EXPECT_NEAR(at("R"), f.composite[p * 4 + 0], half(f.composite[p * 4 + 0])) << p;
    EXPECT_NEAR(at("B"), f.composite[p * 4 + 2], half(f.composite[p * 4 + 2])) << p;
    EXPECT_NEAR(at("A"), f.composite[p * 4 + 3], half(f.composite[p * 4 + 3])) << p;
    EXPECT_NEAR(at("Diffuse.B"), f.diffuse[p * 4 + 2], half(f.diffuse[p * 4 + 2])) << p;
    EXPECT_EQ(at("Coverage.A"), f.coverage[p * 4 + 0]) << p;  // float: exact
  }
}

TEST_F(ExrWriterTest, TheSameDocumentGivesTheSameBytesWhateverTheSlabs) {
  EncodedFrame a(40, 33, 5), b(40, 33, 33);
  ASSERT_TRUE(writeExr(a.doc, a.layout, (dir_ / "a.exr").string()).isOk());
  ASSERT_TRUE(writeExr(b.doc, b.layout, (dir_ / "b.exr").string()).isOk());
  ASSERT_TRUE(writeExr(a.doc, a.layout, (dir_ / "c.exr").string()).isOk());
  EXPECT_EQ(read(dir_ / "a.exr"), read(dir_ / "b.exr"));
  EXPECT_EQ(read(dir_ / "a.exr"), read(dir_ / "c.exr"));
  EXPECT_EQ(filesIn(dir_), 3u);  // no temporaries left
}

TEST_F(ExrWriterTest, BadDocumentsAreOneLineErrorsAndLeaveNoFile) {
  EncodedFrame f(8, 8, 8);
  const std::string path = (dir_ / "bad.exr").string();
  PsdDocument eight = f.doc;
  eight.depth = 8;
  EXPECT_EQ(writeExr(eight, f.layout, path).message(), path + ": an EXR is written from a 32-bit document, not 8");
  std::vector<ExrLayerChannels> unknown = f.layout;
  unknown[1].layerId = 99;
  EXPECT_EQ(writeExr(f.doc, unknown, path).message(), path + ": layer id 99 is not in the document");
  // Rows that stop short: found while writing, the temporary is removed.
  EncodedFrame shortRows(8, 8, 4);
  std::vector<EncodedRows> blocks = shortRows.doc.layers[0].channels.blue.encodedBlocks();
  blocks.pop_back();
  shortRows.doc.layers[0].channels.blue = ChannelData::encoded(std::move(blocks));
  const Status s = writeExr(shortRows.doc, shortRows.layout, path);
  EXPECT_EQ(s.message(), path + ": channel Diffuse.B: row 4 is missing or does not decode");
  EXPECT_EQ(filesIn(dir_), 0u);
  const Status missing = writeExr(f.doc, f.layout, (dir_ / "missing" / "x.exr").string());
  EXPECT_EQ(missing.code(), StatusCode::kIoError);
  EXPECT_NE(missing.message().find("missing/x.exr: cannot create"), std::string::npos) << missing.message();
}

TEST_F(ExrWriterTest, DiskFullIsAnErrorAndLeavesNoFile) {
  // A file-size limit makes write() fail with EFBIG just as a full disk fails with ENOSPC. In
  // this process, not a fork: OpenEXR's thread pool does not survive fork. Only the soft limit
  // is lowered, so it can be put back.
  EncodedFrame f(512, 256, 64);
  const fs::path out = dir_ / "full.exr";
  rlimit before{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &before), 0);
  rlimit small = before;
  small.rlim_cur = 16 * 1024;
  auto previous = ::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const Status s = writeExr(f.doc, f.layout, out.string());
  ::setrlimit(RLIMIT_FSIZE, &before);
  ::signal(SIGXFSZ, previous);
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("full.exr: write failed"), std::string::npos) << s.message();
  EXPECT_EQ(filesIn(dir_), 0u);
}

}  // namespace
}  // namespace slabfarm
