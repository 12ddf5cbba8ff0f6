// The daemon <-> slab process framing (slab_channel.h).
#include "slab_channel.h"

#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <climits>
#include <cstring>

namespace slabfarm::worker {
namespace {

Status writeAll(int fd, std::vector<iovec>& parts) {
  size_t first = 0;
  while (first < parts.size()) {
    const int count = int(std::min<size_t>(parts.size() - first, IOV_MAX));
    // sendmsg, not writev: MSG_NOSIGNAL makes a dead peer an EPIPE error, not a SIGPIPE.
    msghdr m{};
    m.msg_iov = parts.data() + first;
    m.msg_iovlen = size_t(count);
    const ssize_t n = ::sendmsg(fd, &m, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Status::ioError(std::string("slab channel: write: ") + std::strerror(errno));
    }
    size_t left = size_t(n);
    while (first < parts.size() && left >= parts[first].iov_len) left -= parts[first++].iov_len;
    if (left > 0) {
      parts[first].iov_base = static_cast<char*>(parts[first].iov_base) + left;
      parts[first].iov_len -= left;
    }
    while (first < parts.size() && parts[first].iov_len == 0) ++first;
  }
  return Status::ok();
}

// false at the end of the stream (with `got` telling how much arrived) or on an error.
bool readAll(int fd, void* into, size_t size, size_t& got, int& error) {
  got = 0;
  error = 0;
  while (got < size) {
    const ssize_t n = ::read(fd, static_cast<char*>(into) + got, size - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      error = errno;
      return false;
    }
    if (n == 0) return false;
    got += size_t(n);
  }
  return true;
}

Status shortRead(int error, const char* what) {
  return Status::ioError(std::string("slab channel: ") + what + ": " + (error != 0 ? std::strerror(error) : "the stream ended"));
}

Status writeFrames(int fd, const std::vector<std::pair<const void*, size_t>>& frames) {
  const uint32_t count = uint32_t(frames.size());
  std::vector<uint64_t> lengths(frames.size());
  std::vector<iovec> parts;
  parts.reserve(1 + 2 * frames.size());
  parts.push_back({const_cast<uint32_t*>(&count), sizeof count});
  for (size_t i = 0; i < frames.size(); ++i) {
    lengths[i] = frames[i].second;
    parts.push_back({&lengths[i], sizeof(uint64_t)});
    if (frames[i].second > 0) parts.push_back({const_cast<void*>(frames[i].first), frames[i].second});
  }
  return writeAll(fd, parts);
}

}  // namespace

// The integers go in the host's order: both ends are the same binary on the same machine.
Status writeChannelMessage(int fd, const std::vector<std::string_view>& frames) {
  std::vector<std::pair<const void*, size_t>> f;
  for (std::string_view s : frames) f.emplace_back(s.data(), s.size());
  return writeFrames(fd, f);
}

Status writeChannelMessage(int fd, const std::vector<zmq::message_t>& frames, const std::vector<std::string>& leading) {
  std::vector<std::pair<const void*, size_t>> f;
  for (const std::string& s : leading) f.emplace_back(s.data(), s.size());
  for (const zmq::message_t& m : frames) f.emplace_back(m.data(), m.size());
  return writeFrames(fd, f);
}

Result<std::vector<zmq::message_t>> readChannelMessage(int fd, const SlabChannelLimits& limits) {
  uint32_t count = 0;
  size_t got = 0;
  int error = 0;
  if (!readAll(fd, &count, sizeof count, got, error)) {
    return got == 0 && error == 0 ? Status::ioError("slab channel: closed by the other end") : shortRead(error, "frame count");
  }
  if (count > limits.maxFrames)
    return Status::ioError("slab channel: " + std::to_string(count) + " frames, more than " + std::to_string(limits.maxFrames));
  std::vector<zmq::message_t> frames;
  frames.reserve(count);
  uint64_t total = 0;
  for (uint32_t i = 0; i < count; ++i) {
    uint64_t size = 0;
    if (!readAll(fd, &size, sizeof size, got, error)) return shortRead(error, "frame length");
    if (size > limits.maxTotalBytes - total)
      return Status::ioError("slab channel: a message over " + std::to_string(limits.maxTotalBytes) + " bytes");
    total += size;
    zmq::message_t frame(size);
    if (size > 0 && !readAll(fd, frame.data(), size, got, error)) return shortRead(error, "frame");
    frames.push_back(std::move(frame));
  }
  return frames;
}

}  // namespace slabfarm::worker
