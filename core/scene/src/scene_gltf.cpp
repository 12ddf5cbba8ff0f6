// glTF 2.0 (.gltf, .glb) -> Scene through tinygltf 2.7: a preflight of the JSON (glTF 1.0 goes
// to Assimp, a required extension we lack is named at once), tinygltf's parse with images kept
// encoded, then GltfConverter (scene_gltf_converter.h): the node tree of the default scene,
// triangle primitives, cameras, KHR_lights_punctual, materials mapped to EIAS Phong
// (docs/scene-import.md), textures kept as paths or encoded bytes, TRS animation with its
// interpolation mode. Nothing from tinygltf is thrown past importGltf.
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "scene_gltf_converter.h"
#include "scene_import.h"
#include "slabfarm/text.h"

namespace slabfarm::scene_import {
namespace {

namespace tg = tinygltf;
namespace fs = std::filesystem;

// tinygltf image callback: keeps data-URI images as their encoded bytes. BufferView images are
// copied later, after their range is checked (tinygltf hands us an unchecked pointer).
bool keepEncoded(tg::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes, int size,
                 void*) {
  if (image->bufferView < 0 && bytes != nullptr && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

// What the JSON says before tinygltf reads it: glTF 1.0 files go to Assimp (which reads them),
// and a required extension we lack is named at once (tinygltf would fail later and vaguer, e.g.
// on the missing accessors of a Draco mesh). A .glb only tells its version from the header.
struct Preflight {
  int major = 2;
  std::vector<std::string> required;
};
Preflight preflight(const fs::path& file, bool binary) {
  Preflight p;
  std::ifstream in(file, std::ios::binary);
  if (binary) {
    unsigned char h[8] = {};
    in.read(reinterpret_cast<char*>(h), 8);
    if (h[4] == 1 && h[5] == 0 && h[6] == 0 && h[7] == 0) p.major = 1;
    return p;
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object()) return p;  // tinygltf reports the syntax error
  const auto asset = j.find("asset");
  if (asset != j.end() && asset->is_object() && asset->contains("version") && (*asset)["version"].is_string() &&
      (*asset)["version"].get<std::string>().rfind("1.", 0) == 0)
    p.major = 1;
  const auto req = j.find("extensionsRequired");
  if (req != j.end() && req->is_array())
    for (const auto& e : *req)
      if (e.is_string()) p.required.push_back(e.get<std::string>());
  return p;
}

}  // namespace

Result<Scene> importGltf(const fs::path& file) {
  try {
    std::ifstream probe(file, std::ios::binary);
    char magic[4] = {};
    probe.read(magic, 4);
    const bool binary = std::string(magic, 4) == "glTF";
    const Preflight pre = preflight(file, binary);
    if (pre.major == 1) return importAssimp(file);
    for (const std::string& e : pre.required)
      if (!gltfExtensionSupported(e)) return Status::unsupported("required extension " + e + " is not supported");
    tg::TinyGLTF loader;
    loader.SetImageLoader(&keepEncoded, nullptr);
    tg::Model model;
    std::string err, warn;
    const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                           : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
    if (!ok) return Status::corrupt(firstLine(err, "tinygltf could not read the file"));
    Result<Scene> r = GltfConverter(model, file.parent_path()).run();
    if (r.ok() && !warn.empty()) r.value().warnings.push_back(firstLine(warn, "tinygltf warning"));
    return r;
  } catch (const std::exception& e) {
    return Status::corrupt(std::string("glTF import failed: ") + e.what());
  } catch (...) {
    return Status::corrupt("glTF import failed");
  }
}

}  // namespace slabfarm::scene_import
