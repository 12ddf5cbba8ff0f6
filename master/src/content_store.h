// ContentStore: a folder of the master's spool holding files by their SHA-256 (docs/bundles.md)
// — two of them: <spool>/bundles/<hex>.bundle, whole scene-bundle archives (uploaded by older
// clients, or rebuilt from a manifest for older workers), and <spool>/blobs/<hex>, the files of
// bundles and their manifests. A file arrives in chunks in offset order (putChunk) into
// <hex><suffix>.part, is checked against its hash when complete, fsynced and renamed into
// place (then the folder is fsynced), so a stored file survives a master crash and is never
// half there; it is served in chunks on request (readChunk: the worker asks for the next chunk
// when it has room, the credit-based flow of docs/protocol.md).
// Ownership: owns nothing but paths. Thread contract: putChunk from one thread at a time (the
// master's off-loop lane, off_loop_lane.h, which also runs every upload in arrival order); the
// const members from any thread, concurrently with it — a file appears only complete, by
// rename, and is never changed after, so a reader sees it whole or not at all (has() false).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm::master {

class ContentStore {
 public:
  // `dir` is created when missing; `what` names its files in errors ("bundle", "blob").
  static Result<ContentStore> open(const std::filesystem::path& dir, uint64_t maxFileBytes, std::string suffix,
                                   std::string what);

  bool has(const Sha256& hash) const;
  std::filesystem::path path(const Sha256& hash) const;  // of a complete file
  Result<uint64_t> size(const Sha256& hash) const;
  // Appends an uploaded chunk; chunks arrive in order (offset = bytes so far, else refused; 0
  // starts over). When offset + size = total, the hash is checked and the file becomes complete
  // (true). A file already complete takes nothing and is complete.
  Result<bool> putChunk(const Sha256& hash, uint64_t offset, uint64_t total, const void* data, size_t size);
  // Up to `length` bytes from `offset` of a complete file.
  Result<std::vector<uint8_t>> readChunk(const Sha256& hash, uint64_t offset, uint32_t length) const;
  // The whole file, when it is at most `maxBytes` (checked before reading).
  Result<std::vector<uint8_t>> readAll(const Sha256& hash, uint64_t maxBytes) const;

 private:
  std::string label(const Sha256& hash) const { return what_ + " " + shortHex(hash) + ".."; }
  std::filesystem::path dir_;
  uint64_t maxBytes_ = 0;
  std::string suffix_, what_;
};

}  // namespace slabfarm::master
