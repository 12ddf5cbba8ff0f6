// Thumbnails' paths and URLs (thumbnail_spool.h).
#include "thumbnail_spool.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <limits>

namespace slabfarm::master {
namespace {

constexpr std::string_view kPrefix = "/thumbs/";
constexpr std::string_view kSuffix = ".png";
constexpr size_t kMaxJobDigits = 19;  // the scheduler's counter is 64-bit

bool isDigit(char c) { return c >= '0' && c <= '9'; }

// "j" then digits, the first not 0 (Scheduler::submit's ids).
bool isJobId(std::string_view s) {
  if (s.size() < 2 || s.size() > 1 + kMaxJobDigits || s[0] != 'j' || s[1] == '0') return false;
  for (char c : s.substr(1))
    if (!isDigit(c)) return false;
  return true;
}

// A frame number as std::to_string writes an int32_t; false for anything else.
bool parseFrame(std::string_view s, int32_t* frame) {
  const bool negative = !s.empty() && s[0] == '-';
  const std::string_view digits = negative ? s.substr(1) : s;
  if (digits.empty() || digits.size() > 10 || (digits[0] == '0' && (digits.size() > 1 || negative))) return false;
  int64_t value = 0;
  for (char c : digits) {
    if (!isDigit(c)) return false;
    value = value * 10 + (c - '0');
  }
  if (negative) value = -value;
  if (value < std::numeric_limits<int32_t>::min() || value > std::numeric_limits<int32_t>::max()) return false;
  *frame = int32_t(value);
  return true;
}

}  // namespace

std::filesystem::path thumbnailFolder(const std::filesystem::path& spool) { return spool / "thumbs"; }

std::filesystem::path thumbnailPath(const std::filesystem::path& spool, const std::string& job, int32_t frame) {
  return thumbnailFolder(spool) / job / (std::to_string(frame) + std::string(kSuffix));
}

std::string thumbnailUrl(const std::string& job, int32_t frame) {
  if (!isJobId(job)) return "";
  return std::string(kPrefix.substr(1)) + job + "/" + std::to_string(frame) + std::string(kSuffix);
}

Result<std::filesystem::path> thumbnailPathForUrl(const std::filesystem::path& spool, std::string_view urlPath) {
  auto refuse = [&](const std::string& why) {
    // The path as given, cut short: it is the client's, of any length.
    const std::string shown(urlPath.substr(0, 80));
    return Status::invalidArgument("thumbnail '" + shown + (urlPath.size() > 80 ? "...'" : "'") + ": " + why);
  };
  if (urlPath.substr(0, kPrefix.size()) != kPrefix) return refuse("not under " + std::string(kPrefix));
  std::string_view rest = urlPath.substr(kPrefix.size());
  const size_t slash = rest.find('/');
  if (slash == std::string_view::npos) return refuse("expected /thumbs/JOB/FRAME.png");
  const std::string_view job = rest.substr(0, slash), name = rest.substr(slash + 1);
  if (!isJobId(job)) return refuse("the job id is not j<number>");
  if (name.size() <= kSuffix.size() || name.substr(name.size() - kSuffix.size()) != kSuffix)
    return refuse("the file is not FRAME.png");
  int32_t frame = 0;
  if (!parseFrame(name.substr(0, name.size() - kSuffix.size()), &frame)) return refuse("the frame is not a number");
  return thumbnailPath(spool, std::string(job), frame);
}

Result<std::string> readThumbnailForUrl(const std::filesystem::path& spool, std::string_view urlPath) {
  Result<std::filesystem::path> path = thumbnailPathForUrl(spool, urlPath);
  if (!path.ok()) return path.status();
  const std::string name = path.value().string();
  // O_NOFOLLOW: the thumbnails are the master's own files; a link put in their place is not.
  const int fd = ::open(name.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return Status::ioError(name + ": " + std::strerror(errno));
  struct stat st {};
  std::string bytes;
  Status result;
  if (::fstat(fd, &st) != 0) {
    result = Status::ioError(name + ": " + std::strerror(errno));
  } else if (!S_ISREG(st.st_mode)) {
    result = Status::ioError(name + ": not a regular file");
  } else if (uint64_t(st.st_size) > kMaxThumbnailBytes) {
    result = Status::ioError(name + ": " + std::to_string(st.st_size) + " bytes, over the thumbnails' limit of " +
                             std::to_string(kMaxThumbnailBytes));
  } else {
    bytes.resize(size_t(st.st_size));
    size_t got = 0;
    while (got < bytes.size()) {
      const ssize_t n = ::read(fd, bytes.data() + got, bytes.size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        result = Status::ioError(name + ": " + (n < 0 ? std::strerror(errno) : "shorter than its size"));
        break;
      }
      got += size_t(n);
    }
  }
  ::close(fd);
  if (!result.isOk()) return result;
  return bytes;
}

void removeThumbnailsExcept(const std::filesystem::path& spool, const std::set<std::string>& jobs,
                            const std::function<void(const std::string&)>& log) {
  std::error_code ec;
  for (const std::filesystem::directory_entry& e : std::filesystem::directory_iterator(thumbnailFolder(spool), ec)) {
    const std::string name = e.path().filename().string();
    if (jobs.count(name) && e.is_directory(ec)) continue;
    std::error_code removed;
    std::filesystem::remove_all(e.path(), removed);
    log(removed ? "thumbnails: cannot remove " + e.path().string() + ": " + removed.message()
                : "thumbnails: removed " + e.path().string() + " (no such job in the journal)");
  }
}

}  // namespace slabfarm::master
