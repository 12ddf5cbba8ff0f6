// Reading a staging folder back (staged_files.h).
#include "staged_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "slabfarm/relative_name.h"

namespace slabfarm::worker {

namespace fs = std::filesystem;

namespace {

const char* kindOf(fs::file_type t) {
  switch (t) {
    case fs::file_type::symlink: return "a symbolic link";
    case fs::file_type::block: return "a block device";
    case fs::file_type::character: return "a character device";
    case fs::file_type::fifo: return "a pipe";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

// Opened with O_NOFOLLOW and checked with fstat: a file swapped for a link after the listing
// is refused too.
Status readRegular(const fs::path& file, uint64_t maxBytes, std::vector<uint8_t>& out) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return Status::ioError("cannot open: " + std::string(std::strerror(errno)));
  struct stat st{};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::invalidArgument("not a regular file");
  }
  if (uint64_t(st.st_size) > maxBytes) {
    ::close(fd);
    return Status::invalidArgument(std::to_string(st.st_size) + " bytes, more than the cap of " +
                                   std::to_string(maxBytes));
  }
  out.resize(size_t(st.st_size));
  size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += size_t(n);
  }
  ::close(fd);
  if (done != out.size()) return Status::ioError("short read (the file changed while it was read)");
  return Status::ok();
}

}  // namespace

Result<std::vector<StagedFile>> collectStagedFiles(const fs::path& dir, const std::string& skipName,
                                                   const StagedFileLimits& limits) {
  const std::string where = "staging folder " + dir.string();
  std::vector<StagedFile> files;
  uint64_t total = 0;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::none, ec), end;
  if (ec) return Status::ioError(where + ": cannot list: " + ec.message());
  for (; it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string name = p.lexically_relative(dir).generic_string();
    const fs::file_type type = it->symlink_status(ec).type();
    if (ec) return Status::ioError(where + ": " + quotedName(name) + ": " + ec.message());
    if (type == fs::file_type::directory) continue;  // recursed into; links are never followed
    if (type != fs::file_type::regular)
      return Status::invalidArgument(where + ": " + quotedName(name) + ": " + kindOf(type) +
                                     " (shaders may only write regular files)");
    if (it.depth() == 0 && name == skipName) continue;
    if (Status s = checkRelativeName(name); !s.isOk()) return s.withContext(where);
    if (files.size() >= limits.maxFiles)
      return Status::invalidArgument(where + ": more than " + std::to_string(limits.maxFiles) + " files");
    StagedFile f;
    f.relativeName = name;
    if (Status s = readRegular(p, limits.maxFileBytes, f.bytes); !s.isOk())
      return Status(s).withContext(where + ": " + quotedName(name));
    total += f.bytes.size();
    if (total > limits.maxTotalBytes)
      return Status::invalidArgument(where + ": more than " + std::to_string(limits.maxTotalBytes) +
                                     " bytes of files in all");
    files.push_back(std::move(f));
  }
  if (ec) return Status::ioError(where + ": cannot list: " + ec.message());
  std::sort(files.begin(), files.end(),
            [](const StagedFile& a, const StagedFile& b) { return a.relativeName < b.relativeName; });
  return files;
}

}  // namespace slabfarm::worker
