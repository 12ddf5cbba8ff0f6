// The bundle cache: put / has / scenePath, a wrong hash refused with nothing left behind, a
// damaged entry found on the first use, removed and put again, concurrent puts of one bundle,
// and the scratch folders of a dead process cleaned when the cache opens.
#include "bundle_cache.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using testing_support::expectOneLine;
using testing_support::filesBelow;
using testing_support::readFile;
using testing_support::writeFile;

class BundleCacheTest : public testing_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    Result<SceneBundle> b = makeSceneBundle(testing_support::writeTwoQuadGltf(dir_ / "src"));
    ASSERT_TRUE(b.ok()) << b.status().message();
    bundle_ = std::move(b).value();
  }
  std::unique_ptr<BundleCache> openCache() {
    Result<std::unique_ptr<BundleCache>> c = BundleCache::open(dir_ / "cache");
    EXPECT_TRUE(c.ok()) << c.status().message();
    return c.ok() ? std::move(c).value() : nullptr;
  }
  SceneBundle bundle_;
};

TEST_F(BundleCacheTest, PutThenHasAndScenePath) {
  auto cache = openCache();
  ASSERT_TRUE(cache);
  EXPECT_FALSE(cache->has(bundle_.sha256));
  Result<fs::path> absent = cache->scenePath(bundle_.sha256);
  ASSERT_FALSE(absent.ok());
  EXPECT_EQ(absent.status().code(), StatusCode::kIoError);
  expectOneLine(absent.status().message(), "scene bundle " + shortHex(bundle_.sha256) + "..", "not in the cache");

  ASSERT_TRUE(cache->put(bundle_.sha256, bundle_.bytes).isOk());
  EXPECT_TRUE(cache->has(bundle_.sha256));
  Result<fs::path> scene = cache->scenePath(bundle_.sha256);
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  EXPECT_EQ(scene.value(), dir_ / "cache" / toHex(bundle_.sha256) / "files" / "shot" / "scene.gltf");
  EXPECT_EQ(readFile(scene.value()), readFile(dir_ / "src/shot/scene.gltf"));
  // The entry's manifest and files only: no scratch folder left.
  EXPECT_EQ(filesBelow(dir_ / "cache"),
            (std::vector<std::string>{toHex(bundle_.sha256) + "/files/assets/wood.png",
                                      toHex(bundle_.sha256) + "/files/shot/quad data.bin",
                                      toHex(bundle_.sha256) + "/files/shot/scene.gltf",
                                      toHex(bundle_.sha256) + "/files/shot/textures/checker.png",
                                      toHex(bundle_.sha256) + "/manifest"}));
  // A second put of the same bundle is a no-op.
  EXPECT_TRUE(cache->put(bundle_.sha256, bundle_.bytes).isOk());
  // A new process (a new cache object) verifies the entry and finds it good.
  auto reopened = openCache();
  EXPECT_TRUE(reopened->scenePath(bundle_.sha256).ok());
}

TEST_F(BundleCacheTest, WrongHashIsRefusedAndLeavesNothing) {
  auto cache = openCache();
  Sha256 other = bundle_.sha256;
  other[5] ^= 0x40;
  const Status s = cache->put(other, bundle_.bytes);
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.code(), StatusCode::kCorrupt);
  expectOneLine(s.message(), "scene bundle " + shortHex(other) + "..: sha256 " + shortHex(bundle_.sha256), "expected " + shortHex(other));
  EXPECT_FALSE(cache->has(other));
  EXPECT_TRUE(fs::is_empty(dir_ / "cache"));
  // A truncated transfer too.
  std::vector<uint8_t> cut(bundle_.bytes.begin(), bundle_.bytes.end() - 1);
  EXPECT_FALSE(cache->put(sha256Of(cut), cut).isOk());
  EXPECT_TRUE(fs::is_empty(dir_ / "cache"));
}

TEST_F(BundleCacheTest, DamagedEntryIsDroppedAndFetchedAgain) {
  {
    auto cache = openCache();
    ASSERT_TRUE(cache->put(bundle_.sha256, bundle_.bytes).isOk());
  }
  const fs::path texture = dir_ / "cache" / toHex(bundle_.sha256) / "files/shot/textures/checker.png";
  std::string bytes = readFile(texture);
  bytes[bytes.size() / 2] ^= 1;  // same size, other contents: only the hash can tell
  writeFile(texture, bytes);

  auto cache = openCache();
  EXPECT_TRUE(cache->has(bundle_.sha256));
  Result<fs::path> scene = cache->scenePath(bundle_.sha256);
  ASSERT_FALSE(scene.ok());
  EXPECT_EQ(scene.status().code(), StatusCode::kCorrupt);
  expectOneLine(scene.status().message(), "scene bundle " + shortHex(bundle_.sha256) + "..: the cached copy is damaged",
                "removed, fetch it again");
  EXPECT_FALSE(cache->has(bundle_.sha256));
  EXPECT_TRUE(fs::is_empty(dir_ / "cache"));
  // Fetched again (put), it is whole.
  ASSERT_TRUE(cache->put(bundle_.sha256, bundle_.bytes).isOk());
  Result<fs::path> again = cache->scenePath(bundle_.sha256);
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(readFile(texture), readFile(dir_ / "src/shot/textures/checker.png"));
}

TEST_F(BundleCacheTest, OtherDamageIsFoundToo) {
  auto damage = [&](const std::function<void(const fs::path&)>& how, const std::string& reason) {
    {
      auto cache = openCache();
      ASSERT_TRUE(cache->put(bundle_.sha256, bundle_.bytes).isOk());
    }
    how(dir_ / "cache" / toHex(bundle_.sha256));
    auto cache = openCache();
    const Status s = cache->verify(bundle_.sha256);
    ASSERT_FALSE(s.isOk()) << reason;
    EXPECT_NE(s.message().find(reason), std::string::npos) << s.message();
    EXPECT_FALSE(cache->has(bundle_.sha256));
  };
  damage([](const fs::path& e) { fs::remove(e / "files/shot/quad data.bin"); }, "'shot/quad data.bin' is missing");
  damage([](const fs::path& e) { writeFile(e / "files/assets/wood.png", "short"); }, "5 bytes, the manifest says");
  damage([](const fs::path& e) { writeFile(e / "manifest", "something else\n"); }, "manifest: bad header");
  damage(
      [&](const fs::path& e) {
        fs::remove(e / "files/assets/wood.png");
        fs::create_symlink(dir_ / "src/assets/wood.png", e / "files/assets/wood.png");
      },
      "'assets/wood.png' is missing or not a regular file");
}

TEST_F(BundleCacheTest, ConcurrentPutsOfOneBundleLeaveOneEntry) {
  auto cache = openCache();
  std::vector<std::thread> threads;
  std::vector<Status> results(4);
  for (size_t i = 0; i < results.size(); ++i)
    threads.emplace_back([&, i] { results[i] = cache->put(bundle_.sha256, bundle_.bytes); });
  for (auto& t : threads) t.join();
  for (const Status& s : results) EXPECT_TRUE(s.isOk()) << s.message();
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "cache")) {
    ++entries;
    EXPECT_EQ(e.path().filename().string(), toHex(bundle_.sha256));
  }
  EXPECT_EQ(entries, 1u);
  EXPECT_TRUE(cache->scenePath(bundle_.sha256).ok());
}

TEST_F(BundleCacheTest, ScratchFoldersOfDeadProcessesAreRemovedAtOpen) {
  // A pid that surely is gone: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);
  const std::string hex = toHex(bundle_.sha256);
  const fs::path dead = dir_ / "cache" / (".tmp-" + hex + "-" + std::to_string(child) + "-1");
  const fs::path deadTrash = dir_ / "cache" / (".trash-" + hex + "-" + std::to_string(child) + "-2");
  const fs::path alive = dir_ / "cache" / (".tmp-" + hex + "-" + std::to_string(::getpid()) + "-7");
  writeFile(dead / "files/scene.gltf", "half");
  writeFile(deadTrash / "manifest", "half");
  writeFile(alive / "files/scene.gltf", "in progress");
  auto cache = openCache();
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_FALSE(fs::exists(deadTrash));
  EXPECT_TRUE(fs::exists(alive));  // a put of a live process is left alone
}

}  // namespace
}  // namespace slabfarm::worker
