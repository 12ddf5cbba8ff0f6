// LayerRegistry: the host's list of the layers of one frame, as layer shaders (and the host's
// own standard layers) create them in the InitLayers phase — the host side of the spec's
// EI_LayerInfoRec, in C++ types. The C API (core/shaderhost/include/ei/EILayers.h) converts its records
// into LayerDescription; everything after that (storage per slab, resolve, PSD) reads this.
//
// Rules (spec §3, docs/shader-api.md): ids are handed out 1, 2, 3, ... in creation order, so every
// process that runs the same InitLayers gets the same ids; 0 means "no parent". A parent must
// exist when its child is created (no cycles by construction) and becomes a PSD group.
// layerTransRange: first 0 = active in every pass; last 0 = every pass from first on.
// Ownership: the registry owns its descriptions; user data pointers are the shader's.
// Thread contract: filled by one thread during InitLayers, then read-only (any thread).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "slabfarm/blend_mode.h"
#include "slabfarm/status.h"

namespace slabfarm {

// The spec's layer data types, in its order.
enum class LayerDataType : uint32_t {
  kCustom = 0,    // dataSize bytes per sub-pixel (0: a layer with no pixel data)
  kArgbS8 = 1,    // 4 bytes: A, R, G, B
  kRgb8 = 2,      // 3 bytes: R, G, B
  kArgbReal = 3,  // 16 bytes: float a, r, g, b
};

// The spec's LCONTENT_* list (§3.2), in its order.
enum class LayerContent : int32_t {
  kCustom = 0, kDiffuse, kLights, kLuminance, kSpecular, kAmbient, kReflection, kReflBm,
  kRefraction, kTransparency, kFog, kShadeColor, kCoverage, kGroupId, kUv, kPixelMask,
  kMotionBlur,
};
constexpr int kLayerContentCount = 17;
const char* layerContentName(LayerContent content);  // "diffuse", "refl_bm", "motion_blur", ...

constexpr uint32_t kLayerFlagLayer = 1u << 0;    // written to the PSD
constexpr uint32_t kLayerFlagProcess = 1u << 1;  // post-processed in the Proc phase
constexpr uint32_t kLayerFlagHidden = 1u << 2;   // written, but not visible
constexpr uint32_t kLayerFlagsKnown = kLayerFlagLayer | kLayerFlagProcess | kLayerFlagHidden;

constexpr size_t kLayerDefaultBytes = 64;   // layerDefault[64]
constexpr size_t kLayerNameMaxBytes = 63;   // PStr63
constexpr uint32_t kLayerCustomMaxBytes = 4096;  // a sub-pixel's custom data, our limit

struct LayerDescription {
  uint32_t flags = kLayerFlagLayer;
  LayerDataType dataType = LayerDataType::kArgbReal;
  uint32_t dataSize = 0;  // kCustom only; the standard types imply their size
  LayerContent content = LayerContent::kCustom;
  // A sub-pixel's value before anything fills it: its first elementBytes (custom elements
  // larger than 64 bytes start with these 64 and are zero after them).
  std::array<uint8_t, kLayerDefaultBytes> defaultValue{};
  uint32_t parentId = 0;
  uint32_t blendKey = kBlendNormal;  // Photoshop key; a parent's own key applies to its group
  std::string name;                  // at most 63 bytes (PStr63)
  uint32_t creator = 0;              // signature of the creating shader
  void* userData = nullptr;
  int32_t passFirst = 0, passLast = 0;  // layerTransRange
};

struct RegisteredLayer {
  uint32_t id = 0;
  LayerDescription description;
  size_t elementBytes = 0;  // bytes per sub-pixel (0: no pixel data)
  bool isParent = false;    // some later layer names it as parent: written as a PSD group
};

// Bytes one sub-pixel of this type takes, or 0 for an unknown type.
size_t layerElementBytes(LayerDataType type, uint32_t customSize);

// Whether pass `pass` (1-based) lies in the layerTransRange {first, last}.
inline bool passInRange(int32_t first, int32_t last, uint32_t pass) {
  if (first == 0) return true;
  if (int64_t(pass) < first) return false;
  return last == 0 || int64_t(pass) <= last;
}
// Whether the layer takes part in Phong pass `pass` (1-based).
bool layerActiveInPass(const LayerDescription& layer, uint32_t pass);

class LayerRegistry {
 public:
  // Validates and appends; returns the new id. Errors name the layer and the field.
  Result<uint32_t> create(const LayerDescription& description);

  const std::vector<RegisteredLayer>& layers() const { return layers_; }
  const RegisteredLayer* find(uint32_t id) const;
  // Index into layers() of an id, or -1.
  long indexOf(uint32_t id) const;

 private:
  std::vector<RegisteredLayer> layers_;
};

}  // namespace slabfarm
