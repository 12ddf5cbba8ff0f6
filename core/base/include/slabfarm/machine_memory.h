// The machine's memory, as the limits derive their defaults from it (docs/limits.md): MemTotal
// of /proc/meminfo, or sysconf's physical pages where that file cannot be read. Also a byte
// count as people write it ("512MiB", "6G", "1000000") for the --max-*-bytes flags.
// Pure functions apart from machineMemoryBytes (which reads the file once per call); thread-safe.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "slabfarm/status.h"

namespace slabfarm {

// The MemTotal line of a /proc/meminfo text, in bytes ("MemTotal:  24683768 kB"); an error
// when the line is missing or its number does not parse.
Result<uint64_t> memTotalBytes(std::string_view meminfo);

// This machine's physical memory in bytes: MemTotal, else sysconf(_SC_PHYS_PAGES) x page size,
// else 4 GiB (a small machine's: limits derived from it stay safe).
uint64_t machineMemoryBytes();

// A byte count: digits with an optional suffix K, M, G, T (powers of 1024, also spelt KiB,
// MiB, ...), or none for bytes. An error names the text ("'12Q': ...").
Result<uint64_t> parseByteCount(std::string_view text);

// A byte count for a message: in a binary unit when it divides ("6 GiB", "1536 MiB"), else
// exact with a rounded figure ("12341884416 bytes, 11.5 GiB"; "1000 bytes" under 1 KiB).
std::string byteCountText(uint64_t bytes);

}  // namespace slabfarm
