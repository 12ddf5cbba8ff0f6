// Fetching a manifest's blobs (scene_fetch.h).
#include "scene_fetch.h"

#include <set>

#include "slabfarm/machine_memory.h"
#include "worker_limits.h"

namespace slabfarm::worker {

Result<SceneFetch> SceneFetch::start(const Sha256& manifestHash, uint64_t manifestSize, BlobCache& cache,
                                     const BundleFetchOptions& options) {
  SceneFetch f(manifestHash, cache, options);
  const std::string where = "manifest " + shortHex(manifestHash) + "..";
  if (manifestSize > maxManifestBytes())
    return Status::invalidArgument(where + ": " + std::to_string(manifestSize) + " bytes, more than the cap of " +
                                   std::to_string(maxManifestBytes()));
  if (cache.has(manifestHash)) {
    Result<std::vector<uint8_t>> bytes = cache.read(manifestHash, maxManifestBytes());
    if (bytes.ok()) {
      if (Status s = f.useManifest(std::move(bytes).value()); !s.isOk()) return s;
      return f;
    }
    // A damaged copy was removed: fetched below.
  }
  BundleLimits limits;
  limits.maxBytes = maxManifestBytes();
  Result<BundleFetch> fetch = BundleFetch::start(manifestHash, manifestSize, limits, options);
  if (!fetch.ok()) return fetch.status();
  f.current_.emplace(std::move(fetch).value());
  f.currentHash_ = manifestHash;
  return f;
}

Status SceneFetch::useManifest(std::vector<uint8_t> bytes) {
  Result<BundleManifest> manifest = decodeManifest(bytes);
  if (!manifest.ok()) return manifest.status().withContext("manifest " + shortHex(manifestHash_) + "..");
  std::set<Sha256> listed;
  for (const ManifestFile& file : manifest.value().files)
    if (listed.insert(file.sha256).second && !cache_->has(file.sha256)) wanted_.push_back(file);
  manifest_ = std::move(manifest).value();
  return startNext();
}

Status SceneFetch::startNext() {
  current_.reset();
  // Empty files need no request: their bytes are known.
  while (next_ < wanted_.size() && wanted_[next_].size == 0) fetched_.push_back({wanted_[next_++].sha256, {}});
  if (next_ >= wanted_.size()) return Status::ok();
  const ManifestFile& file = wanted_[next_++];
  static const BundleLimits kLimits = fetchLimits(machineMemoryBytes());  // held whole while it arrives
  Result<BundleFetch> fetch = BundleFetch::start(file.sha256, file.size, kLimits, options_);
  if (!fetch.ok()) return fetch.status();
  current_.emplace(std::move(fetch).value());
  currentHash_ = file.sha256;
  return Status::ok();
}

Result<std::vector<BlobRequest>> SceneFetch::requests(Clock::time_point now, std::chrono::milliseconds timeout) {
  std::vector<BlobRequest> out;
  if (!current_) return out;
  Result<std::vector<ChunkRequest>> chunks = current_->requests(now, timeout);
  if (!chunks.ok()) return chunks.status();
  for (const ChunkRequest& c : chunks.value()) out.push_back({currentHash_, c});
  return out;
}

Result<bool> SceneFetch::accept(const Sha256& hash, uint64_t offset, uint64_t totalSize, std::span<const uint8_t> bytes) {
  if (!current_ || hash != currentHash_) return false;
  Result<bool> accepted = current_->accept(offset, totalSize, bytes);
  if (!accepted.ok() || !accepted.value()) return accepted;
  bytesFetched_ += bytes.size();
  if (!current_->complete()) return true;
  std::vector<uint8_t> whole = current_->take();
  if (!manifest_) {
    // The manifest: checked here, since what comes next depends on it.
    if (const Sha256 actual = sha256Of(whole); actual != manifestHash_)
      return Status::corrupt("manifest " + shortHex(manifestHash_) + "..: the bytes received hash to " +
                             shortHex(actual) + "..");
    fetched_.push_back({manifestHash_, whole});
    if (Status s = useManifest(std::move(whole)); !s.isOk()) return s;
    return true;
  }
  fetched_.push_back({currentHash_, std::move(whole)});
  if (Status s = startNext(); !s.isOk()) return s;
  return true;
}

}  // namespace slabfarm::worker
