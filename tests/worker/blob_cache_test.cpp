// The blob cache (docs/bundles.md, "The worker's cache"): a scene's folder made of its blobs and
// loadable; the bound — least recently used blobs evicted first, never a pinned scene's, a scene
// larger than the bound kept while pinned; a wrong hash refused at put with one line; a damaged
// blob found at the first use, removed, and asked for again; and the scene fetch asking only for
// what the cache lacks; one fetch lock per scene among workers sharing the folder.
#include "blob_cache.h"

#include <gtest/gtest.h>

#include <thread>

#include "scene_fetch.h"
#include "slabfarm/scene.h"
#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using testing_support::expectOneLine;
using testing_support::readFile;
using testing_support::writeFile;

std::span<const uint8_t> span(const std::string& s) { return {reinterpret_cast<const uint8_t*>(s.data()), s.size()}; }

// A one-file "scene" whose blob is `bytes`: the manifest and its hash.
struct OneFile {
  BundleManifest manifest;
  Sha256 hash{};
  std::string bytes;
};
OneFile oneFile(const std::string& name, const std::string& bytes) {
  OneFile f;
  f.bytes = bytes;
  f.manifest.files.push_back({name, bytes.size(), sha256Of(span(bytes))});
  f.hash = sha256Of(encodeManifest(f.manifest));
  return f;
}

class BlobCacheTest : public testing_support::TempDirTest {
 protected:
  std::unique_ptr<BlobCache> openCache(uint64_t maxBytes = kDefaultBlobCacheBytes) {
    Result<std::unique_ptr<BlobCache>> c = BlobCache::open(dir_ / "cache", maxBytes);
    EXPECT_TRUE(c.ok()) << c.status().message();
    return c.ok() ? std::move(c).value() : nullptr;
  }
  static void put(BlobCache& cache, const OneFile& f) {
    ASSERT_TRUE(cache.put(f.manifest.files[0].sha256, span(f.bytes)).isOk());
  }
};

TEST_F(BlobCacheTest, AScenesFolderIsMadeOfItsBlobsAndLoads) {
  const fs::path scene = testing_support::writeTwoQuadGltf(dir_ / "src");
  Result<SceneManifest> made = makeSceneManifest(scene);
  ASSERT_TRUE(made.ok()) << made.status().message();
  auto cache = openCache();
  const SceneManifest& m = made.value();
  for (size_t i = 0; i < m.manifest.files.size(); ++i)
    ASSERT_TRUE(cache->put(m.manifest.files[i].sha256, span(readFile(m.paths[i]))).isOk());
  Result<ScenePin> pin = cache->acquire(m.sha256, m.manifest);
  ASSERT_TRUE(pin.ok()) << pin.status().message();
  EXPECT_EQ(pin.value().scenePath(), dir_ / "cache/scenes" / toHex(m.sha256) / "shot/scene.gltf");
  EXPECT_EQ(readFile(dir_ / "cache/scenes" / toHex(m.sha256) / "assets/wood.png"), readFile(dir_ / "src/assets/wood.png"));
  Result<Scene> loaded = loadScene(pin.value().scenePath());
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  EXPECT_TRUE(loaded.value().warnings.empty());
  EXPECT_EQ(loaded.value().textures.size(), 2u);
}

TEST_F(BlobCacheTest, AWrongHashIsRefusedInOneLineAndNothingIsWritten) {
  auto cache = openCache();
  const OneFile f = oneFile("a.obj", "the real bytes");
  const Status s = cache->put(f.manifest.files[0].sha256, span(std::string("other bytes")));
  EXPECT_EQ(s.code(), StatusCode::kCorrupt);
  expectOneLine(s.message(), "blob " + shortHex(f.manifest.files[0].sha256), "the bytes received hash to");
  EXPECT_FALSE(cache->has(f.manifest.files[0].sha256));
  EXPECT_EQ(cache->bytes(), 0u);
}

TEST_F(BlobCacheTest, TheBoundEvictsTheLeastRecentlyUsedButNeverAPinnedScene) {
  auto cache = openCache(2500);  // room for two of the 1000-byte blobs
  const OneFile a = oneFile("a.obj", std::string(1000, 'a')), b = oneFile("b.obj", std::string(1000, 'b')),
                c = oneFile("c.obj", std::string(1000, 'c'));
  auto blob = [](const OneFile& f) { return f.manifest.files[0].sha256; };
  put(*cache, a);
  {
    Result<ScenePin> pa = cache->acquire(a.hash, a.manifest);
    ASSERT_TRUE(pa.ok()) << pa.status().message();
  }
  std::this_thread::sleep_for(20ms);  // distinct mtimes: a used before b
  put(*cache, b);
  ASSERT_TRUE(cache->acquire(b.hash, b.manifest).ok());
  std::this_thread::sleep_for(20ms);
  put(*cache, c);
  {
    Result<ScenePin> pc = cache->acquire(c.hash, c.manifest);
    ASSERT_TRUE(pc.ok());
    ASSERT_TRUE(cache->trim().isOk());
  }
  // 3000 bytes over a bound of 2500: a, the least recently used, went.
  EXPECT_FALSE(cache->has(blob(a)));
  EXPECT_TRUE(cache->has(blob(b)));
  EXPECT_TRUE(cache->has(blob(c)));
  EXPECT_LE(cache->bytes(), 2500u);

  // b is used again (pinned, as by a running slab) while a is put back: c goes, not b.
  std::this_thread::sleep_for(20ms);
  Result<ScenePin> pb = cache->acquire(b.hash, b.manifest);
  ASSERT_TRUE(pb.ok());
  put(*cache, a);
  ASSERT_TRUE(cache->trim().isOk());
  EXPECT_TRUE(cache->has(blob(b)));
  EXPECT_TRUE(cache->has(blob(a)));
  EXPECT_FALSE(cache->has(blob(c)));

  // A bound smaller than the pinned scene: it stays while pinned, goes once released.
  auto tiny = openCache(10);
  ASSERT_TRUE(tiny->trim().isOk());
  EXPECT_TRUE(tiny->has(blob(b)));
  EXPECT_EQ(readFile(pb.value().scenePath()), b.bytes);
  pb = Result<ScenePin>(Status::cancelled("released"));
  ASSERT_TRUE(tiny->trim().isOk());
  EXPECT_FALSE(tiny->has(blob(b)));
  EXPECT_EQ(tiny->bytes(), 0u);
}

TEST_F(BlobCacheTest, ADamagedBlobIsFoundAtFirstUseRemovedAndAskedForAgain) {
  const OneFile f = oneFile("a.obj", std::string(5000, 'x'));
  {
    auto cache = openCache();
    put(*cache, f);
  }
  writeFile(dir_ / "cache/blobs" / toHex(f.manifest.files[0].sha256), std::string(5000, 'y'));
  auto cache = openCache();  // a new process: nothing verified yet
  Result<ScenePin> pin = cache->acquire(f.hash, f.manifest);
  ASSERT_FALSE(pin.ok());
  EXPECT_EQ(pin.status().code(), StatusCode::kCorrupt);
  expectOneLine(pin.status().message(), "scene " + shortHex(f.hash), "1 cached blobs were damaged; removed");
  EXPECT_FALSE(cache->has(f.manifest.files[0].sha256));

  // The fetch asks for the manifest and the missing blob only, then the scene is whole again.
  const std::vector<uint8_t> manifestBytes = encodeManifest(f.manifest);
  Result<SceneFetch> fetch = SceneFetch::start(f.hash, manifestBytes.size(), *cache);
  ASSERT_TRUE(fetch.ok()) << fetch.status().message();
  const auto now = std::chrono::steady_clock::now();
  Result<std::vector<BlobRequest>> asks = fetch.value().requests(now, 1s);
  ASSERT_TRUE(asks.ok());
  ASSERT_EQ(asks.value().size(), 1u);
  EXPECT_EQ(asks.value()[0].hash, f.hash);
  // A manifest whose bytes are not its address is refused in one line.
  std::vector<uint8_t> forged = manifestBytes;
  forged.back() ^= 1;
  Result<SceneFetch> other = SceneFetch::start(f.hash, manifestBytes.size(), *cache);
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(other.value().requests(now, 1s).ok());
  Result<bool> bad = other.value().accept(f.hash, 0, forged.size(), forged);
  ASSERT_FALSE(bad.ok());
  expectOneLine(bad.status().message(), "manifest " + shortHex(f.hash), "the bytes received hash to");

  ASSERT_TRUE(fetch.value().accept(f.hash, 0, manifestBytes.size(), manifestBytes).value());
  asks = fetch.value().requests(now, 1s);
  ASSERT_TRUE(asks.ok());
  ASSERT_EQ(asks.value().size(), 1u);
  EXPECT_EQ(asks.value()[0].hash, f.manifest.files[0].sha256);
  ASSERT_TRUE(fetch.value().accept(f.manifest.files[0].sha256, 0, f.bytes.size(), span(f.bytes)).value());
  ASSERT_TRUE(fetch.value().complete());
  for (const FetchedBlob& b : fetch.value().take()) ASSERT_TRUE(cache->put(b.hash, b.bytes).isOk());
  ASSERT_TRUE(cache->acquire(f.hash, f.manifest).ok());

  // Everything cached: a new fetch is complete at once, asking for nothing.
  Result<SceneFetch> cached = SceneFetch::start(f.hash, manifestBytes.size(), *cache);
  ASSERT_TRUE(cached.ok());
  EXPECT_TRUE(cached.value().complete());
}

// Workers sharing the folder: one holds a scene's fetch lock at a time; another gets it once
// the holder lets go (or dies: flock).
TEST_F(BlobCacheTest, OneWorkerOfASharedFolderFetchesAScene) {
  auto first = openCache(), second = openCache();
  const OneFile f = oneFile("a.obj", "bytes");
  std::optional<FetchLock> held = first->tryFetchLock(f.hash);
  ASSERT_TRUE(held);
  EXPECT_FALSE(second->tryFetchLock(f.hash)) << "the other worker waits";
  EXPECT_TRUE(second->tryFetchLock(oneFile("b.obj", "other").hash)) << "another scene is free";
  held.reset();
  EXPECT_TRUE(second->tryFetchLock(f.hash));
}

}  // namespace
}  // namespace slabfarm::worker
