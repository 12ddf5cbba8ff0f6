// EncodedBytesSource: where the bytes of a channel's encoded rows (EncodedRows, psd_document.h)
// are when their owner keeps them outside memory — the farm's master keeps every accepted
// slab in its spool file and lets the frame writer read the rows from there as it writes the
// PSD/EXR, so a frame's memory does not grow with its layers (docs/master.md, "The socket
// loop"). The in-process render keeps its rows in memory and never uses one.
//
// fileBytesSource: the bytes of one file, read with pread at the moment they are needed. The
// file is opened for each read() and closed again, so a frame with thousands of slabs holds
// no descriptors between reads; a file removed or shortened since makes read() fail (one line
// naming the file).
// Thread contract: read() may be called from several threads at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "slabfarm/status.h"

namespace slabfarm {

class EncodedBytesSource {
 public:
  virtual ~EncodedBytesSource() = default;
  // `size` bytes at `offset` into out[0..size); kIoError naming the source when it cannot.
  virtual Status read(uint64_t offset, uint8_t* out, size_t size) const = 0;
};

std::shared_ptr<const EncodedBytesSource> fileBytesSource(std::filesystem::path path);

}  // namespace slabfarm
