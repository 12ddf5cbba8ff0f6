// Bundle manifests (docs/bundles.md): a scene's manifest names the same files in the same order
// as its archive, each with its size and SHA-256, and predicts the archive's hash and size (what
// an older worker fetches); encode/decode round trip; hostile manifests refused in one line.
#include "slabfarm/bundle_manifest.h"

#include <gtest/gtest.h>

#include <cstring>

#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using testing_support::expectOneLine;
using testing_support::readFile;
using testing_support::writeFile;

class BundleManifestTest : public testing_support::TempDirTest {};

std::span<const uint8_t> span(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

TEST_F(BundleManifestTest, NamesTheArchivesFilesAndPredictsItsHash) {
  const fs::path scene = testing_support::writeTwoQuadGltf(dir_ / "src");
  Result<SceneManifest> made = makeSceneManifest(scene);
  ASSERT_TRUE(made.ok()) << made.status().message();
  Result<SceneBundle> bundle = makeSceneBundle(scene);
  ASSERT_TRUE(bundle.ok()) << bundle.status().message();
  const SceneManifest& m = made.value();

  EXPECT_EQ(m.sceneName, "shot/scene.gltf");
  EXPECT_EQ(m.archiveSha256, bundle.value().sha256);
  EXPECT_EQ(m.archiveSize, bundle.value().bytes.size());
  EXPECT_EQ(manifestArchiveSize(m.manifest), bundle.value().bytes.size());
  Result<std::vector<BundleEntry>> index = readBundleIndex(bundle.value().bytes);
  ASSERT_TRUE(index.ok());
  ASSERT_EQ(m.manifest.files.size(), index.value().size());
  for (size_t i = 0; i < m.manifest.files.size(); ++i) {
    const ManifestFile& f = m.manifest.files[i];
    EXPECT_EQ(f.name, index.value()[i].name);
    EXPECT_EQ(f.size, index.value()[i].size);
    EXPECT_EQ(f.sha256, sha256Of(span(readFile(m.paths[i]))));
    EXPECT_EQ(m.paths[i], dir_ / "src" / f.name);
  }
  EXPECT_EQ(m.sha256, sha256Of(m.bytes));
  Result<BundleManifest> back = decodeManifest(m.bytes);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(encodeManifest(back.value()), m.bytes);

  // One file changed: one entry's hash changes, the others' stay.
  writeFile(dir_ / "src/assets/wood.png", testing_support::tinyPng() + "more");
  Result<SceneManifest> again = makeSceneManifest(scene);
  ASSERT_TRUE(again.ok());
  size_t changed = 0;
  for (size_t i = 0; i < m.manifest.files.size(); ++i)
    changed += again.value().manifest.files[i].sha256 != m.manifest.files[i].sha256 ? 1 : 0;
  EXPECT_EQ(changed, 1u);
  EXPECT_NE(again.value().sha256, m.sha256);
}

// A manifest of (name, size) entries with zero hashes, encoded without checks.
std::vector<uint8_t> rawManifest(const std::vector<std::pair<std::string, uint64_t>>& entries) {
  BundleManifest m;
  for (const auto& [name, size] : entries) m.files.push_back({name, size, Sha256{}});
  return encodeManifest(m);
}

TEST_F(BundleManifestTest, HostileManifestsAreRefusedInOneLine) {
  auto refused = [](std::vector<uint8_t> bytes, const std::string& part) {
    Result<BundleManifest> r = decodeManifest(bytes);
    ASSERT_FALSE(r.ok()) << part;
    EXPECT_EQ(r.status().code(), StatusCode::kCorrupt);
    expectOneLine(r.status().message(), "manifest: ", part);
  };
  refused({'n', 'o', 'p', 'e'}, "not a slabfarm bundle manifest (no SFMANIFT header)");
  refused(rawManifest({}), "no entries");
  refused(rawManifest({{"../x", 1}}), "entry 1 of 1: name '../x': a '..' component");
  refused(rawManifest({{"a", 1}, {"a", 2}}), "entry 2 of 2: name 'a' repeats entry 1");
  refused(rawManifest({{"a", 1}, {"a/b", 2}}), "entry 2 of 2: name 'a/b' goes below entry 1, a file");
  refused(rawManifest({{"a", uint64_t(5) << 30}}), "the files would exceed 4294967296 bytes");
  std::vector<uint8_t> trailing = rawManifest({{"a", 1}});
  trailing.push_back(0);
  refused(trailing, "1 bytes after the last entry");
  std::vector<uint8_t> truncated = rawManifest({{"a", 1}});
  truncated.resize(truncated.size() - 3);
  refused(truncated, "entry 1 of 1: truncated at byte 20");
  std::vector<uint8_t> version = rawManifest({{"a", 1}});
  version[8] = 2;
  refused(version, "format version 2 (this build reads 1)");
  BundleLimits small;
  small.maxEntries = 1;
  Result<BundleManifest> many = decodeManifest(rawManifest({{"a", 1}, {"b", 1}}), small);
  ASSERT_FALSE(many.ok());
  expectOneLine(many.status().message(), "manifest: ", "more than the cap of");
}

}  // namespace
}  // namespace slabfarm::worker
