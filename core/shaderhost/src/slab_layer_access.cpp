// SlabLayerAccess (see slab_layer_access.h): checking a Read/Write call and copying between the
// caller's pixel blocks and the slab's per-layer storage.
#include "slabfarm/slab_layer_access.h"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <string_view>
#include <utility>
#include <vector>

namespace slabfarm {
namespace {

// The access bound on this thread: the callbacks carry no context (spec §5's signatures), and
// the API allows them only on the thread, and during the call, that handed them out.
thread_local SlabLayerAccess* tBound = nullptr;

const char* callbackName(bool write) { return write ? "HostLayersWriteProc" : "HostLayersReadProc"; }

std::string rectText(int64_t left, int64_t top, int64_t width, int64_t height) {
  return std::to_string(left) + "," + std::to_string(top) + " " + std::to_string(width) + "x" +
         std::to_string(height);
}
std::string rectText(const L_Rect& r) { return rectText(r.left, r.top, r.width, r.height); }

// In 64 bits, so left + width cannot overflow whatever the shader passes.
bool inside(const L_Rect& r, int64_t left, int64_t top, int64_t width, int64_t height) {
  return r.left >= left && r.top >= top && int64_t(r.left) + r.width <= left + width &&
         int64_t(r.top) + r.height <= top + height;
}

// One entry of theLayersID, resolved.
struct Listed {
  size_t index;   // into registry.layers() (and the storage's blocks)
  size_t bytes;   // the element size
  size_t offset;  // of the element inside a pixel block
};

// `pixels` elements of `bytes` each, from src (stepping srcStep) to dst (stepping dstStep). N is
// the element size when known at compile time, so the standard types' copies are inlined.
template <size_t N>
void stridedCopy(uint8_t* dst, size_t dstStep, const uint8_t* src, size_t srcStep, size_t pixels,
                 size_t bytes) {
  for (size_t i = 0; i < pixels; ++i, dst += dstStep, src += srcStep)
    std::memcpy(dst, src, N != 0 ? N : bytes);
}

void copyRun(uint8_t* dst, size_t dstStep, const uint8_t* src, size_t srcStep, size_t pixels,
             size_t bytes) {
  if (dstStep == bytes && srcStep == bytes) {  // one layer listed: the run is contiguous
    std::memcpy(dst, src, pixels * bytes);
    return;
  }
  switch (bytes) {
    case 3: stridedCopy<3>(dst, dstStep, src, srcStep, pixels, bytes); break;
    case 4: stridedCopy<4>(dst, dstStep, src, srcStep, pixels, bytes); break;
    case 16: stridedCopy<16>(dst, dstStep, src, srcStep, pixels, bytes); break;
    default: stridedCopy<0>(dst, dstStep, src, srcStep, pixels, bytes); break;
  }
}

}  // namespace

SlabLayerAccess::SlabLayerAccess(const LayerRegistry& registry, SlabLayerStorage& storage,
                                 L_Rect slabRect, std::string who)
    : registry_(registry), storage_(storage), slabRect_(slabRect), who_(std::move(who)) {}

SlabLayerAccess::Scope::Scope(SlabLayerAccess* access) : previous_(tBound) { tBound = access; }
SlabLayerAccess::Scope::~Scope() { tBound = previous_; }

SInt32 SlabLayerAccess::fail(bool write, std::string_view what, SInt32 code) noexcept {
  try {  // called from the catch handlers too: building the message must not throw out
    if (error_.empty())
      error_ = who_ + ": " + callbackName(write) + ": " + std::string(what);
  } catch (...) {
  }
  return code;
}

SInt32 SlabLayerAccess::transfer(bool write, const L_Rect* rect, UInt32 count, const UInt32* ids,
                                 uchar* data) noexcept {
  try {  // no exception may cross back into the shader's C code
    if (rect == nullptr) return fail(write, "theRect is NULL");
    if (count == 0) return fail(write, "no layers (theLayersCount is 0)");
    if (ids == nullptr) return fail(write, "theLayersID is NULL");
    if (data == nullptr) return fail(write, "theData is NULL");
    const L_Rect r = *rect;
    if (r.width <= 0 || r.height <= 0) return fail(write, "rect " + rectText(r) + " is empty");
    if (!inside(r, slabRect_.left, slabRect_.top, slabRect_.width, slabRect_.height))
      return fail(write, "rect " + rectText(r) + " is not inside shadeSlabRect " +
                             rectText(slabRect_));
    // The storage covers shadeSlabRect; checked anyway, since the copy below trusts it.
    if (!inside(r, 0, storage_.firstRow(), storage_.width(), storage_.rows()))
      return fail(write, "rect " + rectText(r) + " is not inside the slab's layer storage " +
                             rectText(0, storage_.firstRow(), storage_.width(), storage_.rows()));

    std::vector<Listed> listed;
    listed.reserve(count);
    size_t blockBytes = 0;
    for (UInt32 k = 0; k < count; ++k) {
      const long index = registry_.indexOf(ids[k]);
      if (index < 0)
        return fail(write, "theLayersID[" + std::to_string(k) + "] = " + std::to_string(ids[k]) +
                               " is not a layer");
      const RegisteredLayer& layer = registry_.layers()[size_t(index)];
      const size_t bytes = storage_.elementBytes(size_t(index));
      if (bytes == 0) {
        const std::string name =
            "layer '" + layer.description.name + "' (id " + std::to_string(layer.id) + ")";
        return fail(write, layer.elementBytes == 0
                               ? name + " has no sub-pixel data"
                               : name + " has no sub-pixel data stored in this slab");
      }
      listed.push_back({size_t(index), bytes, blockBytes});
      if (__builtin_add_overflow(blockBytes, bytes, &blockBytes))
        return fail(write, "the pixel block's size overflows");
    }
    // Every offset below is smaller than the whole buffer's size, so this one check covers them.
    const size_t width = size_t(r.width);
    size_t total = 0;
    if (__builtin_mul_overflow(width * size_t(r.height), blockBytes, &total))
      return fail(write, "rect " + rectText(r) + " of " + std::to_string(blockBytes) +
                             "-byte pixel blocks overflows the address space");

    const size_t rowBytes = width * blockBytes;
    for (int32_t row = 0; row < r.height; ++row) {
      const int64_t y = int64_t(r.top) + row;
      uint8_t* blocks = data + size_t(row) * rowBytes;
      // Layer by layer over the row: the storage side stays contiguous. A layer listed twice
      // is written twice in list order, so its later copy wins.
      for (const Listed& l : listed) {
        uint8_t* stored = storage_.element(l.index, uint32_t(r.left), y);
        if (write)
          copyRun(stored, l.bytes, blocks + l.offset, blockBytes, width, l.bytes);
        else
          copyRun(blocks + l.offset, blockBytes, stored, l.bytes, width, l.bytes);
      }
    }
    return EI_ERR_NONE;
  } catch (const std::bad_alloc&) {
    return fail(write, "out of memory", EI_ERR_NO_MEMORY);
  } catch (...) {
    return fail(write, "internal error");
  }
}

SInt32 hostLayersRead(L_Rect* rect, UInt32 count, UInt32* ids, uchar* data) {
  SlabLayerAccess* access = tBound;
  if (access == nullptr) return EI_ERR_BAD_STATE;
  return access->transfer(false, rect, count, ids, data);
}

SInt32 hostLayersWrite(L_Rect* rect, UInt32 count, UInt32* ids, uchar* data) {
  SlabLayerAccess* access = tBound;
  if (access == nullptr) return EI_ERR_BAD_STATE;
  return access->transfer(true, rect, count, ids, data);
}

}  // namespace slabfarm
