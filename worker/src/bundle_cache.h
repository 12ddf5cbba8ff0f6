// BundleCache: the worker's folder of unpacked scene bundles, keyed by their SHA-256, so a scene
// is fetched once per worker, not once per slab or job (docs/worker.md).
//
// Layout below the root:
//   <hex sha256>/manifest        "slabfarm scene bundle 1" then one line "<size> <name>" per
//                                entry, in archive order (the first is the scene)
//   <hex sha256>/files/<names>   the entries
//   .tmp-<hex>-<pid>-<n>/        a put in progress; renamed onto <hex> when complete, so an
//                                entry is there whole or not at all
// An entry is verified (its files re-hashed as the archive they came from) the first time this
// process asks for its scene path; one that does not match is removed, and has() says false
// again so that the caller fetches it anew.
//
// Ownership: the cache owns its folder's contents. Thread contract: every method may be called
// from any thread, also by several processes sharing the folder (entries appear by rename);
// put and verification read or write whole bundles, so keep them off a thread that must stay
// responsive (heartbeats).
#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <span>
#include <string>

#include "slabfarm/scene_bundle.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

class BundleCache {
 public:
  // Creates the folder when missing and removes temporary folders of puts whose process is
  // gone (a crash mid-put).
  static Result<std::unique_ptr<BundleCache>> open(const std::filesystem::path& root, const BundleLimits& limits = {});

  // Whether an entry for `hash` is present (not verified).
  bool has(const Sha256& hash) const;
  // Checks bytes against `hash` and unpacks them into a new entry. An entry already present
  // (another thread or process put it first) is kept and this succeeds.
  Status put(const Sha256& hash, std::span<const uint8_t> bytes);
  // The scene file of the entry, after verifying it once per process. Errors: not present
  // (kIoError), corrupt (kCorrupt: the entry is removed; fetch the bundle again).
  Result<std::filesystem::path> scenePath(const Sha256& hash);
  // Re-hashes the entry now (scenePath does it once); a mismatch removes it (kCorrupt).
  Status verify(const Sha256& hash);
  // Removes the entry (no error when absent).
  Status remove(const Sha256& hash);

  const std::filesystem::path& root() const { return root_; }

 private:
  BundleCache(std::filesystem::path root, BundleLimits limits) : root_(std::move(root)), limits_(limits) {}
  std::filesystem::path entryDir(const Sha256& hash) const;
  // A fresh name below the root for a put or a removal in progress (".tmp-", ".trash-").
  std::filesystem::path scratchDir(const char* prefix, const Sha256& hash);
  // Re-hashes the entry; the scene's entry name, or why it does not match (entry left alone).
  Result<std::string> check(const Sha256& hash) const;

  std::filesystem::path root_;
  BundleLimits limits_;
  mutable std::mutex mutex_;  // guards verified_ and the temp folder counter
  std::set<Sha256> verified_;
  uint64_t tempCounter_ = 0;
};

}  // namespace slabfarm::worker
