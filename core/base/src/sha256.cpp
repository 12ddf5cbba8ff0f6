// SHA-256 through libsodium (sha256.h).
#include "slabfarm/sha256.h"

#include <sodium.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "slabfarm/text.h"

namespace slabfarm {

namespace {

// sodium_init is idempotent and thread-safe; the hash functions themselves need no state, but
// libsodium documents the call as required before any other.
void ensureSodium() {
  static const int initialised = sodium_init();
  (void)initialised;  // -1 is "could not initialise the RNG", which hashing does not use
}

}  // namespace

Sha256 sha256Of(std::span<const uint8_t> bytes) {
  ensureSodium();
  Sha256 out{};
  crypto_hash_sha256(out.data(), bytes.data(), bytes.size());
  return out;
}

Result<Sha256> sha256OfFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Status::ioError(file.string() + ": cannot open: " + std::strerror(errno));
  Sha256Stream stream;
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    stream.update(buffer.data(), size_t(in.gcount()));
  }
  if (in.bad()) return Status::ioError(file.string() + ": read failed");
  return stream.finish();
}

std::string toHex(const Sha256& digest) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  out.reserve(64);
  for (uint8_t b : digest) {
    out.push_back(kDigits[b >> 4]);
    out.push_back(kDigits[b & 15]);
  }
  return out;
}

std::optional<Sha256> sha256FromHex(std::string_view hex) {
  if (hex.size() != 64) return std::nullopt;
  Sha256 out{};
  for (size_t i = 0; i < 32; ++i) {
    const int hi = hexDigitValue(hex[2 * i]), lo = hexDigitValue(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out[i] = uint8_t(hi * 16 + lo);
  }
  return out;
}

std::optional<Sha256> sha256FromBytes(std::string_view bytes) {
  if (bytes.size() != 32) return std::nullopt;
  Sha256 out{};
  std::memcpy(out.data(), bytes.data(), 32);
  return out;
}

std::string shortHex(const Sha256& digest) { return toHex(digest).substr(0, 8); }

Sha256Stream::Sha256Stream() : state_(std::make_unique<crypto_hash_sha256_state>()) {
  ensureSodium();
  crypto_hash_sha256_init(state_.get());
}

Sha256Stream::~Sha256Stream() = default;

void Sha256Stream::update(const void* data, size_t size) {
  crypto_hash_sha256_update(state_.get(), static_cast<const unsigned char*>(data), size);
}

Sha256 Sha256Stream::finish() {
  Sha256 out{};
  crypto_hash_sha256_final(state_.get(), out.data());
  return out;
}

}  // namespace slabfarm
