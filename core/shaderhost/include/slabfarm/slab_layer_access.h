// SlabLayerAccess: the host side of one EIShaderSlabLayers call's HostLayersReadProc and
// HostLayersWriteProc (spec §5), bound to one slab's SlabLayerStorage. hostLayersRead and
// hostLayersWrite are the functions the record carries; they take no context argument (the
// document's signature), so bind() makes them act on this object on the calling thread, the
// same thread_local pattern as the InitLayers callbacks (layer_shader.cpp).
//
// Rules (spec §5, the gaps decided here): outside a bound call EI_ERR_BAD_STATE. Otherwise
// the checks, in order, each failing with EI_ERR_BAD_PARAM: rect, ids, data not NULL; at least
// one layer ("no layers": count 0 is refused, not a no-op); width and height > 0; the rect
// inside shadeSlabRect and inside the storage (the two coincide; both are checked); every id a
// layer with sub-pixel data stored in this slab. A failed call copies nothing. The data: pixel
// blocks row-major from the rect's top left; inside a block each listed layer's element in the
// ids' order, elementBytes each, no padding. A layer listed twice is read twice; on write the
// later copy wins. The first bad call's message is kept (error()), so the frame fails with it
// even when the shader ignores the code, like a bad record in InitLayers.
//
// Ownership: the object refers to the registry and the storage (both must outlive it) and owns
// its message. The caller's rect, ids and data are only used during the callback.
// Thread contract: one object is bound on one thread at a time (SlabLayers calls are serial
// per shader instance); objects bound on different threads do not interfere. The storage must
// not be written by anyone else while a callback runs.
#pragma once

#include <string>
#include <string_view>

#include "ei/EILayers.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/slab_layer_storage.h"

namespace slabfarm {

class SlabLayerAccess {
 public:
  // `slabRect`: the call's shadeSlabRect (sub-pixels); `who`: the shader's label for messages
  // (LayerShader::label()). REQUIRES: `storage` was built from `registry`.
  SlabLayerAccess(const LayerRegistry& registry, SlabLayerStorage& storage, L_Rect slabRect,
                  std::string who);
  SlabLayerAccess(const SlabLayerAccess&) = delete;
  SlabLayerAccess& operator=(const SlabLayerAccess&) = delete;

  // While alive, hostLayersRead/hostLayersWrite on this thread act on the bound object; the
  // destructor restores whatever was bound before (so binds nest).
  class Scope {
   public:
    ~Scope();
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    friend class SlabLayerAccess;
    explicit Scope(SlabLayerAccess* access);
    SlabLayerAccess* previous_;
  };
  [[nodiscard]] Scope bind() { return Scope(this); }

  // The first bad call's message ("" if none), one line naming the shader and the callback.
  const std::string& error() const { return error_; }

  // What hostLayersRead/Write do once they found the bound object. Public for them only.
  SInt32 transfer(bool write, const L_Rect* rect, UInt32 count, const UInt32* ids,
                  uchar* data) noexcept;

 private:
  // Records `what` as the error unless one is recorded already; returns `code`.
  SInt32 fail(bool write, std::string_view what, SInt32 code = EI_ERR_BAD_PARAM) noexcept;

  const LayerRegistry& registry_;
  SlabLayerStorage& storage_;
  L_Rect slabRect_;
  std::string who_;
  std::string error_;
};

// EILayersReadProc and EILayersWriteProc of the call bound on this thread (see above).
SInt32 hostLayersRead(L_Rect* rect, UInt32 count, UInt32* ids, uchar* data);
SInt32 hostLayersWrite(L_Rect* rect, UInt32 count, UInt32* ids, uchar* data);

}  // namespace slabfarm
