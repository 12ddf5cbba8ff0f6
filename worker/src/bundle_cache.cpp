// The worker's scene bundle cache (bundle_cache.h).
#include "bundle_cache.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "scratch_name.h"
#include "slabfarm/relative_name.h"

namespace slabfarm::worker {

namespace fs = std::filesystem;

namespace {

constexpr const char* kManifestHeader = "slabfarm scene bundle 1";

std::string label(const Sha256& hash) { return "scene bundle " + shortHex(hash) + ".."; }

struct ManifestEntry {
  std::string name;
  uint64_t size = 0;
};

Result<std::vector<ManifestEntry>> readManifest(const fs::path& file, uint32_t maxEntries) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Status::corrupt("no manifest");
  std::string line;
  if (!std::getline(in, line) || line != kManifestHeader) return Status::corrupt("manifest: bad header");
  std::vector<ManifestEntry> entries;
  while (std::getline(in, line)) {
    const size_t space = line.find(' ');
    if (space == std::string::npos || space == 0 || line.find_first_not_of("0123456789") != space || space > 19)
      return Status::corrupt("manifest line " + std::to_string(entries.size() + 2) + ": malformed");
    ManifestEntry e{line.substr(space + 1), std::stoull(line.substr(0, space))};
    if (Status s = checkRelativeName(e.name); !s.isOk())
      return Status::corrupt("manifest line " + std::to_string(entries.size() + 2) + ": " + s.message());
    entries.push_back(std::move(e));
    if (entries.size() > maxEntries) return Status::corrupt("manifest: too many entries");
  }
  if (entries.empty()) return Status::corrupt("manifest: no entries");
  return entries;
}

}  // namespace

Result<std::unique_ptr<BundleCache>> BundleCache::open(const fs::path& root, const BundleLimits& limits) {
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) return Status::ioError(root.string() + ": cannot create the bundle cache: " + ec.message());
  if (!fs::is_directory(root, ec)) return Status::ioError(root.string() + ": the bundle cache is not a folder");
  // Scratch folders of a process that died mid-put or mid-removal: nobody will finish them.
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(".tmp-", 0) != 0 && name.rfind(".trash-", 0) != 0) continue;
    const long pid = scratchNamePid(name);
    if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) {
      std::error_code ignored;
      fs::remove_all(it->path(), ignored);
    }
  }
  return std::unique_ptr<BundleCache>(new BundleCache(root, limits));
}

fs::path BundleCache::entryDir(const Sha256& hash) const { return root_ / toHex(hash); }

fs::path BundleCache::scratchDir(const char* prefix, const Sha256& hash) {
  uint64_t n;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    n = ++tempCounter_;
  }
  return root_ / (std::string(prefix) + toHex(hash) + "-" + std::to_string(::getpid()) + "-" + std::to_string(n));
}

bool BundleCache::has(const Sha256& hash) const {
  std::error_code ec;
  return fs::is_regular_file(entryDir(hash) / "manifest", ec);
}

Status BundleCache::put(const Sha256& hash, std::span<const uint8_t> bytes) {
  if (has(hash)) return Status::ok();
  const fs::path temp = scratchDir(".tmp-", hash);
  std::error_code ec;
  auto fail = [&](const Status& s) {
    std::error_code ignored;
    fs::remove_all(temp, ignored);
    // The archive's own errors say "scene bundle: ..."; here the bundle has a name.
    const std::string prefix = "scene bundle: ";
    if (s.code() == StatusCode::kCorrupt && s.message().rfind(prefix, 0) == 0)
      return Status::corrupt(label(hash) + ": " + s.message().substr(prefix.size()));
    return s.withContext(label(hash));
  };
  // unpackSceneBundle checks the hash and every name before it writes anything.
  Result<fs::path> scene = unpackSceneBundle(bytes, hash, temp / "files", limits_);
  if (!scene.ok()) return fail(scene.status());
  Result<std::vector<BundleEntry>> index = readBundleIndex(bytes, limits_);
  if (!index.ok()) return fail(index.status());
  {
    std::ofstream manifest(temp / "manifest", std::ios::binary);
    manifest << kManifestHeader << '\n';
    for (const BundleEntry& e : index.value()) manifest << e.size << ' ' << e.name << '\n';
    manifest.flush();
    if (!manifest) return fail(Status::ioError((temp / "manifest").string() + ": write failed"));
  }
  if (std::rename(temp.c_str(), entryDir(hash).c_str()) != 0) {
    const int e = errno;
    if (e == EEXIST || e == ENOTEMPTY) {  // put by another thread or process meanwhile
      fail(Status::ok());
      return Status::ok();
    }
    return fail(Status::ioError(entryDir(hash).string() + ": cannot rename into place: " + std::strerror(e)));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  verified_.insert(hash);  // just written from bytes of this hash
  return Status::ok();
}

Result<std::string> BundleCache::check(const Sha256& hash) const {
  const fs::path dir = entryDir(hash);
  Result<std::vector<ManifestEntry>> manifest = readManifest(dir / "manifest", limits_.maxEntries);
  if (!manifest.ok()) return manifest.status();
  const std::vector<ManifestEntry>& entries = manifest.value();
  // The archive these files came from, rebuilt piece by piece into the hash.
  Sha256Stream stream;
  stream.update(bundleHeaderBytes(uint32_t(entries.size())));
  std::vector<char> buffer(1 << 20);
  for (const ManifestEntry& e : entries) {
    stream.update(bundleEntryHeaderBytes(e.name, e.size));
    const fs::path file = dir / "files" / e.name;
    struct stat st{};
    if (::lstat(file.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
      return Status::corrupt(quotedName(e.name) + " is missing or not a regular file");
    if (uint64_t(st.st_size) != e.size)
      return Status::corrupt(quotedName(e.name) + ": " + std::to_string(st.st_size) + " bytes, the manifest says " +
                             std::to_string(e.size));
    std::ifstream in(file, std::ios::binary);
    uint64_t read = 0;
    while (in) {
      in.read(buffer.data(), std::streamsize(buffer.size()));
      stream.update(buffer.data(), size_t(in.gcount()));
      read += uint64_t(in.gcount());
    }
    if (read != e.size) return Status::corrupt(quotedName(e.name) + ": read " + std::to_string(read) + " bytes");
  }
  const Sha256 actual = stream.finish();
  if (actual != hash) return Status::corrupt("its files hash to " + shortHex(actual) + "..");
  return entries.front().name;
}

Status BundleCache::verify(const Sha256& hash) {
  if (!has(hash)) return Status::ioError(label(hash) + ": not in the cache " + root_.string());
  Result<std::string> checked = check(hash);
  if (checked.ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    verified_.insert(hash);
    return Status::ok();
  }
  const Status removed = remove(hash);
  return Status::corrupt(label(hash) + ": the cached copy is damaged (" + checked.status().message() + "); " +
                         (removed.isOk() ? "removed, fetch it again" : "could not remove it: " + removed.message()));
}

Result<fs::path> BundleCache::scenePath(const Sha256& hash) {
  bool known;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    known = verified_.count(hash) != 0;
  }
  if (!known || !has(hash))
    if (Status s = verify(hash); !s.isOk()) return s;
  Result<std::vector<ManifestEntry>> manifest = readManifest(entryDir(hash) / "manifest", limits_.maxEntries);
  if (!manifest.ok()) return manifest.status().withContext(label(hash));
  return entryDir(hash) / "files" / manifest.value().front().name;
}

Status BundleCache::remove(const Sha256& hash) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    verified_.erase(hash);
  }
  // Renamed away first, so the entry disappears at once and a new put can take its name.
  const fs::path trash = scratchDir(".trash-", hash);
  if (std::rename(entryDir(hash).c_str(), trash.c_str()) != 0) {
    if (errno == ENOENT) return Status::ok();
    return Status::ioError(entryDir(hash).string() + ": cannot remove: " + std::strerror(errno));
  }
  std::error_code ec;
  fs::remove_all(trash, ec);
  if (ec) return Status::ioError(trash.string() + ": cannot remove: " + ec.message());
  return Status::ok();
}

}  // namespace slabfarm::worker
