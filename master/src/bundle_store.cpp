// BundleStore (see bundle_store.h).
#include "bundle_store.h"

#include <cstdio>
#include <fstream>
#include <system_error>

namespace slabfarm::master {
namespace fs = std::filesystem;

Result<BundleStore> BundleStore::open(const fs::path& spool, uint64_t maxBundleBytes) {
  BundleStore s;
  s.dir_ = spool / "bundles";
  s.maxBytes_ = maxBundleBytes;
  std::error_code ec;
  fs::create_directories(s.dir_, ec);
  if (ec) return Status::ioError(s.dir_.string() + ": " + ec.message());
  return s;
}

fs::path BundleStore::path(const BundleHash& hash) const { return dir_ / (toHex(hash) + ".bundle"); }

bool BundleStore::has(const BundleHash& hash) const {
  std::error_code ec;
  return fs::is_regular_file(path(hash), ec);
}

Result<uint64_t> BundleStore::size(const BundleHash& hash) const {
  std::error_code ec;
  const uint64_t n = fs::file_size(path(hash), ec);
  if (ec) return Status::ioError("bundle " + toHex(hash).substr(0, 12) + ": " + ec.message());
  return n;
}

Status BundleStore::putChunk(const BundleHash& hash, uint64_t offset, uint64_t total, const void* data, size_t size) {
  const std::string name = "bundle " + toHex(hash).substr(0, 12);
  if (has(hash)) return Status::ok();  // uploaded before: content-addressed, nothing to do
  if (total > maxBytes_) return Status::invalidArgument(name + ": " + std::to_string(total) + " bytes, above the limit");
  if (offset + size > total) return Status::invalidArgument(name + ": chunk past the bundle's end");
  const fs::path part = dir_ / (toHex(hash) + ".part");
  std::error_code ec;
  // A new upload (offset 0) replaces whatever an interrupted one left.
  if (offset == 0) fs::remove(part, ec);
  const uint64_t have = fs::exists(part, ec) ? fs::file_size(part, ec) : 0;
  if (offset != have)
    return Status::invalidArgument(name + ": chunk at " + std::to_string(offset) + ", expected " + std::to_string(have));
  {
    std::ofstream out(part, std::ios::binary | std::ios::app);
    out.write(static_cast<const char*>(data), std::streamsize(size));
    if (!out) return Status::ioError(part.string() + ": write failed");
  }
  if (offset + size < total) return Status::ok();
  Result<BundleHash> got = sha256OfFile(part);
  if (!got.ok()) return got.status();
  if (got.value() != hash) {
    fs::remove(part, ec);
    return Status::corrupt(name + ": the uploaded bytes hash to " + toHex(got.value()).substr(0, 12));
  }
  fs::rename(part, path(hash), ec);
  if (ec) return Status::ioError(path(hash).string() + ": " + ec.message());
  return Status::ok();
}

Result<std::vector<uint8_t>> BundleStore::readChunk(const BundleHash& hash, uint64_t offset, uint32_t length) const {
  Result<uint64_t> n = size(hash);
  if (!n.ok()) return n.status();
  if (offset > n.value()) return Status::invalidArgument("bundle chunk past the end");
  std::vector<uint8_t> out(size_t(std::min<uint64_t>(length, n.value() - offset)));
  std::ifstream in(path(hash), std::ios::binary);
  in.seekg(std::streamoff(offset));
  in.read(reinterpret_cast<char*>(out.data()), std::streamsize(out.size()));
  if (!in && !out.empty()) return Status::ioError(path(hash).string() + ": read failed");
  return out;
}

}  // namespace slabfarm::master
