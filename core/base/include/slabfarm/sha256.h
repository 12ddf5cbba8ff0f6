// Sha256: SHA-256 digests (libsodium's crypto_hash_sha256) of byte strings and files, their hex
// form, and a streaming hasher. Scene bundles and shader libraries are identified by them
// (docs/worker.md).
// Plain values; the free functions are pure and thread-safe (libsodium is initialised once,
// thread-safely, on first use). A Sha256Stream is used by one thread at a time.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "slabfarm/status.h"

struct crypto_hash_sha256_state;  // libsodium's, kept out of this header

namespace slabfarm {

using Sha256 = std::array<uint8_t, 32>;

Sha256 sha256Of(std::span<const uint8_t> bytes);
// Reads the file in pieces; errors name the file.
Result<Sha256> sha256OfFile(const std::filesystem::path& file);

// 64 lowercase hex digits.
std::string toHex(const Sha256& digest);
// The digest of exactly 64 hex digits (either case); nullopt otherwise.
std::optional<Sha256> sha256FromHex(std::string_view hex);
// The digest of exactly 32 raw bytes (as the protocol carries it); nullopt otherwise.
std::optional<Sha256> sha256FromBytes(std::string_view bytes);
// "ab12cd34": the first 8 hex digits, for messages.
std::string shortHex(const Sha256& digest);

class Sha256Stream {
 public:
  Sha256Stream();
  ~Sha256Stream();
  Sha256Stream(const Sha256Stream&) = delete;
  Sha256Stream& operator=(const Sha256Stream&) = delete;

  void update(const void* data, size_t size);
  void update(std::span<const uint8_t> bytes) { update(bytes.data(), bytes.size()); }
  // The digest of everything given so far. REQUIRES: called once, last.
  Sha256 finish();

 private:
  std::unique_ptr<crypto_hash_sha256_state> state_;
};

}  // namespace slabfarm
