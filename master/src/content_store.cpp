// ContentStore (see content_store.h).
#include "content_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include "slab_result_file.h"
#include "slabfarm/file_write.h"

namespace slabfarm::master {
namespace fs = std::filesystem;

namespace {

// Appends to `file` (created when missing); with `sync`, fsyncs it after the write.
Status appendToFile(const fs::path& file, const void* data, size_t size, bool sync) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) return Status::ioError(file.string() + ": cannot open: " + std::strerror(errno));
  if (Status s = writeAll(fd, data, size, file); !s.isOk()) {
    ::close(fd);
    return s;
  }
  if (sync && ::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    return Status::ioError(file.string() + ": sync failed: " + std::strerror(e));
  }
  if (::close(fd) != 0) return Status::ioError(file.string() + ": write failed: " + std::strerror(errno));
  return Status::ok();
}

}  // namespace

Result<ContentStore> ContentStore::open(const fs::path& dir, uint64_t maxFileBytes, std::string suffix,
                                        std::string what) {
  ContentStore s;
  s.dir_ = dir;
  s.maxBytes_ = maxFileBytes;
  s.suffix_ = std::move(suffix);
  s.what_ = std::move(what);
  std::error_code ec;
  fs::create_directories(s.dir_, ec);
  if (ec) return Status::ioError(s.dir_.string() + ": " + ec.message());
  return s;
}

fs::path ContentStore::path(const Sha256& hash) const { return dir_ / (toHex(hash) + suffix_); }

bool ContentStore::has(const Sha256& hash) const {
  std::error_code ec;
  return fs::is_regular_file(path(hash), ec);
}

Result<uint64_t> ContentStore::size(const Sha256& hash) const {
  std::error_code ec;
  const uint64_t n = fs::file_size(path(hash), ec);
  if (ec) return Status::ioError(label(hash) + ": " + ec.message());
  return n;
}

Result<bool> ContentStore::putChunk(const Sha256& hash, uint64_t offset, uint64_t total, const void* data,
                                    size_t size) {
  const std::string name = label(hash);
  if (has(hash)) return true;  // stored before: content-addressed, nothing to do
  if (total > maxBytes_)
    return Status::invalidArgument(name + ": " + std::to_string(total) + " bytes, above the limit of " +
                                   std::to_string(maxBytes_));
  if (offset > total || size > total - offset) return Status::invalidArgument(name + ": chunk past the end");
  const fs::path part = dir_ / (toHex(hash) + suffix_ + ".part");
  std::error_code ec;
  // A new upload (offset 0) replaces whatever an interrupted one left.
  if (offset == 0) fs::remove(part, ec);
  const uint64_t have = fs::exists(part, ec) ? fs::file_size(part, ec) : 0;
  if (offset != have)
    return Status::invalidArgument(name + ": chunk at " + std::to_string(offset) + ", expected " + std::to_string(have));
  const bool last = offset + size == total;
  if (Status s = appendToFile(part, data, size, last); !s.isOk()) return s;
  if (!last) return false;
  Result<Sha256> got = sha256OfFile(part);
  if (!got.ok()) return got.status();
  if (got.value() != hash) {
    fs::remove(part, ec);
    return Status::corrupt(name + ": the uploaded bytes hash to " + shortHex(got.value()) + "..");
  }
  fs::rename(part, path(hash), ec);
  if (ec) return Status::ioError(path(hash).string() + ": " + ec.message());
  if (Status s = syncFolder(dir_); !s.isOk()) return s;
  return true;
}

Result<std::vector<uint8_t>> ContentStore::readChunk(const Sha256& hash, uint64_t offset, uint32_t length) const {
  Result<uint64_t> n = size(hash);
  if (!n.ok()) return n.status();
  if (offset > n.value()) return Status::invalidArgument(label(hash) + ": chunk past the end");
  std::vector<uint8_t> out(size_t(std::min<uint64_t>(length, n.value() - offset)));
  std::ifstream in(path(hash), std::ios::binary);
  in.seekg(std::streamoff(offset));
  in.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size()));
  if (!in && !out.empty()) return Status::ioError(path(hash).string() + ": read failed");
  return out;
}

Result<std::vector<uint8_t>> ContentStore::readAll(const Sha256& hash, uint64_t maxBytes) const {
  Result<uint64_t> n = size(hash);
  if (!n.ok()) return n.status();
  if (n.value() > maxBytes)
    return Status::corrupt(label(hash) + ": " + std::to_string(n.value()) + " bytes, more than " +
                           std::to_string(maxBytes));
  return readChunk(hash, 0, uint32_t(n.value()));
}

}  // namespace slabfarm::master
