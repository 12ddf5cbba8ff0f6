// SceneFetch: what a worker fetches for a slab whose bundle is a manifest (docs/bundles.md):
// the manifest itself (unless the cache has it), then each blob it lists that the cache lacks,
// one blob at a time, each with BundleFetch's credit-based chunk flow (at most `window` chunk
// requests outstanding, silent ones asked again). The manifest is checked here (its hash, then
// decodeManifest) because what to fetch next depends on it; the blobs' bytes are kept for the
// task thread, whose BlobCache::put checks each hash before anything is written.
//
// No sockets and no protobuf: the loop turns requests into blob_request messages and hands each
// blob_chunk to accept(). Ownership: owns the manifest and the blobs received; borrows the
// cache (has/read only). Thread contract: one thread at a time (the worker's loop).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "blob_cache.h"
#include "bundle_fetch.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

struct BlobRequest {
  Sha256 hash{};
  ChunkRequest chunk;
};

struct FetchedBlob {
  Sha256 hash{};
  std::vector<uint8_t> bytes;
};

class SceneFetch {
 public:
  using Clock = std::chrono::steady_clock;

  // The fetch of the manifest `manifestHash` of `manifestSize` bytes and its blobs `cache`
  // lacks; complete() at once when the cache holds them all. Errors: a manifest size over the
  // limit, a cached manifest that does not decode.
  static Result<SceneFetch> start(const Sha256& manifestHash, uint64_t manifestSize, BlobCache& cache,
                                  const BundleFetchOptions& options = {});

  // The chunk requests to send now (BundleFetch::requests for the blob being fetched).
  Result<std::vector<BlobRequest>> requests(Clock::time_point now, std::chrono::milliseconds timeout);
  // A blob_chunk arrived. false: not one asked for (ignored). Errors: a chunk that contradicts
  // the request, a manifest whose bytes do not hash to its address or do not decode (one line:
  // "manifest ab12cd34..: the bytes received hash to ..").
  Result<bool> accept(const Sha256& hash, uint64_t offset, uint64_t totalSize, std::span<const uint8_t> bytes);

  bool complete() const { return manifest_.has_value() && !current_ && next_ >= wanted_.size(); }
  const Sha256& manifestHash() const { return manifestHash_; }
  // REQUIRES: complete().
  const BundleManifest& manifest() const { return *manifest_; }
  // The blobs fetched (the manifest's own first when it was fetched). REQUIRES: complete(); once.
  std::vector<FetchedBlob> take() { return std::move(fetched_); }
  uint64_t bytesFetched() const { return bytesFetched_; }

 private:
  SceneFetch(const Sha256& manifestHash, BlobCache& cache, const BundleFetchOptions& options)
      : manifestHash_(manifestHash), cache_(&cache), options_(options) {}
  Status useManifest(std::vector<uint8_t> bytes);  // decoded; the blobs to fetch listed
  Status startNext();                              // the next wanted blob's BundleFetch

  Sha256 manifestHash_;
  BlobCache* cache_;
  BundleFetchOptions options_;
  std::optional<BundleManifest> manifest_;
  std::vector<ManifestFile> wanted_;  // the blobs to fetch, in manifest order, each once
  size_t next_ = 0;                   // the next of wanted_ to start
  std::optional<BundleFetch> current_;
  Sha256 currentHash_{};
  std::vector<FetchedBlob> fetched_;
  uint64_t bytesFetched_ = 0;
};

}  // namespace slabfarm::worker
