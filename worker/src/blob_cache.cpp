// The worker's bounded blob cache and its scene folders (blob_cache.h).
#include "blob_cache.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <utility>

#include "scratch_name.h"
#include "slabfarm/file_write.h"

namespace slabfarm::worker {

namespace fs = std::filesystem;

namespace {

std::string label(const Sha256& hash) { return "blob " + shortHex(hash) + ".."; }

// An open file locked with flock (LOCK_SH, LOCK_EX, with LOCK_NB to try): the fd, or -1.
int lockFile(const fs::path& file, int how) {
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  while (::flock(fd, how) != 0) {
    if (errno == EINTR) continue;
    ::close(fd);
    return -1;
  }
  return fd;
}

// The exclusive cache lock for a scope.
class CacheLock {
 public:
  explicit CacheLock(const fs::path& file) : fd_(lockFile(file, LOCK_EX)) {}
  ~CacheLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  CacheLock(const CacheLock&) = delete;
  CacheLock& operator=(const CacheLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  int fd_;
};

struct BlobOnDisk {
  fs::path path;
  uint64_t size = 0;
  struct timespec used {};
  nlink_t links = 0;
};

std::vector<BlobOnDisk> listBlobs(const fs::path& dir) {
  std::vector<BlobOnDisk> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename().string().rfind(".tmp-", 0) == 0) continue;
    struct stat st{};
    if (::lstat(it->path().c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;
    out.push_back({it->path(), uint64_t(st.st_size), st.st_mtim, st.st_nlink});
  }
  return out;
}

}  // namespace

ScenePin::ScenePin(ScenePin&& other) noexcept : fd_(std::exchange(other.fd_, -1)), scene_(std::move(other.scene_)) {}

ScenePin& ScenePin::operator=(ScenePin&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    scene_ = std::move(other.scene_);
  }
  return *this;
}

FetchLock::~FetchLock() {
  if (fd_ >= 0) ::close(fd_);
}

std::optional<FetchLock> BlobCache::tryFetchLock(const Sha256& manifestHash) {
  const int fd = lockFile(dir_ / "scenes" / (toHex(manifestHash) + ".fetch"), LOCK_EX | LOCK_NB);
  if (fd < 0) return std::nullopt;
  return FetchLock(fd);
}

ScenePin::~ScenePin() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

Result<std::unique_ptr<BlobCache>> BlobCache::open(const fs::path& cacheDir, uint64_t maxBytes) {
  std::error_code ec;
  for (const char* sub : {"blobs", "scenes"}) {
    fs::create_directories(cacheDir / sub, ec);
    if (ec) return Status::ioError((cacheDir / sub).string() + ": cannot create the blob cache: " + ec.message());
  }
  // Temporary files of a process that died mid-put: nobody will finish them.
  for (fs::directory_iterator it(cacheDir / "blobs", ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(".tmp-", 0) != 0) continue;
    const long pid = scratchNamePid(name);
    if (pid > 0 && ::kill(pid_t(pid), 0) != 0 && errno == ESRCH) fs::remove(it->path(), ec);
  }
  return std::unique_ptr<BlobCache>(new BlobCache(cacheDir, maxBytes));
}

fs::path BlobCache::blobPath(const Sha256& hash) const { return dir_ / "blobs" / toHex(hash); }

bool BlobCache::has(const Sha256& hash) const {
  std::error_code ec;
  return fs::is_regular_file(blobPath(hash), ec);
}

Status BlobCache::put(const Sha256& hash, std::span<const uint8_t> bytes) {
  if (const Sha256 actual = sha256Of(bytes); actual != hash)
    return Status::corrupt(label(hash) + ": the bytes received hash to " + shortHex(actual) + ".. (damaged or not the blob asked for)");
  if (has(hash)) return Status::ok();
  uint64_t n;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    n = ++tempCounter_;
  }
  const fs::path temp = dir_ / "blobs" / (".tmp-" + toHex(hash) + "-" + std::to_string(::getpid()) + "-" + std::to_string(n));
  if (Status s = writeNewFile(temp, bytes.data(), bytes.size()); !s.isOk()) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    return s.withContext(label(hash));
  }
  if (std::rename(temp.c_str(), blobPath(hash).c_str()) != 0) {
    const int e = errno;
    std::error_code ignored;
    fs::remove(temp, ignored);
    return Status::ioError(blobPath(hash).string() + ": cannot rename into place: " + std::strerror(e));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  verified_.insert(hash);  // just written from bytes of this hash
  return Status::ok();
}

bool BlobCache::verified(const Sha256& hash) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (verified_.count(hash) != 0) return true;
  }
  Result<Sha256> actual = sha256OfFile(blobPath(hash));
  if (actual.ok() && actual.value() == hash) {
    std::lock_guard<std::mutex> lock(mutex_);
    verified_.insert(hash);
    return true;
  }
  std::error_code ignored;
  fs::remove(blobPath(hash), ignored);
  return false;
}

Result<std::vector<uint8_t>> BlobCache::read(const Sha256& hash, uint64_t maxBytes) {
  std::error_code ec;
  const uint64_t size = fs::file_size(blobPath(hash), ec);
  if (ec) return Status::ioError(label(hash) + ": not in the cache");
  if (size > maxBytes) return Status::corrupt(label(hash) + ": " + std::to_string(size) + " bytes, more than " + std::to_string(maxBytes));
  std::vector<uint8_t> bytes(size);
  std::ifstream in(blobPath(hash), std::ios::binary);
  in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size));
  if (uint64_t(in.gcount()) != size) return Status::ioError(label(hash) + ": read failed");
  if (sha256Of(bytes) != hash) {
    fs::remove(blobPath(hash), ec);
    return Status::corrupt(label(hash) + ": the cached copy is damaged; removed, fetch it again");
  }
  return bytes;
}

// Each file of the manifest linked from its blob, unless the folder already has that very blob
// (same inode) under its name; folders made as needed.
Status BlobCache::link(const fs::path& folder, const BundleManifest& manifest) {
  std::error_code ec;
  for (const ManifestFile& f : manifest.files) {
    const fs::path target = folder / f.name;
    struct stat blob{}, there{};
    if (::stat(blobPath(f.sha256).c_str(), &blob) != 0) return Status::ioError(label(f.sha256) + ": not in the cache");
    if (::lstat(target.c_str(), &there) == 0 && there.st_ino == blob.st_ino && there.st_dev == blob.st_dev) continue;
    fs::create_directories(target.parent_path(), ec);
    if (ec) return Status::ioError(target.parent_path().string() + ": cannot create: " + ec.message());
    fs::remove(target, ec);
    if (::link(blobPath(f.sha256).c_str(), target.c_str()) != 0)
      return Status::ioError(target.string() + ": cannot link: " + std::strerror(errno));
  }
  return Status::ok();
}

Result<ScenePin> BlobCache::acquire(const Sha256& manifestHash, const BundleManifest& manifest) {
  const fs::path folder = dir_ / "scenes" / toHex(manifestHash);
  // Shared: other slabs may render from the folder too; trim() only takes it when nobody does.
  const int pin = lockFile(dir_ / "scenes" / (toHex(manifestHash) + ".lock"), LOCK_SH);
  if (pin < 0) return Status::ioError(folder.string() + ".lock: cannot lock: " + std::strerror(errno));
  ScenePin held(pin, folder / manifest.files.front().name);
  const CacheLock lock(dir_ / "blobs.lock");
  if (!lock.held()) return Status::ioError((dir_ / "blobs.lock").string() + ": cannot lock: " + std::strerror(errno));
  size_t missing = 0, damaged = 0;
  for (const ManifestFile& f : manifest.files) {
    if (!has(f.sha256)) ++missing;
    else if (!verified(f.sha256)) ++damaged;
  }
  if (damaged > 0)
    return Status::corrupt("scene " + shortHex(manifestHash) + "..: " + std::to_string(damaged) +
                           " cached blobs were damaged; removed, fetch them again");
  if (missing > 0)
    return Status::ioError("scene " + shortHex(manifestHash) + "..: " + std::to_string(missing) + " blobs not in the cache");
  if (Status s = link(folder, manifest); !s.isOk()) return s;
  // Used now: the least recently used blobs go first.
  for (const ManifestFile& f : manifest.files) ::utimensat(AT_FDCWD, blobPath(f.sha256).c_str(), nullptr, 0);
  return held;
}

uint64_t BlobCache::bytes() const {
  uint64_t total = 0;
  for (const BlobOnDisk& b : listBlobs(dir_ / "blobs")) total += b.size;
  return total;
}

Status BlobCache::trim() {
  const CacheLock lock(dir_ / "blobs.lock");
  if (!lock.held()) return Status::ioError((dir_ / "blobs.lock").string() + ": cannot lock: " + std::strerror(errno));
  uint64_t total = bytes();
  if (total <= maxBytes_) return Status::ok();
  // Scene folders nobody renders from: only links, made again when used.
  std::error_code ec;
  for (fs::directory_iterator it(dir_ / "scenes", ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_directory() || it->path().extension() == ".lock") continue;
    const int fd = lockFile(it->path().string() + ".lock", LOCK_EX | LOCK_NB);
    if (fd < 0) continue;  // a slab holds it
    std::error_code ignored;
    fs::remove_all(it->path(), ignored);
    ::close(fd);
  }
  std::vector<BlobOnDisk> blobs = listBlobs(dir_ / "blobs");
  std::sort(blobs.begin(), blobs.end(), [](const BlobOnDisk& a, const BlobOnDisk& b) {
    return std::pair(a.used.tv_sec, a.used.tv_nsec) < std::pair(b.used.tv_sec, b.used.tv_nsec);
  });
  for (const BlobOnDisk& b : blobs) {
    if (total <= maxBytes_) break;
    if (b.links > 1) continue;  // linked into a scene folder a slab holds
    if (!fs::remove(b.path, ec) || ec) continue;
    total -= b.size;
    if (const std::optional<Sha256> hash = sha256FromHex(b.path.filename().string())) {
      std::lock_guard<std::mutex> guard(mutex_);
      verified_.erase(*hash);
    }
  }
  return Status::ok();
}

}  // namespace slabfarm::worker
