// TextureSampler against images written here with OpenImageIO: exact texel values at texel
// centres (v = 0 is the top row, sRGB decode of 8-bit colour, linear alpha and float texels,
// grey / grey+alpha / RGB expansion), periodic wrap, MIP filtering decoded after filtering,
// embedded PNG/JPEG read from memory, the lat-long environment mapping of scene.h, warnings for
// unreadable textures (sampled as white) and bit-identical lookups from several threads.
#include "slabfarm/texture_sampler.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "slabfarm/layer_encoding.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

OIIO::ImageSpec specFor(int w, int h, int channels, OIIO::TypeDesc type) {
  OIIO::ImageSpec spec(w, h, channels, type);
  // Our texels are straight colour; without this the PNG writer divides colour by alpha.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  return spec;
}

// Writes `pixels` (rows top to bottom, channels interleaved) as `path`; the format follows the
// extension.
template <class T>
void writeImage(const fs::path& path, int w, int h, int channels, OIIO::TypeDesc type,
                const std::vector<T>& pixels) {
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out) << path;
  ASSERT_TRUE(out->open(path.string(), specFor(w, h, channels, type))) << out->geterror();
  ASSERT_TRUE(out->write_image(type, pixels.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

// The same image encoded into memory (format from `ext`: "png", "jpg").
std::vector<std::uint8_t> encode(const std::string& ext, int w, int h, int channels,
                                 const std::vector<std::uint8_t>& pixels) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput vo(bytes);
  const std::string name = "memory." + ext;
  auto out = OIIO::ImageOutput::create(name);
  EXPECT_TRUE(out);
  if (!out) return {};
  OIIO::ImageSpec spec = specFor(w, h, channels, OIIO::TypeDesc::UINT8);
  void* proxy = &vo;
  spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxy);
  if (ext == "jpg") spec.attribute("CompressionQuality", 100);
  EXPECT_TRUE(out->open(name, spec)) << out->geterror();
  EXPECT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data())) << out->geterror();
  EXPECT_TRUE(out->close());
  return {bytes.begin(), bytes.end()};
}

Texture fileTexture(const fs::path& p) {
  Texture t;
  t.name = p.filename().string();
  t.path = p;
  return t;
}

Texture embeddedTexture(const std::string& name, std::vector<std::uint8_t> bytes,
                        const std::string& mime = "") {
  Texture t;
  t.name = name;
  t.encoded = std::move(bytes);
  t.mimeType = mime;
  return t;
}

std::unique_ptr<TextureSampler> makeSampler(const std::vector<Texture>& textures) {
  Scene scene;
  scene.textures = textures;
  Result<std::unique_ptr<TextureSampler>> r = TextureSampler::create(scene);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? std::move(r).value() : nullptr;
}

float u8(std::uint8_t v) { return static_cast<float>(v) / 255.0f; }

void expectRgba(Vec4 c, Vec4 want, float eps = 1e-6f) {
  EXPECT_NEAR(c.x, want.x, eps);
  EXPECT_NEAR(c.y, want.y, eps);
  EXPECT_NEAR(c.z, want.z, eps);
  EXPECT_NEAR(c.w, want.w, eps);
}

// Texel (x, y) of an 8-bit RGBA image as the sampler should return it.
Vec4 decoded(const std::vector<std::uint8_t>& px, int w, int x, int y) {
  const std::uint8_t* p = &px[static_cast<std::size_t>((y * w + x) * 4)];
  return {srgbDecode(u8(p[0])), srgbDecode(u8(p[1])), srgbDecode(u8(p[2])), u8(p[3])};
}

bool sameBits(Vec4 a, Vec4 b) { return std::memcmp(&a, &b, sizeof a) == 0; }

const Vec2 kPoint{0, 0};  // zero derivatives: a point lookup of the finest level

// 4x2 RGBA with distinct values per texel; texel 0 has alpha 0 under a non-black colour.
std::vector<std::uint8_t> rgba4x2() {
  std::vector<std::uint8_t> px(4 * 2 * 4);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint8_t>(20 + 7 * i);
  px[3] = 0;
  return px;
}

class TextureSamplerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("slabfarm_texture_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TextureSamplerTest, FileTexelCentresAreSrgbDecodedWithLinearStraightAlpha) {
  const std::vector<std::uint8_t> px = rgba4x2();
  writeImage(dir_ / "rgba.png", 4, 2, 4, OIIO::TypeDesc::UINT8, px);
  auto s = makeSampler({fileTexture(dir_ / "rgba.png")});
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->warnings().empty());
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      const Vec2 uv{(x + 0.5f) / 4, (y + 0.5f) / 2};  // v = 0.25 is the first (top) row written
      expectRgba(s->sample(0, uv, kPoint, kPoint), decoded(px, 4, x, y));
    }
  // Alpha 0 keeps its colour (straight alpha: glTF OPAQUE mode shows it).
  EXPECT_GT(s->sample(0, {0.125f, 0.25f}, kPoint, kPoint).x, 0.0f);
}

TEST_F(TextureSamplerTest, VZeroIsTheTopRow) {
  // Top row red, bottom row blue.
  writeImage(dir_ / "rows.png", 1, 2, 3, OIIO::TypeDesc::UINT8,
             std::vector<std::uint8_t>{255, 0, 0, 0, 0, 255});
  auto s = makeSampler({fileTexture(dir_ / "rows.png")});
  ASSERT_TRUE(s);
  expectRgba(s->sample(0, {0.5f, 0.25f}, kPoint, kPoint), {1, 0, 0, 1});
  expectRgba(s->sample(0, {0.5f, 0.75f}, kPoint, kPoint), {0, 0, 1, 1});
}

TEST_F(TextureSamplerTest, WrapIsPeriodic) {
  const std::vector<std::uint8_t> px = rgba4x2();
  writeImage(dir_ / "rgba.png", 4, 2, 4, OIIO::TypeDesc::UINT8, px);
  auto s = makeSampler({fileTexture(dir_ / "rgba.png")});
  ASSERT_TRUE(s);
  const Vec4 base = s->sample(0, {0.375f, 0.75f}, kPoint, kPoint);
  expectRgba(base, decoded(px, 4, 1, 1));
  for (Vec2 shift : {Vec2{1, 0}, Vec2{-1, 0}, Vec2{0, 3}, Vec2{-2, -5}, Vec2{1000, -1000}})
    EXPECT_TRUE(sameBits(s->sample(0, {0.375f + shift.x, 0.75f + shift.y}, kPoint, kPoint), base))
        << shift.x << "," << shift.y;
  // u = 0 is the edge between the last and the first column: half of each (filtered encoded,
  // then decoded), not the first column alone (clamp) nor half black.
  const Vec4 edge = s->sample(0, {0.0f, 0.25f}, kPoint, kPoint);
  const auto mid = [&](int c) { return (px[static_cast<std::size_t>(c)] + px[static_cast<std::size_t>(12 + c)]) / 510.0f; };
  EXPECT_NEAR(edge.x, srgbDecode(mid(0)), 1e-5f);
  EXPECT_NEAR(edge.y, srgbDecode(mid(1)), 1e-5f);
  EXPECT_NEAR(edge.w, mid(3), 1e-5f);
}

TEST_F(TextureSamplerTest, GreyExpandsAndMipFilteringDecodesAfterFiltering) {
  // 4x4 grey checker of 0 and 255.
  std::vector<std::uint8_t> px(16);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) px[static_cast<std::size_t>(y * 4 + x)] = ((x + y) % 2) ? 255 : 0;
  writeImage(dir_ / "checker.png", 4, 4, 1, OIIO::TypeDesc::UINT8, px);
  auto s = makeSampler({fileTexture(dir_ / "checker.png")});
  ASSERT_TRUE(s);
  expectRgba(s->sample(0, {0.125f, 0.125f}, kPoint, kPoint), {0, 0, 0, 1});
  expectRgba(s->sample(0, {0.375f, 0.125f}, kPoint, kPoint), {1, 1, 1, 1});
  // A footprint of the whole texture reaches the 1x1 level: encoded mean 0.5, decoded after
  // filtering (0.214), not the mean of the decoded texels (0.5).
  const Vec4 wide = s->sample(0, {0.5f, 0.5f}, {1, 0}, {0, 1});
  EXPECT_NEAR(wide.x, srgbDecode(0.5f), 0.01f);
  EXPECT_EQ(wide.x, wide.y);
  EXPECT_EQ(wide.x, wide.z);
  EXPECT_EQ(wide.w, 1.0f);
  // A footprint of a quarter of it: level 1 (2x2) already averages the checker too.
  const Vec4 quarter = s->sample(0, {0.25f, 0.25f}, {0.5f, 0}, {0, 0.5f});
  EXPECT_NEAR(quarter.x, srgbDecode(0.5f), 0.01f);
}

TEST_F(TextureSamplerTest, GreyAlphaAndRgbWithoutAlpha) {
  writeImage(dir_ / "ga.png", 2, 1, 2, OIIO::TypeDesc::UINT8, std::vector<std::uint8_t>{200, 64, 10, 255});
  writeImage(dir_ / "rgb.png", 1, 1, 3, OIIO::TypeDesc::UINT8, std::vector<std::uint8_t>{30, 130, 230});
  auto s = makeSampler({fileTexture(dir_ / "ga.png"), fileTexture(dir_ / "rgb.png")});
  ASSERT_TRUE(s);
  const float g = srgbDecode(u8(200));
  expectRgba(s->sample(0, {0.25f, 0.5f}, kPoint, kPoint), {g, g, g, u8(64)});
  const float g2 = srgbDecode(u8(10));
  expectRgba(s->sample(0, {0.75f, 0.5f}, kPoint, kPoint), {g2, g2, g2, 1});
  expectRgba(s->sample(1, {0.5f, 0.5f}, kPoint, kPoint),
             {srgbDecode(u8(30)), srgbDecode(u8(130)), srgbDecode(u8(230)), 1});
}

// 8x4 float lat-long image: r = column^2 (so the centre and the seam differ), g = row, b = 0.25
// (float texels are linear).
void writeLatLong(const fs::path& p) {
  std::vector<float> px;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) px.insert(px.end(), {float(x * x), float(y), 0.25f});
  writeImage(p, 8, 4, 3, OIIO::TypeDesc::FLOAT, px);
}

TEST_F(TextureSamplerTest, FloatTexelsAreLinear) {
  writeLatLong(dir_ / "env.exr");
  auto s = makeSampler({fileTexture(dir_ / "env.exr")});
  ASSERT_TRUE(s);
  expectRgba(s->sample(0, {5.5f / 8, 2.5f / 4}, kPoint, kPoint), {25, 2, 0.25f, 1});
}

TEST_F(TextureSamplerTest, EnvironmentIsLatLongWithYUpAndMinusZAtTheCentre) {
  writeLatLong(dir_ / "env.exr");
  auto s = makeSampler({fileTexture(dir_ / "env.exr")});
  ASSERT_TRUE(s);
  const auto env = [&](Vec3 d) { return s->environment(0, d); };
  // Bilinear texel coordinates are (u * 8 - 0.5, v * 4 - 0.5), clamped in v; r averages the
  // squares of the two columns either side of u.
  EXPECT_NEAR(env({0, 1, 0}).y, 0, 1e-6f);    // +Y: v = 0, the top row
  EXPECT_NEAR(env({0, -1, 0}).y, 3, 1e-6f);   // -Y: v = 1, the bottom row
  const Vec3 minusZ = env({0, 0, -1});        // u = 0.5 (columns 3, 4), v = 0.5
  EXPECT_NEAR(minusZ.x, 12.5f, 1e-5f);
  EXPECT_NEAR(minusZ.y, 1.5f, 1e-5f);
  EXPECT_NEAR(minusZ.z, 0.25f, 1e-6f);
  EXPECT_NEAR(env({1, 0, 0}).x, 30.5f, 1e-5f);  // +X: u = 0.75 (OIIO's environment(): 0.25)
  EXPECT_NEAR(env({-1, 0, 0}).x, 2.5f, 1e-5f);  // -X: u = 0.25
  EXPECT_NEAR(env({0, 0, 1}).x, 24.5f, 1e-5f);  // +Z: u = 1, the seam: columns 7 and 0 (periodic)
  // A texel centre hit exactly: column 6, row 1.
  const float u = 6.5f / 8, v = 1.5f / 4, phi = (u - 0.5f) * 2 * 3.14159265f, th = v * 3.14159265f;
  const Vec3 c = env({std::sin(phi) * std::sin(th), std::cos(th), -std::cos(phi) * std::sin(th)});
  EXPECT_NEAR(c.x, 36, 1e-3f);
  EXPECT_NEAR(c.y, 1, 1e-4f);
}

TEST_F(TextureSamplerTest, EmbeddedImagesAreReadFromMemory) {
  const std::vector<std::uint8_t> px = rgba4x2();
  std::vector<std::uint8_t> other = px;
  for (std::uint8_t& v : other) v = static_cast<std::uint8_t>(255 - v);
  const std::vector<std::uint8_t> grey(4 * 4 * 3, 90);
  // No file of these names exists anywhere; names without an extension, duplicate names,
  // signature vs MIME type, JPEG.
  auto s = makeSampler({embeddedTexture("albedo", encode("png", 4, 2, 4, px)),
                        embeddedTexture("albedo", encode("png", 4, 2, 4, other), "image/png"),
                        embeddedTexture("flat.jpg", encode("jpg", 4, 4, 3, grey), "image/jpeg")});
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->warnings().empty()) << s->warnings().front();
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) {
      const Vec2 uv{(x + 0.5f) / 4, (y + 0.5f) / 2};
      expectRgba(s->sample(0, uv, kPoint, kPoint), decoded(px, 4, x, y));
      expectRgba(s->sample(1, uv, kPoint, kPoint), decoded(other, 4, x, y));
    }
  const Vec4 j = s->sample(2, {0.5f, 0.5f}, kPoint, kPoint);  // JPEG is lossy: within 2 steps
  EXPECT_NEAR(srgbEncode(j.x), u8(90), 2.0f / 255);
  EXPECT_NEAR(srgbEncode(j.z), u8(90), 2.0f / 255);
  EXPECT_EQ(j.w, 1.0f);
}

TEST_F(TextureSamplerTest, UnreadableTexturesWarnAndSampleWhite) {
  Texture missing = fileTexture(dir_ / "missing.png");
  missing.name = "rock";
  std::vector<std::uint8_t> truncated = encode("png", 4, 2, 4, rgba4x2());
  truncated.resize(40);
  writeImage(dir_ / "good.png", 1, 1, 3, OIIO::TypeDesc::UINT8, std::vector<std::uint8_t>{0, 0, 0});
  auto s = makeSampler({missing, embeddedTexture("cut", truncated, "image/png"),
                        embeddedTexture("blob", {1, 2, 3, 4}), Texture{},
                        fileTexture(dir_ / "good.png")});
  ASSERT_TRUE(s);
  const std::vector<std::string>& w = s->warnings();
  ASSERT_EQ(w.size(), 4u);
  EXPECT_EQ(w[0].rfind("texture 0 'rock': ", 0), 0u) << w[0];
  EXPECT_NE(w[0].find((dir_ / "missing.png").string()), std::string::npos) << w[0];
  EXPECT_EQ(w[1].rfind("texture 1 'cut': ", 0), 0u) << w[1];
  EXPECT_NE(w[1].find("PNG"), std::string::npos) << w[1];  // the decoder's reason, not a generic one
  EXPECT_NE(w[2].find("unknown format"), std::string::npos) << w[2];
  EXPECT_NE(w[3].find("no file and no embedded image"), std::string::npos) << w[3];
  for (const std::string& line : w) EXPECT_EQ(line.find('\n'), std::string::npos) << line;
  for (int t = 0; t < 4; ++t) {
    expectRgba(s->sample(t, {0.3f, 0.6f}, {0.1f, 0}, {0, 0.1f}), {1, 1, 1, 1});
    const Vec3 e = s->environment(t, {0, 0, -1});
    EXPECT_TRUE(e.x == 1 && e.y == 1 && e.z == 1) << t;
  }
  // The readable one is unaffected; invalid indices and non-finite uvs are white too.
  expectRgba(s->sample(4, {0.5f, 0.5f}, kPoint, kPoint), {0, 0, 0, 1});
  expectRgba(s->sample(-1, {0.5f, 0.5f}, kPoint, kPoint), {1, 1, 1, 1});
  expectRgba(s->sample(5, {0.5f, 0.5f}, kPoint, kPoint), {1, 1, 1, 1});
  expectRgba(s->sample(4, {NAN, 0.5f}, kPoint, kPoint), {1, 1, 1, 1});
  expectRgba(s->sample(4, {0.5f, 0.5f}, {INFINITY, 0}, {0, NAN}), {0, 0, 0, 1});
}

TEST_F(TextureSamplerTest, LookupsFromManyThreadsAreBitIdentical) {
  // 64x64 RGBA pattern (7 MIP levels) as a file and embedded, plus the float lat-long map.
  std::vector<std::uint8_t> px(64 * 64 * 4);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      std::uint8_t* p = &px[static_cast<std::size_t>((y * 64 + x) * 4)];
      p[0] = static_cast<std::uint8_t>(x * 4);
      p[1] = static_cast<std::uint8_t>(y * 4);
      p[2] = static_cast<std::uint8_t>((x ^ y) * 4);
      p[3] = static_cast<std::uint8_t>(255 - x);
    }
  writeImage(dir_ / "pattern.png", 64, 64, 4, OIIO::TypeDesc::UINT8, px);
  writeLatLong(dir_ / "env.exr");
  const std::vector<Texture> textures = {fileTexture(dir_ / "pattern.png"),
                                         embeddedTexture("pattern", encode("png", 64, 64, 4, px)),
                                         fileTexture(dir_ / "env.exr")};
  constexpr int kQueries = 4000;
  const auto run = [](const TextureSampler& s, std::vector<Vec4>& out) {
    out.resize(kQueries);
    for (int i = 0; i < kQueries; ++i) {
      const float a = static_cast<float>(i);
      const Vec2 uv{std::sin(a * 0.37f) * 3, std::cos(a * 0.11f) * 2};
      const float d = 0.002f * static_cast<float>(i % 50);  // point lookups up to wide, anisotropic
      const int t = i % 3;
      if (t == 2) {
        const Vec3 e = s.environment(2, normalize(Vec3{std::sin(a), std::cos(a * 0.7f), std::sin(a * 1.3f)}));
        out[static_cast<std::size_t>(i)] = {e.x, e.y, e.z, 0};
      } else {
        out[static_cast<std::size_t>(i)] = s.sample(t, uv, {d, d * 0.3f}, {-d * 0.5f, d * 2});
      }
    }
  };
  auto reference = makeSampler(textures);
  ASSERT_TRUE(reference);
  std::vector<Vec4> want;
  run(*reference, want);
  // A fresh sampler filled by four threads at once, then the warm reference from four threads.
  auto fresh = makeSampler(textures);
  ASSERT_TRUE(fresh);
  for (const TextureSampler* s : {fresh.get(), reference.get()}) {
    std::vector<std::vector<Vec4>> got(4);
    std::vector<std::thread> threads;
    for (std::size_t k = 0; k < got.size(); ++k) threads.emplace_back([&, k] { run(*s, got[k]); });
    for (std::thread& th : threads) th.join();
    for (const std::vector<Vec4>& g : got)
      for (int i = 0; i < kQueries; ++i)
        ASSERT_TRUE(sameBits(g[static_cast<std::size_t>(i)], want[static_cast<std::size_t>(i)])) << i;
  }
  // The file and the embedded copy of the same image sample identically.
  const Vec2 uv{0.3f, 0.7f}, dx{0.05f, 0.01f}, dy{0.0f, 0.08f};
  EXPECT_TRUE(sameBits(reference->sample(0, uv, dx, dy), reference->sample(1, uv, dx, dy)));
}

}  // namespace
}  // namespace slabfarm
