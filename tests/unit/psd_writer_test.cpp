// writePsd: limits, error paths, atomic output, and equivalence of the input forms.
// The file's structure is checked by psd_reader_test and by the external readers of
// tests/conformance; these tests pin what only the writer can promise.
#include "slabfarm/psd_writer.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <random>

#include "slabfarm/channel_row_reader.h"
#include "slabfarm/encoded_bytes_source.h"
#include "slabfarm/psd_row_codec.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

class PsdWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("psd_writer_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all);
    fs::remove_all(dir_);
  }
  static std::vector<uint8_t> read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  size_t filesIn(const fs::path& d) const {
    return size_t(std::distance(fs::directory_iterator(d), fs::directory_iterator()));
  }
  fs::path dir_;
};

// A w x h document with one noisy layer given as planes.
struct NoisyDoc {
  NoisyDoc(uint32_t w, uint32_t h, int depth) : planes(4) {
    std::mt19937 rng(42);
    const size_t bytes = size_t(w) * h * size_t(psdBytesPerSample(depth));
    for (auto& p : planes) {
      p.resize(bytes);
      for (size_t i = 0; i < bytes; ++i) p[i] = uint8_t(i % 97 < 50 ? 7 : rng());
      if (depth == 32)  // keep floats finite
        for (size_t i = 3; i < bytes; i += 4) p[i] = 0x3F;
    }
    doc.width = w;
    doc.height = h;
    doc.depth = depth;
    PsdLayer l{.name = "noise", .rect = {0, 0, int32_t(w), int32_t(h)}};
    l.channels = channels();
    doc.layers.push_back(l);
    doc.composite = channels();
  }
  RgbaChannels channels() const {
    RgbaChannels c;
    c.red = ChannelData::plane(planes[0].data());
    c.green = ChannelData::plane(planes[1].data());
    c.blue = ChannelData::plane(planes[2].data());
    c.alpha = ChannelData::plane(planes[3].data());
    return c;
  }
  std::vector<std::vector<uint8_t>> planes;
  PsdDocument doc;
};

ChannelData encodedFrom(const std::vector<uint8_t>& plane, uint32_t w, uint32_t h, int depth,
                        PsdCompression c, size_t blockRows) {
  std::vector<EncodedRows> blocks;
  const size_t rowBytes = size_t(w) * size_t(psdBytesPerSample(depth));
  for (uint32_t y = 0; y < h; ++y) {
    if (y % blockRows == 0) {
      blocks.emplace_back();
      blocks.back().compression = c;
    }
    encodePsdRow(plane.data() + y * rowBytes, w, depth, c, blocks.back());
  }
  return ChannelData::encoded(std::move(blocks));
}

TEST_F(PsdWriterTest, EncodedRowsGiveTheSameBytesAsPlanes) {
  for (int depth : {8, 16, 32}) {
    NoisyDoc n(37, 23, depth);
    ASSERT_TRUE(writePsd(n.doc, dir_ / "planes.psd").isOk());
    const PsdCompression c = psdChannelCompression(37, depth, false, PsdWriteOptions{});
    RgbaChannels& ch = n.doc.layers[0].channels;
    ch.red = encodedFrom(n.planes[0], 37, 23, depth, c, 5);
    ch.green = encodedFrom(n.planes[1], 37, 23, depth, c, 1);
    ch.blue = encodedFrom(n.planes[2], 37, 23, depth, c, 23);
    ch.alpha = encodedFrom(n.planes[3], 37, 23, depth, c, 7);
    ASSERT_TRUE(writePsd(n.doc, dir_ / "encoded.psd").isOk());
    EXPECT_EQ(read(dir_ / "planes.psd"), read(dir_ / "encoded.psd")) << depth;
  }
}

// The channel's blocks with their bytes moved to the end of `file` (EncodedRows::source), as
// the farm's master leaves slabs in its spool files.
ChannelData streamedFrom(const ChannelData& data, const fs::path& file) {
  std::vector<EncodedRows> blocks = data.encodedBlocks();
  const auto source = fileBytesSource(file);
  std::ofstream out(file, std::ios::binary | std::ios::app);
  for (EncodedRows& b : blocks) {
    out.seekp(0, std::ios::end);
    b.sourceOffset = uint64_t(out.tellp());
    out.write(reinterpret_cast<const char*>(b.bytes.data()), std::streamsize(b.bytes.size()));
    b.sourceSize = b.bytes.size();
    b.bytes.clear();
    b.source = source;
  }
  return ChannelData::encoded(std::move(blocks));
}

// Rows left in a file until the document is written give the same PSD, and the same rows to a
// ChannelRowReader (the composite's blending, the EXR writer); a file gone meanwhile fails the
// write naming it, and no output is left.
TEST_F(PsdWriterTest, EncodedRowsReadFromAFileGiveTheSameBytes) {
  for (int depth : {8, 32}) {
    SCOPED_TRACE(depth);
    NoisyDoc n(37, 23, depth);
    const PsdCompression c = psdChannelCompression(37, depth, false, {});
    RgbaChannels& ch = n.doc.layers[0].channels;
    ch.red = encodedFrom(n.planes[0], 37, 23, depth, c, 5);
    ch.green = encodedFrom(n.planes[1], 37, 23, depth, c, 1);
    ch.blue = encodedFrom(n.planes[2], 37, 23, depth, c, 23);
    ch.alpha = encodedFrom(n.planes[3], 37, 23, depth, c, 7);
    n.doc.compositeHasAlpha = false;
    n.doc.composite.red = encodedFrom(n.planes[0], 37, 23, depth, c, 4);
    ASSERT_TRUE(writePsd(n.doc, dir_ / "memory.psd").isOk());
    const fs::path spool = dir_ / ("spool" + std::to_string(depth));
    PsdDocument streamed = n.doc;
    RgbaChannels& sc = streamed.layers[0].channels;
    for (ChannelData* d : {&sc.red, &sc.green, &sc.blue, &sc.alpha, &streamed.composite.red}) *d = streamedFrom(*d, spool);
    ASSERT_TRUE(sc.red.encodedBlocks()[0].bytes.empty());
    ASSERT_TRUE(writePsd(streamed, dir_ / "streamed.psd").isOk());
    EXPECT_EQ(read(dir_ / "memory.psd"), read(dir_ / "streamed.psd"));
    ChannelRowReader fromMemory(ch.green, 37, depth), fromFile(sc.green, 37, depth);
    std::vector<float> a(37), b(37);
    for (int y = 0; y < 23; ++y) {
      ASSERT_TRUE(fromMemory.next(a.data()).isOk());
      ASSERT_TRUE(fromFile.next(b.data()).isOk());
      EXPECT_EQ(a, b) << "row " << y;
    }
    fs::remove(spool);
    fs::remove(dir_ / "streamed.psd");
    const Status s = writePsd(streamed, dir_ / "streamed.psd");
    ASSERT_FALSE(s.isOk());
    EXPECT_NE(s.message().find(spool.string() + ": cannot open"), std::string::npos) << s.message();
    EXPECT_FALSE(fs::exists(dir_ / "streamed.psd"));
    fs::remove(dir_ / "memory.psd");
  }
}

TEST_F(PsdWriterTest, ThreadCountDoesNotChangeTheBytes) {
  for (int depth : {8, 16, 32}) {
    NoisyDoc n(61, 19, depth);
    // Plane, constant and encoded channels mixed over several records and a matted composite.
    PsdLayer second = n.doc.layers[0];
    second.name = "second";
    second.channels.green = ChannelData::constant(0.25f);
    second.channels.blue = encodedFrom(n.planes[2], 61, 19, depth,
                                       psdChannelCompression(61, depth, false, {}), 4);
    PsdLayer group = PsdLayer::group("g", {second, n.doc.layers[0]});
    n.doc.layers.push_back(group);
    n.doc.composite.green = ChannelData::constant(0.5f);
    n.doc.compositeHasAlpha = true;
    std::vector<uint8_t> first;
    for (unsigned threads : {1u, 2u, 8u}) {
      const fs::path out = dir_ / ("t" + std::to_string(threads) + ".psd");
      ASSERT_TRUE(writePsd(n.doc, out, {.threads = threads}).isOk());
      if (first.empty()) first = read(out);
      else EXPECT_EQ(read(out), first) << "depth " << depth << ", " << threads << " threads";
    }
  }
}

TEST_F(PsdWriterTest, ConstantEqualsAPlaneOfTheSameValue) {
  PsdDocument doc;
  doc.width = 300;
  doc.height = 5;
  std::vector<uint8_t> grey(300 * 5, 128);
  PsdLayer l{.name = "g", .rect = {0, 0, 300, 5}};
  l.channels.red = ChannelData::plane(grey.data());
  doc.layers = {l};
  ASSERT_TRUE(writePsd(doc, dir_ / "plane.psd").isOk());
  doc.layers[0].channels.red = ChannelData::constant(128 / 255.f);
  ASSERT_TRUE(writePsd(doc, dir_ / "constant.psd").isOk());
  EXPECT_EQ(read(dir_ / "plane.psd"), read(dir_ / "constant.psd"));
}

TEST_F(PsdWriterTest, HeaderAndNegativeCount) {
  NoisyDoc n(8, 4, 16);
  ASSERT_TRUE(writePsd(n.doc, dir_ / "a.psd", {.layout = PsdLayerLayout::kInSection}).isOk());
  std::vector<uint8_t> f = read(dir_ / "a.psd");
  ASSERT_GT(f.size(), 26u);
  EXPECT_EQ(std::string(f.begin(), f.begin() + 4), "8BPS");
  EXPECT_EQ(f[5], 1);              // PSD
  EXPECT_EQ(f[13], 4);             // channels R, G, B, A
  EXPECT_EQ(f[23], 16);            // depth
  EXPECT_EQ(f[25], 3);             // RGB
  auto be32 = [&](size_t at) { return uint32_t(f[at]) << 24 | f[at + 1] << 16 | f[at + 2] << 8 | f[at + 3]; };
  const size_t layerSection = 30 + 4 + be32(30);  // after colour-mode data and resources
  const int16_t count = int16_t(uint16_t(f[layerSection + 8] << 8 | f[layerSection + 9]));
  EXPECT_EQ(count, -1);  // one layer; negative: the composite has alpha
}

TEST_F(PsdWriterTest, PsdRefusesMoreThan30000AndAutomaticPicksPsb) {
  PsdDocument doc;
  doc.width = 30001;
  doc.height = 2;
  Status s = writePsd(doc, dir_ / "wide.psd", {.format = PsdFormat::kPsd});
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("wide.psd"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("30000"), std::string::npos) << s.message();
  EXPECT_EQ(filesIn(dir_), 0u);
  ASSERT_TRUE(writePsd(doc, dir_ / "wide.psb").isOk());
  EXPECT_EQ(read(dir_ / "wide.psb")[5], 2);  // PSB
  EXPECT_FALSE(psdUsesPsb(300001, 1, PsdFormat::kPsb).ok());
}

TEST_F(PsdWriterTest, BadInputIsAnErrorNamingTheLayer) {
  PsdDocument doc;
  doc.width = doc.height = 4;
  doc.layers = {PsdLayer{.name = "a", .id = 5}, PsdLayer{.name = "b", .id = 5}};
  Status s = writePsd(doc, dir_ / "x.psd");
  EXPECT_NE(s.message().find("duplicate layer id 5"), std::string::npos) << s.message();
  doc.layers = {PsdLayer{.name = "through", .blendKey = kBlendPassThrough}};
  s = writePsd(doc, dir_ / "x.psd");
  EXPECT_NE(s.message().find("'through'"), std::string::npos) << s.message();
  doc.layers = {PsdLayer{.name = "odd", .blendKey = fourCC("nope")}};
  EXPECT_FALSE(writePsd(doc, dir_ / "x.psd").isOk());
  doc.layers = {PsdLayer{.name = std::string("bad\xC3", 4)}};
  EXPECT_FALSE(writePsd(doc, dir_ / "x.psd").isOk());
  doc.depth = 12;
  doc.layers.clear();
  EXPECT_FALSE(writePsd(doc, dir_ / "x.psd").isOk());
  EXPECT_EQ(filesIn(dir_), 0u);
}

TEST_F(PsdWriterTest, EncodedCompositeRowsAreCheckedLikeLayerRows) {
  NoisyDoc n(16, 8, 8);
  n.doc.compositeHasAlpha = false;
  ChannelData red = encodedFrom(n.planes[0], 16, 8, 8, PsdCompression::kRle, 3);
  std::vector<EncodedRows> blocks = red.encodedBlocks();
  blocks[1].rowLengths[0] += 1;  // lengths no longer add up to the bytes
  n.doc.composite.red = ChannelData::encoded(std::move(blocks));
  Status s = writePsd(n.doc, dir_ / "bad.psd");
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("composite channel 0: encoded row lengths do not add up"),
            std::string::npos) << s.message();
  n.doc.composite.red = encodedFrom(n.planes[0], 16, 7, 8, PsdCompression::kRle, 3);
  s = writePsd(n.doc, dir_ / "bad.psd");
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("composite channel 0: 7 encoded rows for a height of 8"),
            std::string::npos) << s.message();
  EXPECT_EQ(filesIn(dir_), 0u);
}

TEST_F(PsdWriterTest, AFailureMidWriteKeepsThePreviousFile) {
  {
    std::ofstream(dir_ / "out.psd") << "previous";
  }
  NoisyDoc n(16, 16, 8);
  // Encoded rows that do not cover the layer: found only while writing the channel data.
  n.doc.layers[0].channels.green =
      encodedFrom(n.planes[1], 16, 15, 8, PsdCompression::kRle, 4);
  Status s = writePsd(n.doc, dir_ / "out.psd");
  ASSERT_FALSE(s.isOk());
  EXPECT_NE(s.message().find("15 encoded rows for a height of 16"), std::string::npos) << s.message();
  EXPECT_EQ(read(dir_ / "out.psd"), std::vector<uint8_t>({'p', 'r', 'e', 'v', 'i', 'o', 'u', 's'}));
  EXPECT_EQ(filesIn(dir_), 1u);  // no temporary left behind
}

TEST_F(PsdWriterTest, UnwritableFolderNamesThePath) {
  Status s = writePsd(NoisyDoc(4, 4, 8).doc, dir_ / "missing" / "out.psd");
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("missing/out.psd"), std::string::npos) << s.message();
  if (::geteuid() != 0) {  // root ignores permission bits
    fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_FALSE(writePsd(NoisyDoc(4, 4, 8).doc, dir_ / "out.psd").isOk());
  }
}

TEST_F(PsdWriterTest, DiskFullIsAnErrorAndLeavesNoFile) {
  // A file-size limit makes write() fail with EFBIG just as a full disk fails with ENOSPC.
  NoisyDoc n(512, 512, 8);
  const fs::path out = dir_ / "full.psd";
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit limit{64 * 1024, 64 * 1024};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    Status s = writePsd(n.doc, out);
    bool good = !s.isOk() && s.code() == StatusCode::kIoError &&
                s.message().find("full.psd: write failed") != std::string::npos;
    ::_exit(good ? 0 : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_EQ(filesIn(dir_), 0u);
}

}  // namespace
}  // namespace slabfarm
