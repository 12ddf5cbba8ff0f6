// Assembling a scene bundle from chunks (bundle_fetch.h).
#include "bundle_fetch.h"

#include <algorithm>
#include <cstring>

namespace slabfarm::worker {

BundleFetch::BundleFetch(const Sha256& hash, uint64_t size, const BundleFetchOptions& options)
    : hash_(hash), options_(options), bytes_(size) {}

std::string BundleFetch::where() const { return "bundle " + shortHex(hash_) + ".."; }

Result<BundleFetch> BundleFetch::start(const Sha256& hash, uint64_t size, const BundleLimits& limits,
                                       const BundleFetchOptions& options) {
  const std::string where = "bundle " + shortHex(hash) + "..";
  // No bundle is empty: it has at least its header and the scene file.
  if (size == 0) return Status::invalidArgument(where + ": size 0");
  if (size > limits.maxBytes)
    return Status::invalidArgument(where + ": " + std::to_string(size) + " bytes, more than the cap of " +
                                   std::to_string(limits.maxBytes));
  BundleFetchOptions o = options;
  o.chunkBytes = std::max<uint32_t>(o.chunkBytes, 1);
  o.window = std::max<uint32_t>(o.window, 1);
  o.maxAsks = std::max<uint32_t>(o.maxAsks, 1);
  return BundleFetch(hash, size, o);
}

Result<std::vector<ChunkRequest>> BundleFetch::requests(Clock::time_point now, std::chrono::milliseconds timeout) {
  std::vector<ChunkRequest> out;
  for (Outstanding& o : outstanding_) {
    if (now - o.askedAt < timeout) continue;
    if (o.asks >= options_.maxAsks)
      return Status::ioError(where() + ": no answer for the chunk at offset " + std::to_string(o.request.offset) +
                             " after " + std::to_string(o.asks) + " requests");
    ++o.asks;
    o.askedAt = now;
    out.push_back(o.request);
  }
  while (outstanding_.size() < options_.window && next_ < bytes_.size()) {
    const ChunkRequest r{next_, uint32_t(std::min<uint64_t>(options_.chunkBytes, bytes_.size() - next_))};
    next_ += r.length;
    outstanding_.push_back({r, now, 1});
    out.push_back(r);
  }
  return out;
}

Result<bool> BundleFetch::accept(uint64_t offset, uint64_t totalSize, std::span<const uint8_t> bytes) {
  auto it = std::find_if(outstanding_.begin(), outstanding_.end(),
                         [&](const Outstanding& o) { return o.request.offset == offset; });
  if (it == outstanding_.end()) return false;
  if (totalSize != bytes_.size())
    return Status::corrupt(where() + ": the master's chunk says " + std::to_string(totalSize) +
                           " bytes in all, the assignment " + std::to_string(bytes_.size()));
  if (bytes.size() != it->request.length)
    return Status::corrupt(where() + ": chunk at offset " + std::to_string(offset) + " has " +
                           std::to_string(bytes.size()) + " bytes, " + std::to_string(it->request.length) + " asked");
  if (!bytes.empty()) std::memcpy(bytes_.data() + offset, bytes.data(), bytes.size());
  received_ += bytes.size();
  outstanding_.erase(it);
  return true;
}

}  // namespace slabfarm::worker
