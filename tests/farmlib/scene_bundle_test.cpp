// Scene bundles: a glTF with an external buffer and textures (one outside the scene's folder)
// and an OBJ with its mtllib and textures survive pack -> unpack -> loadScene; the same files
// give the same bytes; hostile archives are refused with one line before anything is written.
#include "slabfarm/scene_bundle.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "slabfarm/scene.h"
#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using testing_support::expectOneLine;
using testing_support::filesBelow;
using testing_support::rawBundle;
using testing_support::readFile;
using testing_support::writeFile;

class SceneBundleTest : public testing_support::TempDirTest {};

TEST_F(SceneBundleTest, GltfRoundTripKeepsBufferAndTexturesBesideTheScene) {
  const fs::path scene = testing_support::writeTwoQuadGltf(dir_ / "src");
  Result<SceneBundle> bundle = makeSceneBundle(scene);
  ASSERT_TRUE(bundle.ok()) << bundle.status().message();
  const SceneBundle& b = bundle.value();
  // Rooted at the folder holding shot/ and assets/ (the "../assets/wood.png" reference).
  EXPECT_EQ(b.sceneName, "shot/scene.gltf");
  EXPECT_TRUE(b.warnings.empty());
  EXPECT_EQ(b.sha256, sha256Of(b.bytes));

  Result<std::vector<BundleEntry>> index = readBundleIndex(b.bytes);
  ASSERT_TRUE(index.ok()) << index.status().message();
  std::vector<std::string> names;
  for (const BundleEntry& e : index.value()) names.push_back(e.name);
  EXPECT_EQ(names, (std::vector<std::string>{"shot/scene.gltf", "assets/wood.png", "shot/quad data.bin",
                                             "shot/textures/checker.png"}));

  Result<fs::path> unpacked = unpackSceneBundle(b.bytes, b.sha256, dir_ / "out");
  ASSERT_TRUE(unpacked.ok()) << unpacked.status().message();
  EXPECT_EQ(unpacked.value(), dir_ / "out" / "shot" / "scene.gltf");
  EXPECT_EQ(readFile(dir_ / "out/shot/quad data.bin"), readFile(dir_ / "src/shot/quad data.bin"));
  EXPECT_EQ(readFile(dir_ / "out/assets/wood.png"), readFile(dir_ / "src/assets/wood.png"));
  EXPECT_EQ(readFile(dir_ / "out/shot/textures/checker.png"), readFile(dir_ / "src/shot/textures/checker.png"));

  // The unpacked scene loads like the original, every texture found in the bundle.
  Result<Scene> original = loadScene(scene), copy = loadScene(unpacked.value());
  ASSERT_TRUE(copy.ok()) << copy.status().message();
  EXPECT_TRUE(copy.value().warnings.empty()) << copy.value().warnings.front();
  ASSERT_EQ(copy.value().textures.size(), 2u);
  for (const Texture& t : copy.value().textures) EXPECT_TRUE(fs::exists(t.path)) << t.path;
  EXPECT_EQ(copy.value().meshes.size(), original.value().meshes.size());
}

TEST_F(SceneBundleTest, SameFilesGiveTheSameBytesWherever) {
  const fs::path a = testing_support::writeTwoQuadGltf(dir_ / "a");
  const fs::path b = testing_support::writeTwoQuadGltf(dir_ / "elsewhere" / "b");
  Result<SceneBundle> first = makeSceneBundle(a), again = makeSceneBundle(a), moved = makeSceneBundle(b);
  ASSERT_TRUE(first.ok() && again.ok() && moved.ok());
  EXPECT_EQ(first.value().bytes, again.value().bytes);
  EXPECT_EQ(first.value().sha256, moved.value().sha256);  // no absolute paths inside
  // One byte of one texture changes the address.
  writeFile(dir_ / "a/assets/wood.png", testing_support::tinyPng());
  Result<SceneBundle> changed = makeSceneBundle(a);
  ASSERT_TRUE(changed.ok());
  EXPECT_NE(changed.value().sha256, first.value().sha256);
}

TEST_F(SceneBundleTest, MissingTextureIsLeftOutWithAWarning) {
  const fs::path scene = testing_support::writeTwoQuadGltf(dir_);
  fs::remove(dir_ / "assets/wood.png");
  Result<SceneBundle> bundle = makeSceneBundle(scene);
  ASSERT_TRUE(bundle.ok()) << bundle.status().message();
  ASSERT_EQ(bundle.value().warnings.size(), 1u);
  expectOneLine(bundle.value().warnings[0], "scene.gltf: image 1 uri '../assets/wood.png'", "not found");
  // Without assets/ the root is the scene's own folder.
  EXPECT_EQ(bundle.value().sceneName, "scene.gltf");
}

TEST_F(SceneBundleTest, AbsoluteReferenceIsRefused) {
  const fs::path scene = testing_support::writeTwoQuadGltf(dir_);
  std::string text = readFile(scene);
  const std::string absolute = (dir_ / "shot/textures/checker.png").string();
  text.replace(text.find("textures/checker.png"), std::string("textures/checker.png").size(), absolute);
  writeFile(scene, text);
  Result<SceneBundle> bundle = makeSceneBundle(scene);
  ASSERT_FALSE(bundle.ok());
  expectOneLine(bundle.status().message(), scene.string() + ": image 0 uri '" + absolute + "'", "an absolute path");
}

TEST_F(SceneBundleTest, ObjCarriesItsMaterialLibraryAndTextures) {
  const fs::path obj = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!fs::exists(obj)) GTEST_SKIP() << obj << " missing (Debian package assimp-testmodels)";
  Result<SceneBundle> bundle = makeSceneBundle(obj);
  ASSERT_TRUE(bundle.ok()) << bundle.status().message();
  EXPECT_EQ(bundle.value().sceneName, "spider.obj");
  Result<fs::path> unpacked = unpackSceneBundle(bundle.value().bytes, bundle.value().sha256, dir_);
  ASSERT_TRUE(unpacked.ok()) << unpacked.status().message();
  const std::vector<std::string> files = filesBelow(dir_);
  // spider.mtl names its textures as ".\\name.jpg": the same files, found the same way.
  EXPECT_EQ(files, (std::vector<std::string>{"SpiderTex.jpg", "drkwood2.jpg", "engineflare1.jpg", "spider.mtl",
                                             "spider.obj", "wal67ar_small.jpg", "wal69ar_small.jpg"}));
  Result<Scene> original = loadScene(obj), copy = loadScene(unpacked.value());
  ASSERT_TRUE(original.ok() && copy.ok());
  ASSERT_FALSE(original.value().textures.empty());
  EXPECT_EQ(copy.value().textures.size(), original.value().textures.size());
  for (const Texture& t : copy.value().textures) {
    EXPECT_TRUE(fs::exists(t.path)) << t.path;
    EXPECT_NE(std::find(files.begin(), files.end(), t.path.filename().string()), files.end()) << t.path;
  }
  EXPECT_EQ(copy.value().materials.size(), original.value().materials.size());
  EXPECT_EQ(copy.value().warnings, std::vector<std::string>{} ) << copy.value().warnings.front();
}

TEST_F(SceneBundleTest, GlbWithExternalFilesCarriesThemToo) {
  // The two-quad document as a .glb's JSON chunk, its buffer and images still external URIs.
  const fs::path gltf = testing_support::writeTwoQuadGltf(dir_);
  std::string json = readFile(gltf);
  while (json.size() % 4) json.push_back(' ');
  auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
  const std::string glb = "glTF" + u32(2) + u32(uint32_t(12 + 8 + json.size())) + u32(uint32_t(json.size())) +
                          u32(0x4E4F534Au) + json;
  writeFile(dir_ / "shot/scene.glb", glb);
  fs::remove(gltf);
  Result<SceneBundle> bundle = makeSceneBundle(dir_ / "shot/scene.glb");
  ASSERT_TRUE(bundle.ok()) << bundle.status().message();
  Result<std::vector<BundleEntry>> index = readBundleIndex(bundle.value().bytes);
  ASSERT_TRUE(index.ok());
  std::vector<std::string> names;
  for (const BundleEntry& e : index.value()) names.push_back(e.name);
  EXPECT_EQ(names, (std::vector<std::string>{"shot/scene.glb", "assets/wood.png", "shot/quad data.bin",
                                             "shot/textures/checker.png"}));
}

// A hostile archive is refused with `part` in a one-line message, and nothing is written.
void expectRefused(const fs::path& dir, const std::vector<uint8_t>& bytes, const std::string& part,
                   const BundleLimits& limits = {}) {
  Result<fs::path> r = unpackSceneBundle(bytes, sha256Of(bytes), dir, limits);
  ASSERT_FALSE(r.ok()) << part;
  expectOneLine(r.status().message(), "scene bundle: ", part);
  EXPECT_FALSE(fs::exists(dir)) << part;
}

TEST_F(SceneBundleTest, HostileNamesAreRefused) {
  const std::string gltf = "{}";
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"../evil.so", "x"}}),
                "entry 2 of 2: name '../evil.so': a '..' component");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"a/../../evil", "x"}}), "a '..' component");
  expectRefused(dir_ / "x", rawBundle({{"/etc/cron.d/evil", "x"}}), "entry 1 of 1: name '/etc/cron.d/evil': absolute");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"tex\\a.png", "x"}}), "a '\\'");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"a//b", "x"}}), "an empty component");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"./a", "x"}}), "a '.' component");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"", "x"}}), "empty");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"a\nb", "x"}}), "name 'a?b': a control character");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"a.bin", "1"}, {"a.bin", "2"}}),
                "entry 3 of 3: name 'a.bin' repeats entry 2");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"tex", "1"}, {"tex/a.png", "2"}}),
                "name 'tex/a.png' goes below entry 2, a file");
  expectRefused(dir_ / "x", rawBundle({{"scene.gltf", gltf}, {"tex/a.png", "1"}, {"tex", "2"}}),
                "name 'tex' is a folder of entry 2");
}

TEST_F(SceneBundleTest, MalformedArchivesAreRefused) {
  const std::vector<uint8_t> good = rawBundle({{"scene.gltf", "{}"}, {"a.bin", "0123456789"}});
  std::vector<uint8_t> truncated(good.begin(), good.end() - 3);
  expectRefused(dir_ / "x", truncated, "entry 2 of 2 'a.bin': 10 bytes, only 7 left (truncated)");
  std::vector<uint8_t> headerCut(good.begin(), good.begin() + 20);
  expectRefused(dir_ / "x", headerCut, "entry 1 of 2: truncated at byte 20");
  std::vector<uint8_t> trailing = good;
  trailing.push_back(0);
  expectRefused(dir_ / "x", trailing, "1 bytes after the last entry");
  std::vector<uint8_t> magic = good;
  magic[0] = 'X';
  expectRefused(dir_ / "x", magic, "not a slabfarm scene bundle");
  std::vector<uint8_t> version = good;
  version[8] = 2;
  expectRefused(dir_ / "x", version, "format version 2 (this build reads 1)");
  expectRefused(dir_ / "x", rawBundle({}), "no entries");
  // A name length far past the bytes: refused before it is used.
  std::vector<uint8_t> hugeName = good;
  hugeName[16] = hugeName[17] = hugeName[18] = hugeName[19] = 0xff;
  expectRefused(dir_ / "x", hugeName, "entry 1 of 2: a name of 4294967295 bytes");
  // A size field of 2^64 - 1.
  std::vector<uint8_t> hugeSize = good;
  std::fill(hugeSize.begin() + 30, hugeSize.begin() + 38, 0xff);
  expectRefused(dir_ / "x", hugeSize, "18446744073709551615 bytes, only");

  BundleLimits small;
  small.maxEntries = 1;
  expectRefused(dir_ / "x", good, "2 entries, more than the cap of 1", small);
  small = {};
  small.maxBytes = 40;
  expectRefused(dir_ / "x", good, "more than the cap of 40", small);
}

TEST_F(SceneBundleTest, WrongHashIsRefusedBeforeAnythingIsWritten) {
  const std::vector<uint8_t> good = rawBundle({{"scene.gltf", "{}"}});
  Sha256 other = sha256Of(good);
  other[0] ^= 1;
  Result<fs::path> r = unpackSceneBundle(good, other, dir_ / "x");
  ASSERT_FALSE(r.ok());
  expectOneLine(r.status().message(), "scene bundle: sha256 " + shortHex(sha256Of(good)), "expected " + shortHex(other));
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

TEST_F(SceneBundleTest, UnpackNeverWritesThroughAnExistingLink) {
  // A folder of the target that is a link to elsewhere is refused, not followed.
  fs::create_directories(dir_ / "x");
  fs::create_directories(dir_ / "elsewhere");
  fs::create_directory_symlink(dir_ / "elsewhere", dir_ / "x" / "tex");
  const std::vector<uint8_t> bytes = rawBundle({{"scene.gltf", "{}"}, {"tex/a.png", "1"}});
  Result<fs::path> r = unpackSceneBundle(bytes, sha256Of(bytes), dir_ / "x");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("exists and is not a folder"), std::string::npos) << r.status().message();
  EXPECT_TRUE(filesBelow(dir_ / "elsewhere").empty());
}

}  // namespace
}  // namespace slabfarm::worker
