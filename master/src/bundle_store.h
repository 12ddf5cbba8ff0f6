// BundleStore: the master's content-addressed scene bundles in its spool folder — uploaded by
// clients chunk by chunk (BundleChunk), verified by SHA-256, then served to workers in chunks
// on request (BundleChunkRequest: the worker asks for the next chunk when it has room, which is
// the credit-based flow of docs/farm.md).
// Files: <spool>/bundles/<hex sha256>.bundle (complete, verified) and .part (being uploaded).
// Ownership: owns nothing but paths. Thread contract: one thread (the master's loop).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

using BundleHash = Sha256;

class BundleStore {
 public:
  static Result<BundleStore> open(const std::filesystem::path& spool, uint64_t maxBundleBytes);

  bool has(const BundleHash& hash) const;
  std::filesystem::path path(const BundleHash& hash) const;  // of a complete bundle
  Result<uint64_t> size(const BundleHash& hash) const;
  // Appends an uploaded chunk; chunks arrive in order (offset = bytes so far, else refused).
  // When offset + data = total, the hash is checked and the bundle becomes complete.
  Status putChunk(const BundleHash& hash, uint64_t offset, uint64_t total, const void* data, size_t size);
  // Up to `length` bytes from `offset` of a complete bundle.
  Result<std::vector<uint8_t>> readChunk(const BundleHash& hash, uint64_t offset, uint32_t length) const;

 private:
  std::filesystem::path dir_;
  uint64_t maxBytes_ = 0;
};

}  // namespace slabfarm::master
