// writeAll and writeNewFile (file_write.h).
#include "slabfarm/file_write.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace slabfarm {

Status writeAll(int fd, const void* data, size_t size, const std::filesystem::path& file) {
  const auto* at = static_cast<const uint8_t*>(data);
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, at + done, std::min<size_t>(size - done, size_t(1) << 30));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return Status::ioError(file.string() + ": write failed: " + std::strerror(errno));
    done += size_t(n);
  }
  return Status::ok();
}

Status writeNewFile(const std::filesystem::path& file, const void* data, size_t size) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return Status::ioError(file.string() + ": cannot create: " + std::strerror(errno));
  Status written = writeAll(fd, data, size, file);
  if (::close(fd) != 0 && written.isOk()) return Status::ioError(file.string() + ": write failed: " + std::strerror(errno));
  return written;
}

}  // namespace slabfarm
