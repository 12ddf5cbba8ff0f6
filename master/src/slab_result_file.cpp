// SlabResultFile (see slab_result_file.h).
#include "slab_result_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "slabfarm/atomic_file.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;
constexpr char kMagic[8] = {'S', 'F', 'S', 'L', 'A', 'B', '1', '\n'};

void putU32(std::string& out, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(char((v >> s) & 0xff));
}
void putU64(std::string& out, uint64_t v) {
  for (int s = 56; s >= 0; s -= 8) out.push_back(char((v >> s) & 0xff));
}

// A bounds-checked reader of the layout.
struct Cursor {
  const std::string& bytes;
  size_t at = 0;
  bool ok = true;
  uint64_t take(int n) {
    if (bytes.size() - at < size_t(n)) {
      ok = false;
      return 0;
    }
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v = (v << 8) | uint8_t(bytes[at++]);
    return v;
  }
  const char* span(uint64_t n) {
    if (bytes.size() - at < n) {
      ok = false;
      return nullptr;
    }
    const char* p = bytes.data() + at;
    at += size_t(n);
    return p;
  }
};

}  // namespace

Status syncFolder(const fs::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Status::ioError(folder.string() + ": cannot open the folder to sync it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) return Status::ioError(folder.string() + ": sync of the folder failed: " + std::strerror(err));
  return Status::ok();
}

Result<SlabResultFileInfo> writeSlabResultFile(const fs::path& path, const v1::SlabResultHeader& header,
                                               const std::vector<zmq::message_t>& payload) {
  std::string bytes(kMagic, sizeof kMagic);
  std::string h;
  if (!header.SerializeToString(&h)) return Status::ioError(path.string() + ": cannot serialise the result header");
  putU32(bytes, uint32_t(h.size()));
  bytes += h;
  putU32(bytes, uint32_t(payload.size()));
  SlabResultFileInfo info;
  for (const zmq::message_t& f : payload) {
    putU64(bytes, f.size());
    info.frameOffsets.push_back(bytes.size());
    bytes.append(static_cast<const char*>(f.data()), f.size());
  }
  std::error_code ec;
  fs::create_directories(path.parent_path(), ec);
  if (ec) return Status::ioError(path.parent_path().string() + ": cannot create the folder: " + ec.message());
  Result<std::unique_ptr<AtomicFile>> file = AtomicFile::create(path);
  if (!file.ok()) return file.status();
  file.value()->write(bytes.data(), bytes.size());
  if (Status st = file.value()->commit(); !st.isOk()) return st;
  if (Status st = syncFolder(path.parent_path()); !st.isOk()) return st;
  info.size = bytes.size();
  info.sha256 = sha256Of(std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  return info;
}

Result<StoredSlabResult> readSlabResultFile(const fs::path& path, const SlabResultFileInfo& expected) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::ioError(path.string() + ": cannot open the kept slab result");
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  if (in.bad()) return Status::ioError(path.string() + ": cannot read the kept slab result");
  if (bytes.size() != expected.size)
    return Status::corrupt(path.string() + ": " + std::to_string(bytes.size()) + " bytes, the journal says " +
                           std::to_string(expected.size));
  if (sha256Of(std::span(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size())) != expected.sha256)
    return Status::corrupt(path.string() + ": SHA-256 differs from the journal's");
  Cursor c{bytes};
  const char* magic = c.span(sizeof kMagic);
  if (!magic || std::memcmp(magic, kMagic, sizeof kMagic) != 0) return Status::corrupt(path.string() + ": not a slab result file");
  StoredSlabResult out;
  const uint64_t hs = c.take(4);
  const char* h = c.span(hs);
  if (!c.ok || !out.header.ParseFromArray(h, int(hs))) return Status::corrupt(path.string() + ": bad result header");
  const uint64_t frames = c.take(4);
  for (uint64_t i = 0; c.ok && i < frames; ++i) {
    const uint64_t n = c.take(8);
    out.frameOffsets.push_back(c.at);
    const char* p = c.span(n);
    if (c.ok) out.payload.emplace_back(p, size_t(n));
  }
  if (!c.ok || c.at != bytes.size()) return Status::corrupt(path.string() + ": truncated or trailing bytes");
  return out;
}

}  // namespace slabfarm::master
