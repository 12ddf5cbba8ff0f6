// AtomicFile: temporary file + rename (see atomic_file.h).
#include "slabfarm/atomic_file.h"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace slabfarm {
namespace {
constexpr size_t kBufferBytes = 4 << 20;
constexpr uint64_t kWritebackBytes = 32 << 20;  // how often write-back is started early

// A new file ".NAME.tmp-XXXXXX" in dirFd's `folder` (a prefix of the name, empty inside an
// OutputFolder): O_EXCL and O_NOFOLLOW, so an existing file or a link is never opened. The
// name keeps mkstemp's shape, which the master's restart looks for (journal_replay.h).
int createTemporary(int dirFd, const std::string& folder, const std::string& name, std::string& tempName) {
  static constexpr char kLetters[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
  for (int attempt = 0; attempt < 100; ++attempt) {
    uint64_t bits = 0;
    if (::getrandom(&bits, sizeof bits, 0) != ssize_t(sizeof bits)) bits = uint64_t(::getpid()) * 7919u + uint64_t(attempt);
    std::string suffix(6, 'a');
    for (char& c : suffix) {
      c = kLetters[bits % (sizeof kLetters - 1)];
      bits /= sizeof kLetters - 1;
    }
    tempName = folder + "." + name + ".tmp-" + suffix;
    const int fd = ::openat(dirFd, tempName.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
    if (fd >= 0 || errno != EEXIST) return fd;
  }
  return -1;
}

}  // namespace

Result<std::unique_ptr<AtomicFile>> AtomicFile::create(const OutputTarget& target) {
  const std::filesystem::path& path = target.path();
  int dirFd = AT_FDCWD;
  std::string folder, targetName = path.string();
  if (target.folder()) {
    dirFd = ::fcntl(target.folder()->fd(), F_DUPFD_CLOEXEC, 0);
    if (dirFd < 0) return Status::ioError(path.string() + ": cannot create: " + std::strerror(errno));
    targetName = path.filename().string();
  } else {
    folder = path.parent_path().empty() ? std::string("./") : (path.parent_path() / "").string();
  }
  std::string tempName;
  const int fd = createTemporary(dirFd, folder, path.filename().string(), tempName);
  if (fd < 0) {
    const int error = errno;
    if (dirFd != AT_FDCWD) ::close(dirFd);
    return Status::ioError(path.string() + ": cannot create: " + std::strerror(error));
  }
  // Outputs are for other users and tools too (the umask aside).
  ::fchmod(fd, 0644);
  return std::unique_ptr<AtomicFile>(new AtomicFile(path, dirFd, std::move(tempName), std::move(targetName), fd));
}

AtomicFile::AtomicFile(std::filesystem::path target, int dirFd, std::string tempName, std::string targetName, int fd)
    : target_(std::move(target)), dirFd_(dirFd), tempName_(std::move(tempName)), targetName_(std::move(targetName)), fd_(fd) {
  buffer_.reserve(kBufferBytes);
}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_) ::unlinkat(dirFd_, tempName_.c_str(), 0);
  if (dirFd_ != AT_FDCWD) ::close(dirFd_);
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
  if (error_.isOk() && ::renameat(dirFd_, tempName_.c_str(), dirFd_, targetName_.c_str()) != 0)
    failErrno("cannot rename the temporary file into place");
  committed_ = error_.isOk();
  return error_;
}

}  // namespace slabfarm
