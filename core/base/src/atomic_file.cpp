// AtomicFile: temporary file + rename (see atomic_file.h).
#include "slabfarm/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace slabfarm {
namespace {
constexpr size_t kBufferBytes = 4 << 20;
constexpr uint64_t kWritebackBytes = 32 << 20;  // how often write-back is started early
}

Result<std::unique_ptr<AtomicFile>> AtomicFile::create(const std::filesystem::path& target) {
  std::filesystem::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  std::string pattern = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  int fd = ::mkstemp(pattern.data());
  if (fd < 0)
    return Status::ioError(target.string() + ": cannot create: " + std::strerror(errno));
  // mkstemp makes 0600 files; outputs are for other users and tools too.
  ::fchmod(fd, 0644);
  return std::unique_ptr<AtomicFile>(new AtomicFile(target, pattern, fd));
}

AtomicFile::AtomicFile(std::filesystem::path target, std::filesystem::path temp, int fd)
    : target_(std::move(target)), temp_(std::move(temp)), fd_(fd) {
  buffer_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlink(temp_.c_str());
}

void AtomicFile::failErrno(const char* what) {
  if (error_.isOk())
    error_ = Status::ioError(target_.string() + ": " + what + ": " + std::strerror(errno));
}

void AtomicFile::fail(Status error) {
  if (error_.isOk()) error_ = std::move(error);
}

void AtomicFile::writeAll(const uint8_t* data, size_t size) {
  size_t done = 0;
  while (error_.isOk() && done < size) {
    ssize_t n = ::write(fd_, data + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = ENOSPC;
      failErrno("write failed");
      break;
    }
    done += size_t(n);
  }
  flushed_ += size;
#ifdef __linux__
  // Start write-back of what is out so far, so commit's fsync waits for the tail only.
  // Only a hint: errors surface in fsync.
  if (error_.isOk() && flushed_ - writebackStarted_ >= kWritebackBytes) {
    ::sync_file_range(fd_, off_t(writebackStarted_), off_t(flushed_ - writebackStarted_),
                      SYNC_FILE_RANGE_WRITE);
    writebackStarted_ = flushed_;
  }
#endif
}

void AtomicFile::flush() {
  writeAll(buffer_.data(), buffer_.size());
  buffer_.clear();
}

void AtomicFile::write(const void* data, size_t size) {
  if (failed()) return;
  const uint8_t* p = static_cast<const uint8_t*>(data);
  if (size >= kBufferBytes) {  // big blocks (encoded channels) skip the copy into the buffer
    flush();
    writeAll(p, size);
    return;
  }
  while (size > 0) {
    size_t room = kBufferBytes - buffer_.size();
    size_t take = size < room ? size : room;
    buffer_.insert(buffer_.end(), p, p + take);
    p += take;
    size -= take;
    if (buffer_.size() == kBufferBytes) flush();
  }
}

void AtomicFile::zeros(size_t count) {
  static const uint8_t kZeros[256] = {};
  while (count > 0) {
    size_t n = count < sizeof kZeros ? count : sizeof kZeros;
    write(kZeros, n);
    count -= n;
  }
}

void AtomicFile::u16(uint16_t v) {
  uint8_t b[2] = {uint8_t(v >> 8), uint8_t(v)};
  write(b, 2);
}
void AtomicFile::u32(uint32_t v) {
  uint8_t b[4] = {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
  write(b, 4);
}
void AtomicFile::u64(uint64_t v) {
  u32(uint32_t(v >> 32));
  u32(uint32_t(v));
}

void AtomicFile::patch(uint64_t offset, const void* data, size_t size) {
  if (failed()) return;
  const uint8_t* p = static_cast<const uint8_t*>(data);
  // Bytes still in the buffer are patched there; older ones on disk.
  while (size > 0 && offset < flushed_) {
    ssize_t n = ::pwrite(fd_, p, std::min<uint64_t>(size, flushed_ - offset), off_t(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return failErrno("write failed");
    p += n;
    offset += uint64_t(n);
    size -= size_t(n);
  }
  if (size > 0) std::memcpy(buffer_.data() + (offset - flushed_), p, size);
}

void AtomicFile::patchU16(uint64_t offset, uint16_t v) {
  uint8_t b[2] = {uint8_t(v >> 8), uint8_t(v)};
  patch(offset, b, 2);
}
void AtomicFile::patchU32(uint64_t offset, uint32_t v) {
  uint8_t b[4] = {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
  patch(offset, b, 4);
}
void AtomicFile::patchU64(uint64_t offset, uint64_t v) {
  patchU32(offset, uint32_t(v >> 32));
  patchU32(offset + 4, uint32_t(v));
}

Status AtomicFile::commit() {
  flush();
  if (error_.isOk() && ::fsync(fd_) != 0) failErrno("sync failed");
  if (::close(fd_) != 0) failErrno("close failed");
  fd_ = -1;
  if (error_.isOk() && ::rename(temp_.c_str(), target_.c_str()) != 0)
    failErrno("cannot rename the temporary file into place");
  committed_ = error_.isOk();
  return error_;
}

}  // namespace slabfarm
