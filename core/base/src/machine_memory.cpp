#include "slabfarm/machine_memory.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>

namespace slabfarm {
namespace {

constexpr uint64_t kFallbackMemory = uint64_t(4) << 30;

// The digits at the start of `text` as a number; false on none or on an overflow of uint64_t.
bool leadingNumber(std::string_view text, uint64_t& value, size_t& used) {
  value = 0;
  used = 0;
  while (used < text.size() && std::isdigit(static_cast<unsigned char>(text[used]))) {
    const uint64_t digit = uint64_t(text[used] - '0');
    if (value > (std::numeric_limits<uint64_t>::max() - digit) / 10) return false;
    value = value * 10 + digit;
    ++used;
  }
  return used > 0;
}

}  // namespace

Result<uint64_t> memTotalBytes(std::string_view meminfo) {
  constexpr std::string_view kKey = "MemTotal:";
  for (size_t at = 0; at < meminfo.size();) {
    const size_t end = std::min(meminfo.find('\n', at), meminfo.size());
    std::string_view line = meminfo.substr(at, end - at);
    at = end + 1;
    if (line.substr(0, kKey.size()) != kKey) continue;
    line.remove_prefix(kKey.size());
    while (!line.empty() && line.front() == ' ') line.remove_prefix(1);
    uint64_t kib = 0;
    size_t used = 0;
    if (!leadingNumber(line, kib, used) || kib > std::numeric_limits<uint64_t>::max() / 1024)
      return Status::corrupt("/proc/meminfo: MemTotal: not a number of kB");
    return kib * 1024;  // the kernel's "kB" is KiB
  }
  return Status::corrupt("/proc/meminfo: no MemTotal line");
}

uint64_t machineMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  if (in) {
    const std::string text{std::istreambuf_iterator<char>(in), {}};
    if (Result<uint64_t> total = memTotalBytes(text); total.ok() && total.value() > 0) return total.value();
  }
  const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGESIZE);
  if (pages > 0 && pageSize > 0) return uint64_t(pages) * uint64_t(pageSize);
  return kFallbackMemory;
}

Result<uint64_t> parseByteCount(std::string_view text) {
  auto bad = [&] {
    return Status::invalidArgument("'" + std::string(text) +
                                   "': not a byte count (digits, then optionally K, M, G or T, or KiB, MiB, GiB, TiB)");
  };
  uint64_t value = 0;
  size_t used = 0;
  if (!leadingNumber(text, value, used)) return bad();
  std::string_view unit = text.substr(used);
  int shift = 0;
  if (!unit.empty()) {
    switch (unit.front()) {
      case 'K': shift = 10; break;
      case 'M': shift = 20; break;
      case 'G': shift = 30; break;
      case 'T': shift = 40; break;
      default: return bad();
    }
    unit.remove_prefix(1);
    if (!unit.empty() && unit != "iB") return bad();
  }
  if (shift > 0 && value > (std::numeric_limits<uint64_t>::max() >> shift)) return bad();
  return value << shift;
}

std::string byteCountText(uint64_t bytes) {
  static constexpr const char* kUnits[] = {"TiB", "GiB", "MiB", "KiB"};
  for (int i = 0; i < 4; ++i) {
    const int shift = 40 - 10 * i;
    const uint64_t unit = uint64_t(1) << shift;
    // "12341884 KiB" says less than "12638089216 bytes, 11.8 GiB": short numbers only.
    if (bytes >= unit && bytes % unit == 0 && (bytes >> shift) < 10240) return std::to_string(bytes >> shift) + " " + kUnits[i];
  }
  for (int i = 0; i < 4; ++i) {
    const int shift = 40 - 10 * i;
    if (bytes < (uint64_t(1) << shift)) continue;
    char rounded[32];
    std::snprintf(rounded, sizeof rounded, "%.1f", double(bytes) / double(uint64_t(1) << shift));
    return std::to_string(bytes) + " bytes, " + rounded + " " + kUnits[i];
  }
  return std::to_string(bytes) + " bytes";
}

}  // namespace slabfarm
