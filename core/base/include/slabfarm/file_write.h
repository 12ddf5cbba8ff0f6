// Plain POSIX writes with their loops in one place: all of a buffer to a descriptor (a short
// write or EINTR continues), and a new file written whole — created exclusively, never through
// a link — as scene bundles unpack and the worker's blob cache stores (docs/bundles.md).
// Errors are one line naming the file and the reason. Pure functions of their inputs;
// thread-safe.
#pragma once

#include <cstddef>
#include <filesystem>

#include "slabfarm/status.h"

namespace slabfarm {

// Writes `size` bytes to `fd`; `file` names it in the error ("PATH: write failed: No space").
Status writeAll(int fd, const void* data, size_t size, const std::filesystem::path& file);

// Creates `file` (O_EXCL | O_NOFOLLOW: an existing file or link there is an error) and writes
// the bytes. A file left by a failed write is the caller's to remove.
Status writeNewFile(const std::filesystem::path& file, const void* data, size_t size);

}  // namespace slabfarm
