// fileBytesSource (slabfarm/encoded_bytes_source.h).
#include "slabfarm/encoded_bytes_source.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace slabfarm {
namespace {

class FileBytesSource final : public EncodedBytesSource {
 public:
  explicit FileBytesSource(std::filesystem::path path) : path_(std::move(path)) {}

  Status read(uint64_t offset, uint8_t* out, size_t size) const override {
    const int fd = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return Status::ioError(path_.string() + ": cannot open: " + std::strerror(errno));
    size_t done = 0;
    while (done < size) {
      const ssize_t n = ::pread(fd, out + done, size - done, off_t(offset + done));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = n < 0 ? std::strerror(errno) : "the file ends early";
        ::close(fd);
        return Status::ioError(path_.string() + ": cannot read " + std::to_string(size) + " bytes at " +
                               std::to_string(offset) + ": " + why);
      }
      done += size_t(n);
    }
    ::close(fd);
    return Status::ok();
  }

 private:
  std::filesystem::path path_;
};

}  // namespace

std::shared_ptr<const EncodedBytesSource> fileBytesSource(std::filesystem::path path) {
  return std::make_shared<FileBytesSource>(std::move(path));
}

}  // namespace slabfarm
