// AtomicFile: writes an output file under a temporary name in the target's folder and renames
// it over the target on commit(). Destroyed without a successful commit it removes the
// temporary, so a failed or interrupted write never leaves a truncated file under the real
// name (docs/farm.md: outputs appear complete or not at all). The temporary is created new
// (O_EXCL, never through a link) and the rename replaces whatever has the target's name, a
// symlink included, instead of following it. A target inside an OutputFolder is created and
// renamed relative to the folder's descriptor (docs/output-roots.md).
//
// Writes are buffered; the first failure (disk full, permission, I/O error) is sticky: later
// writes do nothing and commit() returns a one-line error naming the target and the reason.
// patch*() rewrites bytes already written (length fields known only later).
// Owns its file descriptor; move-only; one thread at a time.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "slabfarm/output_folder.h"
#include "slabfarm/status.h"

namespace slabfarm {

class AtomicFile {
 public:
  static Result<std::unique_ptr<AtomicFile>> create(const OutputTarget& target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t size);
  void zeros(size_t count);
  // Big-endian integers.
  void u8(uint8_t v) { write(&v, 1); }
  void u16(uint16_t v);
  void u32(uint32_t v);
  void u64(uint64_t v);

  uint64_t tell() const { return flushed_ + buffer_.size(); }
  void patch(uint64_t offset, const void* data, size_t size);
  void patchU16(uint64_t offset, uint16_t v);
  void patchU32(uint64_t offset, uint32_t v);
  void patchU64(uint64_t offset, uint64_t v);

  bool failed() const { return !error_.isOk(); }
  // Records an error of the caller's (e.g. invalid input found mid-write): commit then fails.
  void fail(Status error);
  // Flushes, syncs and renames onto the target. REQUIRES: called at most once.
  Status commit();

  const std::filesystem::path& target() const { return target_; }  // for messages

 private:
  AtomicFile(std::filesystem::path target, int dirFd, std::string tempName, std::string targetName, int fd);
  void flush();
  void writeAll(const uint8_t* data, size_t size);
  void failErrno(const char* what);

  std::filesystem::path target_;
  int dirFd_;  // AT_FDCWD, or a duplicate of the OutputFolder's descriptor (owned)
  std::string tempName_, targetName_;  // relative to dirFd_
  int fd_ = -1;
  uint64_t flushed_ = 0;
  uint64_t writebackStarted_ = 0;  // bytes already handed to sync_file_range
  std::vector<uint8_t> buffer_;
  Status error_;
  bool committed_ = false;
};

}  // namespace slabfarm
