// BundleFetch: assembling one scene bundle from the master's chunks with credit-based flow
// (docs/protocol.md "ZeroMQ patterns", "bulk transfer"): the worker keeps at most `window` chunk requests
// outstanding, asks for the next chunk as each one arrives, and re-asks a request the master
// has not answered in time. The bytes are assembled in memory in offset order; the caller puts
// the complete bundle into its BundleCache, which checks the SHA-256 (docs/worker.md).
//
// No sockets and no protobuf: the socket loop turns requests into bundle_request messages and
// hands each bundle_chunk's offset, total size and bytes to accept().
// Ownership: owns the bytes received so far. Thread contract: one thread at a time.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "slabfarm/scene_bundle.h"
#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

struct ChunkRequest {
  uint64_t offset = 0;
  uint32_t length = 0;
};

struct BundleFetchOptions {
  uint32_t chunkBytes = 1u << 20;  // 1 MiB per request
  uint32_t window = 4;             // requests outstanding at most
  uint32_t maxAsks = 3;            // a chunk asked for this often without an answer fails the fetch
};

class BundleFetch {
 public:
  using Clock = std::chrono::steady_clock;

  // A fetch of the bundle `hash` of `size` bytes. Errors: size 0 or over limits.maxBytes.
  static Result<BundleFetch> start(const Sha256& hash, uint64_t size, const BundleLimits& limits = {},
                                   const BundleFetchOptions& options = {});

  // The requests to send now: new chunks up to the window, and requests unanswered for
  // `timeout` asked again. Each returned request counts as sent at `now`. Errors: a chunk asked
  // for maxAsks times without an answer ("bundle ab12cd34..: no answer for the chunk at
  // offset 1048576 after 3 requests").
  Result<std::vector<ChunkRequest>> requests(Clock::time_point now, std::chrono::milliseconds timeout);

  // A chunk arrived: `offset` and `totalSize` as the chunk says, `bytes` its payload. A chunk
  // that was not asked for (or answered twice: a re-asked request answered late) is ignored
  // (false, nothing changes); a chunk contradicting the bundle (another total size, a length
  // other than the one asked) is an error, the fetch cannot go on.
  Result<bool> accept(uint64_t offset, uint64_t totalSize, std::span<const uint8_t> bytes);

  bool complete() const { return received_ == bytes_.size(); }
  // The bundle's bytes. REQUIRES: complete(); called once.
  std::vector<uint8_t> take() { return std::move(bytes_); }

  const Sha256& hash() const { return hash_; }
  uint64_t size() const { return bytes_.size(); }
  uint64_t received() const { return received_; }

 private:
  struct Outstanding {
    ChunkRequest request;
    Clock::time_point askedAt;
    uint32_t asks = 0;
  };
  BundleFetch(const Sha256& hash, uint64_t size, const BundleFetchOptions& options);
  std::string where() const;

  Sha256 hash_;
  BundleFetchOptions options_;
  std::vector<uint8_t> bytes_;
  uint64_t next_ = 0;      // the first offset not yet asked for
  uint64_t received_ = 0;  // bytes accepted
  std::vector<Outstanding> outstanding_;
};

}  // namespace slabfarm::worker
