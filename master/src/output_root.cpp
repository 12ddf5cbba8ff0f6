// OutputRoots (see output_root.h).
#include "output_root.h"

#include <fcntl.h>
#include <linux/openat2.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "slabfarm/render_settings.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

constexpr int kFolderFlags = O_RDONLY | O_DIRECTORY | O_CLOEXEC;

// openat2 beneath `dirFd`; -1 with errno (ENOSYS where the kernel or seccomp lacks it).
int openBeneath(int dirFd, const fs::path& relative) {
  open_how how{};
  how.flags = kFolderFlags;
  how.resolve = RESOLVE_BENEATH | RESOLVE_NO_MAGICLINKS;
  return int(::syscall(SYS_openat2, dirFd, relative.c_str(), &how, sizeof how));
}

// Why opening a folder component failed, in words.
std::string whyNot(int error, bool walk) {
  switch (error) {
    case EXDEV: return "leads out of the output root (a symlink or '..')";
    case ELOOP: return walk ? "is a symlink (refused: openat2 is not available, so no symlink is followed)"
                            : "is a symlink that cannot be followed beneath the root";
    case ENOENT: return "does not exist";
    case ENOTDIR: return "is not a folder";
    default: return std::strerror(error);
  }
}

// Opens `relative` (no "..", no leading '/') beneath `root`, or says which component failed.
Result<int> openFolder(const OutputFolder& root, const fs::path& relative, BeneathOpen how, const std::string& pattern) {
  auto refuse = [&](const fs::path& upTo, int error, bool walk) {
    return Status::invalidArgument("output '" + pattern + "': folder " + (root.path() / upTo).string() + " " +
                                   whyNot(error, walk));
  };
  if (relative.empty()) {
    const int fd = ::fcntl(root.fd(), F_DUPFD_CLOEXEC, 0);
    if (fd < 0) return refuse(relative, errno, false);
    return fd;
  }
  if (how == BeneathOpen::kOpenat2) {
    const int fd = openBeneath(root.fd(), relative);
    if (fd >= 0) return fd;
    if (errno != ENOSYS) {
      // Which component: the first prefix that does not open (a cost paid on refusals only).
      const int whole = errno;
      fs::path upTo;
      for (const fs::path& part : relative) {
        upTo /= part;
        const int at = openBeneath(root.fd(), upTo);
        if (at < 0) return refuse(upTo, errno, false);
        ::close(at);
      }
      return refuse(relative, whole, false);
    }
  }
  // The walk: every component opened with O_NOFOLLOW relative to the one before.
  int fd = ::fcntl(root.fd(), F_DUPFD_CLOEXEC, 0);
  if (fd < 0) return refuse(fs::path(), errno, true);
  fs::path upTo;
  for (const fs::path& part : relative) {
    upTo /= part;
    const int next = ::openat(fd, part.c_str(), kFolderFlags | O_NOFOLLOW);
    int error = errno;
    // O_DIRECTORY | O_NOFOLLOW on a symlink says ENOTDIR: name it as the symlink it is.
    struct stat st {};
    if (next < 0 && error == ENOTDIR && ::fstatat(fd, part.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISLNK(st.st_mode))
      error = ELOOP;
    ::close(fd);
    if (next < 0) return refuse(upTo, error, true);
    fd = next;
  }
  return fd;
}

// `path` starts with every component of `prefix`: the rest, else nothing.
std::optional<fs::path> below(const fs::path& path, const fs::path& prefix) {
  auto p = path.begin();
  for (auto q = prefix.begin(); q != prefix.end(); ++q, ++p) {
    if (q->empty()) continue;  // a trailing separator
    if (p == path.end() || *p != *q) return std::nullopt;
  }
  fs::path rest;
  for (; p != path.end(); ++p)
    if (!p->empty() && *p != ".") rest /= *p;
  return rest;
}

}  // namespace

Result<OutputRoots> OutputRoots::open(const std::vector<fs::path>& folders, BeneathOpen how) {
  if (folders.empty()) return Status::invalidArgument("master: no output root");
  OutputRoots roots;
  roots.how_ = how;
  for (const fs::path& folder : folders) {
    std::error_code ec;
    const fs::path given = fs::absolute(folder, ec).lexically_normal();
    if (ec) return Status::invalidArgument("--output-root " + folder.string() + ": " + ec.message());
    fs::create_directories(given, ec);
    if (ec) return Status::ioError("--output-root " + folder.string() + ": cannot create: " + ec.message());
    const fs::path real = fs::canonical(given, ec);
    if (ec) return Status::ioError("--output-root " + folder.string() + ": " + ec.message());
    const int fd = ::open(real.c_str(), kFolderFlags);
    if (fd < 0) return Status::ioError("--output-root " + folder.string() + ": cannot open: " + std::strerror(errno));
    roots.roots_.push_back(Root{given, real, OutputFolder(fd, real)});
  }
  return roots;
}

std::vector<fs::path> OutputRoots::paths() const {
  std::vector<fs::path> out;
  for (const Root& r : roots_) out.push_back(r.real);
  return out;
}

Result<ResolvedOutput> OutputRoots::resolve(const std::string& pattern, int32_t first, int32_t last) const {
  auto refuse = [&](const std::string& why) { return Status::invalidArgument("output '" + pattern + "': " + why); };
  if (pattern.empty()) return Status::invalidArgument("output: empty (give a file name under an output root)");
  const fs::path path(pattern);
  for (const fs::path& part : path)
    if (part == "..") return refuse("'..' is not allowed (outputs stay under the master's output roots)");
  const std::string file = path.filename().string();
  if (file.empty() || file == ".") return refuse("names a folder, not a file");

  const Root* root = &roots_.front();
  fs::path relative;
  if (path.is_absolute()) {
    root = nullptr;
    for (const Root& r : roots_) {
      std::optional<fs::path> rest = below(path.parent_path(), r.given);
      if (!rest) rest = below(path.parent_path(), r.real);
      if (rest) {
        root = &r;
        relative = *rest;
        break;
      }
    }
    if (!root) {
      std::string list;
      for (const Root& r : roots_) list += (list.empty() ? "" : ", ") + r.real.string();
      return refuse("not under an output root of the master (" + list + ")");
    }
  } else {
    relative = below(path.parent_path(), fs::path()).value_or(fs::path());
  }
  Result<int> fd = openFolder(root->folder, relative, how_, pattern);
  if (!fd.ok()) return fd.status();
  ResolvedOutput out;
  out.folder = std::make_unique<OutputFolder>(fd.value(), root->real / relative);
  out.filePattern = file;
  // A frame's file is written by a rename that replaces a symlink rather than follow it; one
  // that is already there is refused anyway, so that no job seems to write through it.
  for (int64_t f = first; f <= last; ++f) {
    const std::string name = frameOutputPath(file, int32_t(f), last > first);
    struct stat st {};
    if (::fstatat(out.folder->fd(), name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
      if (errno == ENOENT) continue;
      return refuse("file " + (out.folder->path() / name).string() + ": " + std::strerror(errno));
    }
    if (S_ISLNK(st.st_mode)) return refuse("file " + (out.folder->path() / name).string() + " is a symlink");
    if (!S_ISREG(st.st_mode)) return refuse("file " + (out.folder->path() / name).string() + " is not a regular file");
  }
  return out;
}

}  // namespace slabfarm::master
