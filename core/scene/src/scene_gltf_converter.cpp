// GltfConverter::run and what every part of the converter shares (scene_gltf_converter.h).
#include "scene_gltf_converter.h"

#include <algorithm>
#include <set>

namespace slabfarm::scene_import {

bool gltfExtensionSupported(const std::string& name) {
  static const std::set<std::string> kSupported = {
      "KHR_lights_punctual",  "KHR_materials_emissive_strength", "KHR_materials_transmission",
      "KHR_materials_ior",    "KHR_materials_volume",            "KHR_materials_pbrSpecularGlossiness",
      "KHR_materials_unlit",  "KHR_mesh_quantization"};
  return kSupported.count(name) != 0;
}

double gltfNumber(const tinygltf::Value& obj, const char* key, double fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tinygltf::Value& v = obj.Get(key);
  return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

Vec3 gltfVec3(const std::vector<double>& v, Vec3 fallback) {
  return v.size() >= 3 ? Vec3{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])} : fallback;
}

// Materials first (meshes refer to them), nodes next (animation targets them), the extras last.
Result<Scene> GltfConverter::run() {
  for (const std::string& e : m_.extensionsRequired)
    if (!gltfExtensionSupported(e)) return Status::unsupported("required extension " + e + " is not supported");
  for (const std::string& e : m_.extensionsUsed)
    if (!gltfExtensionSupported(e)) warn("extension " + e + " ignored");
  if (Status s = convertMaterials(); !s.isOk()) return s;
  if (Status s = convertNodes(); !s.isOk()) return s;
  if (Status s = convertAnimations(); !s.isOk()) return s;
  if (Status s = convertSceneExtras(); !s.isOk()) return s;
  return std::move(scene_);
}

void GltfConverter::warn(const std::string& w) {
  if (std::find(scene_.warnings.begin(), scene_.warnings.end(), w) == scene_.warnings.end()) scene_.warnings.push_back(w);
}

}  // namespace slabfarm::scene_import
