// BlobCache: the worker's bounded cache of blobs — scene files and bundle manifests by their
// SHA-256 (docs/bundles.md) — and the scene folders made of them, so a file is fetched once per
// worker, however many scenes and jobs use it, within a size limit.
//
// Layout below the cache folder (the worker's --cache, shared with BundleCache's archives):
//   blobs/<hex>             a blob, whole; written as blobs/.tmp-<hex>-<pid>-<n> and renamed
//   scenes/<manifest hex>/  a bundle's files under their names: hard links to blobs/<hex>
//   scenes/<manifest hex>.lock  held shared (flock) by every slab rendering from that folder
//   blobs.lock              held exclusively while a scene folder is made or the cache trimmed
//   scenes/<manifest hex>.fetch  held exclusively (FetchLock) by the one worker of the folder
//                           fetching that scene's missing blobs; the others wait, then find them
// Bound: the bytes in blobs/ (maxBytes, default kDefaultBlobCacheBytes, `worker --cache-size`).
// trim() evicts least recently used blobs (a blob's mtime is set when a slab uses it) until the
// cache is within its bound, never one a running slab uses: it first removes the scene folders
// no slab holds (they are links, made again on use), then only blobs with no other link. A
// scene larger than the bound is kept while it is used, the cache over its bound meanwhile.
// Verification: put() hashes the bytes before writing; a blob already on disk is re-hashed the
// first time this process uses it, and removed when it does not match (then fetched anew).
//
// Ownership: the cache owns its folders' contents; a ScenePin owns its lock (released when it
// is destroyed). Thread contract: any thread; several processes may share the folder (the
// locks above, entries appear by rename). put, acquire and trim read or write whole files: keep
// them off a thread that must stay responsive (heartbeats).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <span>
#include <utility>
#include <vector>

#include "slabfarm/bundle_manifest.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

inline constexpr uint64_t kDefaultBlobCacheBytes = uint64_t(20) << 30;  // 20 GiB

// A scene folder held for a slab: trim() leaves it and its blobs alone while this lives.
class ScenePin {
 public:
  ScenePin(ScenePin&& other) noexcept;
  ScenePin& operator=(ScenePin&& other) noexcept;
  ScenePin(const ScenePin&) = delete;
  ~ScenePin();
  const std::filesystem::path& scenePath() const { return scene_; }  // the manifest's first file

 private:
  friend class BlobCache;
  ScenePin(int lockFd, std::filesystem::path scene) : fd_(lockFd), scene_(std::move(scene)) {}
  int fd_ = -1;
  std::filesystem::path scene_;
};

// The right to fetch a scene's missing blobs into the cache, held until they are put (or the
// fetch is abandoned): released when destroyed, or when its process dies.
class FetchLock {
 public:
  explicit FetchLock(int fd) : fd_(fd) {}
  FetchLock(FetchLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  FetchLock& operator=(FetchLock&& other) noexcept {
    std::swap(fd_, other.fd_);  // other's destructor releases what this held
    return *this;
  }
  FetchLock(const FetchLock&) = delete;
  ~FetchLock();

 private:
  int fd_;
};

class BlobCache {
 public:
  // Creates the folders when missing; removes temporary files of puts whose process is gone.
  static Result<std::unique_ptr<BlobCache>> open(const std::filesystem::path& cacheDir,
                                                 uint64_t maxBytes = kDefaultBlobCacheBytes);

  // Whether the blob is on disk (not verified).
  bool has(const Sha256& hash) const;
  // Checks `bytes` against `hash` (one line naming both when they differ: kCorrupt) and stores
  // them. A blob already present is kept and this succeeds.
  Status put(const Sha256& hash, std::span<const uint8_t> bytes);
  // A blob's bytes, verified, when at most `maxBytes` (a manifest read back). kIoError when
  // absent; kCorrupt (and removed) when it does not match its hash.
  Result<std::vector<uint8_t>> read(const Sha256& hash, uint64_t maxBytes);
  // The manifest's scene folder, pinned: every blob present and verified, linked under its
  // name, marked used now. kIoError when a blob is missing, kCorrupt when one was damaged (and
  // removed): either way fetch the missing ones and acquire again.
  Result<ScenePin> acquire(const Sha256& manifestHash, const BundleManifest& manifest);
  // The fetch lock of the manifest's scene, or nullopt when another worker sharing the folder
  // holds it (it is fetching the same blobs: wait, then look at the cache again).
  std::optional<FetchLock> tryFetchLock(const Sha256& manifestHash);
  // Evicts as described above until the blobs' bytes are within the bound.
  Status trim();

  uint64_t maxBytes() const { return maxBytes_; }
  uint64_t bytes() const;  // the blobs' bytes on disk now

 private:
  BlobCache(std::filesystem::path dir, uint64_t maxBytes) : dir_(std::move(dir)), maxBytes_(maxBytes) {}
  std::filesystem::path blobPath(const Sha256& hash) const;
  // Re-hashes an unverified blob; removes it when it does not match (false).
  bool verified(const Sha256& hash);
  Status link(const std::filesystem::path& folder, const BundleManifest& manifest);

  std::filesystem::path dir_;
  uint64_t maxBytes_;
  mutable std::mutex mutex_;  // guards verified_ and tempCounter_
  std::set<Sha256> verified_;
  uint64_t tempCounter_ = 0;
};

}  // namespace slabfarm::worker
