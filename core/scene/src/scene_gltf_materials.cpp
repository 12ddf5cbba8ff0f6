// glTF materials and textures -> EIAS Phong materials (docs/scene-import.md §2): the
// metallic-roughness model and its extensions (emissive strength, transmission, IOR, volume),
// specular-glossiness, unlit, alpha modes; textures kept as file paths or encoded bytes.
#include <algorithm>

#include "scene_gltf_accessor.h"
#include "scene_gltf_converter.h"
#include "slabfarm/text.h"

namespace slabfarm::scene_import {
namespace {

namespace tg = tinygltf;
namespace fs = std::filesystem;

const tg::Value* extension(const tg::Material& g, const char* name) {
  auto it = g.extensions.find(name);
  return it == g.extensions.end() ? nullptr : &it->second;
}

Vec3 colourOf(const tg::Value& v) {
  return {static_cast<float>(v.Get(0).GetNumberAsDouble()), static_cast<float>(v.Get(1).GetNumberAsDouble()),
          static_cast<float>(v.Get(2).GetNumberAsDouble())};
}

void applyAlphaMode(const tg::Material& g, Material& out) {
  if (g.alphaMode == "MASK") {
    out.alphaMode = AlphaMode::kMask;
    out.alphaCutoff = static_cast<float>(g.alphaCutoff);
  } else if (g.alphaMode == "BLEND") {
    out.alphaMode = AlphaMode::kBlend;
  } else {
    out.alphaMode = AlphaMode::kOpaque;
    out.opacity = 1;
  }
}

}  // namespace

Status GltfConverter::convertMaterials() {
  scene_.materials.resize(m_.materials.size());
  for (std::size_t i = 0; i < m_.materials.size(); ++i)
    if (Status s = convertMaterial(i, scene_.materials[i]); !s.isOk()) return s;
  return Status::ok();
}

PbrInput GltfConverter::pbrInput(const tg::Material& g, const std::string& who) {
  const auto& pbr = g.pbrMetallicRoughness;
  PbrInput in;
  if (pbr.baseColorFactor.size() == 4) {
    in.baseColor = gltfVec3(pbr.baseColorFactor, {1, 1, 1});
    in.alpha = static_cast<float>(pbr.baseColorFactor[3]);
  }
  in.metallic = static_cast<float>(pbr.metallicFactor);
  in.roughness = static_cast<float>(pbr.roughnessFactor);
  const tg::Value* emissive = extension(g, "KHR_materials_emissive_strength");
  const float strength = emissive ? static_cast<float>(gltfNumber(*emissive, "emissiveStrength", 1)) : 1.0f;
  in.emissive = gltfVec3(g.emissiveFactor, {0, 0, 0}) * strength;
  if (const tg::Value* t = extension(g, "KHR_materials_transmission")) {
    in.transmission = static_cast<float>(gltfNumber(*t, "transmissionFactor", 0));
    if (t->Has("transmissionTexture")) warn(who + ": transmissionTexture ignored (factor used)");
  }
  if (const tg::Value* t = extension(g, "KHR_materials_ior"))
    in.ior = std::max(1.0f, static_cast<float>(gltfNumber(*t, "ior", 1.5)));
  return in;
}

Status GltfConverter::convertMaterial(std::size_t index, Material& out) {
  const tg::Material& g = m_.materials[index];
  const std::string who = "material " + std::to_string(index);
  out.name = g.name;
  const PbrInput in = pbrInput(g, who);
  applyMetallicRoughness(in, out);
  out.thinWalled = extension(g, "KHR_materials_volume") == nullptr;
  const auto& pbr = g.pbrMetallicRoughness;
  if (Status s = textureRef(who, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, out.diffuseTexture); !s.isOk())
    return s;
  if (Status s = textureRef(who, g.emissiveTexture.index, g.emissiveTexture.texCoord, out.luminanceTexture); !s.isOk())
    return s;
  if (const tg::Value* sg = extension(g, "KHR_materials_pbrSpecularGlossiness"))
    if (Status s = applySpecularGlossiness(who, *sg, out); !s.isOk()) return s;
  if (extension(g, "KHR_materials_unlit")) {
    // Unlit: the base colour is the final colour, so it becomes luminance.
    out.luminance = in.baseColor;
    out.luminanceTexture = out.diffuseTexture;
    out.diffuse = out.ambient = out.specular = out.reflectivity = out.refraction = {0, 0, 0};
  }
  applyAlphaMode(g, out);
  out.twoSided = g.doubleSided;
  if (g.normalTexture.index >= 0) warn(who + ": normal map ignored");
  return Status::ok();
}

// Specular-glossiness is already close to Phong: diffuse and specular colours as given.
Status GltfConverter::applySpecularGlossiness(const std::string& who, const tg::Value& o, Material& out) {
  Vec3 diffuse{1, 1, 1}, specular{1, 1, 1};
  float alpha = 1;
  if (o.Has("diffuseFactor") && o.Get("diffuseFactor").ArrayLen() == 4) {
    const tg::Value& d = o.Get("diffuseFactor");
    diffuse = colourOf(d);
    alpha = static_cast<float>(d.Get(3).GetNumberAsDouble());
  }
  if (o.Has("specularFactor") && o.Get("specularFactor").ArrayLen() == 3) specular = colourOf(o.Get("specularFactor"));
  const float gloss = std::clamp(static_cast<float>(gltfNumber(o, "glossinessFactor", 1)), 0.0f, 1.0f);
  out.diffuse = out.ambient = diffuse;
  out.specular = specular;
  out.phongExponent = phongExponentFromRoughness(1 - gloss);
  out.reflectivity = specular * (gloss * gloss);
  out.opacity = std::clamp(alpha, 0.0f, 1.0f);
  if (o.Has("diffuseTexture") && o.Get("diffuseTexture").Has("index")) {
    const tg::Value& dt = o.Get("diffuseTexture");
    out.diffuseTexture = {};
    return textureRef(who, dt.Get("index").GetNumberAsInt(), static_cast<int>(gltfNumber(dt, "texCoord", 0)),
                      out.diffuseTexture);
  }
  return Status::ok();
}

Status GltfConverter::textureRef(const std::string& who, int textureIndex, int texCoord, TextureRef& out) {
  if (textureIndex < 0) return Status::ok();
  if (static_cast<std::size_t>(textureIndex) >= m_.textures.size())
    return Status::corrupt(who + ": texture " + std::to_string(textureIndex) + " does not exist");
  const int image = m_.textures[static_cast<std::size_t>(textureIndex)].source;
  if (image < 0) return Status::ok();  // only an extension source (e.g. WebP/KTX2): no texture
  if (static_cast<std::size_t>(image) >= m_.images.size())
    return Status::corrupt(who + ": image " + std::to_string(image) + " does not exist");
  if (texCoord != 0) warn("TEXCOORD_" + std::to_string(texCoord) + " used by a texture; set 0 is used instead");
  auto it = imageToTexture_.find(image);
  if (it == imageToTexture_.end()) {
    Result<Texture> t = textureOf(image);
    if (!t.ok()) return t.status();
    it = imageToTexture_.emplace(image, static_cast<std::int32_t>(scene_.textures.size())).first;
    scene_.textures.push_back(std::move(t).value());
  }
  out.texture = it->second;
  out.uvSet = static_cast<std::uint32_t>(std::max(texCoord, 0));
  return Status::ok();
}

// Image `image` (checked) as a texture: a file beside the scene, or encoded bytes from a
// bufferView or a data URI (decoded later by the texture system).
Result<Texture> GltfConverter::textureOf(int image) {
  const tg::Image& img = m_.images[static_cast<std::size_t>(image)];
  Texture t;
  t.name = !img.name.empty() ? img.name : (!img.uri.empty() ? img.uri : "image " + std::to_string(image));
  t.mimeType = img.mimeType;
  if (!img.uri.empty()) {
    t.path = dir_ / fs::path(percentDecode(img.uri));
    std::error_code ec;
    if (!fs::exists(t.path, ec)) warn("texture file " + t.path.string() + " not found");
  } else if (img.bufferView >= 0) {
    const unsigned char* data = nullptr;
    std::size_t size = 0;
    if (Status s = bufferViewBytes(m_, img.bufferView, data, size); !s.isOk())
      return s.withContext("image " + std::to_string(image));
    t.encoded.assign(data, data + size);
  } else {
    t.encoded = img.image;
  }
  if (t.path.empty() && t.encoded.empty()) return Status::corrupt("image " + std::to_string(image) + ": no data");
  return t;
}

std::uint32_t GltfConverter::defaultMaterial() {
  if (defaultMaterial_ < 0) {
    // glTF's default material: white, metallic 1, roughness 1.
    Material d;
    d.name = "glTF default";
    applyMetallicRoughness(PbrInput{}, d);
    defaultMaterial_ = static_cast<std::int32_t>(scene_.materials.size());
    scene_.materials.push_back(d);
  }
  return static_cast<std::uint32_t>(defaultMaterial_);
}

}  // namespace slabfarm::scene_import
