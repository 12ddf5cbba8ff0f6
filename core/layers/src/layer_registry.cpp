// LayerRegistry (see layer_registry.h).
#include "slabfarm/layer_registry.h"

#include <string>

namespace slabfarm {

const char* layerContentName(LayerContent content) {
  static const char* const kNames[kLayerContentCount] = {
      "custom",     "diffuse",      "lights", "luminance", "specular",    "ambient",
      "reflection", "refl_bm",      "refraction", "transparency", "fog", "shade_color",
      "coverage",   "group_id",     "uv",     "pixel_mask", "motion_blur"};
  const int i = int(content);
  return i >= 0 && i < kLayerContentCount ? kNames[i] : "unknown";
}

size_t layerElementBytes(LayerDataType type, uint32_t customSize) {
  switch (type) {
    case LayerDataType::kCustom: return customSize;
    case LayerDataType::kArgbS8: return 4;
    case LayerDataType::kRgb8: return 3;
    case LayerDataType::kArgbReal: return 16;
  }
  return 0;
}

bool layerActiveInPass(const LayerDescription& layer, uint32_t pass) {
  return passInRange(layer.passFirst, layer.passLast, pass);
}

Result<uint32_t> LayerRegistry::create(const LayerDescription& d) {
  const uint32_t id = uint32_t(layers_.size()) + 1;
  const std::string label = "layer " + std::to_string(id) + " '" + d.name + "': ";
  auto bad = [&](const std::string& what) { return Status::invalidArgument(label + what); };
  if (d.name.size() > kLayerNameMaxBytes)
    return bad("name is " + std::to_string(d.name.size()) + " bytes, more than 63");
  if (d.flags & ~kLayerFlagsKnown) return bad("unknown flag bits " + std::to_string(d.flags & ~kLayerFlagsKnown));
  const int content = int(d.content);
  if (content < 0 || content >= kLayerContentCount)
    return bad("unknown content id " + std::to_string(content));
  const uint32_t type = uint32_t(d.dataType);
  if (type > uint32_t(LayerDataType::kArgbReal)) return bad("unknown data type " + std::to_string(type));
  if (d.dataType == LayerDataType::kCustom && d.dataSize > kLayerCustomMaxBytes)
    return bad("custom data size " + std::to_string(d.dataSize) + " exceeds " +
               std::to_string(kLayerCustomMaxBytes) + " bytes");
  if (!isBlendKey(d.blendKey) && d.blendKey != kBlendPassThrough)
    return bad("blend mode '" + fourCCString(d.blendKey) + "' is not a Photoshop key");
  if (d.passFirst < 0 || d.passLast < 0 || (d.passLast != 0 && d.passLast < d.passFirst))
    return bad("pass range [" + std::to_string(d.passFirst) + ", " + std::to_string(d.passLast) +
               "] is not 0 or first <= last");
  if (d.parentId != 0 && find(d.parentId) == nullptr)
    return bad("parent " + std::to_string(d.parentId) + " does not exist (yet)");

  RegisteredLayer layer;
  layer.id = id;
  layer.description = d;
  layer.elementBytes = layerElementBytes(d.dataType, d.dataSize);
  if (d.parentId != 0) layers_[size_t(d.parentId - 1)].isParent = true;
  layers_.push_back(layer);
  return id;
}

const RegisteredLayer* LayerRegistry::find(uint32_t id) const {
  return id >= 1 && id <= layers_.size() ? &layers_[id - 1] : nullptr;
}

long LayerRegistry::indexOf(uint32_t id) const {
  return find(id) ? long(id) - 1 : -1;
}

}  // namespace slabfarm
