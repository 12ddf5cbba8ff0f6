// AtomicFileProxy: an OpenImageIO IOProxy that writes into an AtomicFile, so an image written
// by OpenImageIO lands under a temporary name and is renamed into place like every other
// output (atomic_file.h). OpenEXR writes forward and then goes back to fill in its offset table:
// writes at the end append, writes inside what is written patch it; writes past the end (a
// hole) and reads fail.
// Ownership: borrows the AtomicFile, which must outlive it. One thread at a time (OpenEXR
// writes the stream from the calling thread).
#pragma once

#include <OpenImageIO/filesystem.h>

#include "slabfarm/atomic_file.h"

namespace slabfarm {

class AtomicFileProxy final : public OIIO::Filesystem::IOProxy {
 public:
  explicit AtomicFileProxy(AtomicFile& file)
      : IOProxy(file.target().string(), IOProxy::Write), file_(file) {}

  const char* proxytype() const override { return "slabfarm::AtomicFile"; }
  size_t write(const void* buf, size_t size) override {
    const size_t n = pwrite(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    const uint64_t end = file_.tell();
    if (offset < 0 || uint64_t(offset) > end || file_.failed()) return 0;
    const uint8_t* p = static_cast<const uint8_t*>(buf);
    const size_t inside = size_t(std::min<uint64_t>(size, end - uint64_t(offset)));
    if (inside > 0) file_.patch(uint64_t(offset), p, inside);
    if (size > inside) file_.write(p + inside, size - inside);
    return file_.failed() ? 0 : size;
  }
  size_t read(void*, size_t) override { return 0; }
  size_t pread(void*, size_t, int64_t) override { return 0; }
  size_t size() const override { return size_t(file_.tell()); }

 private:
  AtomicFile& file_;
};

}  // namespace slabfarm
