// glTF 2.0 (.gltf, .glb) -> Scene through tinygltf 2.7: the node tree of the default scene,
// triangle primitives, cameras, KHR_lights_punctual, materials mapped to EIAS Phong
// (docs/scene-import.md), textures kept as paths or encoded bytes, TRS animation with its
// interpolation mode. Every index from the file is checked before use.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "scene_gltf_accessor.h"
#include "scene_import.h"
#include "scene_tinygltf.h"

namespace slabfarm::scene_import {
namespace {

namespace tg = tinygltf;
namespace fs = std::filesystem;

constexpr float kPi = 3.14159265358979f;

// Extensions whose meaning we honour; a file requiring any other one is refused.
const std::set<std::string> kSupportedExtensions = {
    "KHR_lights_punctual",  "KHR_materials_emissive_strength", "KHR_materials_transmission",
    "KHR_materials_ior",    "KHR_materials_volume",            "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_unlit",  "KHR_mesh_quantization"};

// tinygltf image callback: keeps data-URI images as their encoded bytes. BufferView images are
// copied later, after their range is checked (tinygltf hands us an unchecked pointer).
bool keepEncoded(tg::Image* image, const int, std::string*, std::string*, int, int, const unsigned char* bytes, int size,
                 void*) {
  if (image->bufferView < 0 && bytes != nullptr && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

std::string percentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out.push_back(static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

double number(const tg::Value& obj, const char* key, double fallback) {
  if (!obj.IsObject() || !obj.Has(key)) return fallback;
  const tg::Value& v = obj.Get(key);
  return v.IsNumber() ? v.GetNumberAsDouble() : fallback;
}

Vec3 vec3Of(const std::vector<double>& v, Vec3 fallback) {
  return v.size() >= 3 ? Vec3{static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])} : fallback;
}

class GltfConverter {
 public:
  GltfConverter(const tg::Model& model, fs::path dir) : m_(model), dir_(std::move(dir)) {}

  Result<Scene> run() {
    for (const std::string& e : m_.extensionsRequired)
      if (!kSupportedExtensions.count(e)) return Status::unsupported("required extension " + e + " is not supported");
    for (const std::string& e : m_.extensionsUsed)
      if (!kSupportedExtensions.count(e)) warn("extension " + e + " ignored");
    if (Status s = convertMaterials(); !s.isOk()) return s;
    if (Status s = convertNodes(); !s.isOk()) return s;
    if (Status s = convertAnimations(); !s.isOk()) return s;
    if (Status s = convertSceneExtras(); !s.isOk()) return s;
    return std::move(scene_);
  }

 private:
  void warn(const std::string& w) {
    if (std::find(scene_.warnings.begin(), scene_.warnings.end(), w) == scene_.warnings.end()) scene_.warnings.push_back(w);
  }

  // --- textures and materials -------------------------------------------------------------

  Status textureRef(const std::string& who, int textureIndex, int texCoord, TextureRef& out) {
    if (textureIndex < 0) return Status::ok();
    if (static_cast<std::size_t>(textureIndex) >= m_.textures.size())
      return Status::corrupt(who + ": texture " + std::to_string(textureIndex) + " does not exist");
    const int image = m_.textures[static_cast<std::size_t>(textureIndex)].source;
    if (image < 0) return Status::ok();  // only an extension source (e.g. WebP/KTX2): no texture
    if (static_cast<std::size_t>(image) >= m_.images.size())
      return Status::corrupt(who + ": image " + std::to_string(image) + " does not exist");
    if (texCoord != 0) warn("TEXCOORD_" + std::to_string(texCoord) + " used by a texture; set 0 is used instead");
    auto [it, fresh] = imageToTexture_.try_emplace(image, static_cast<std::int32_t>(scene_.textures.size()));
    if (fresh) {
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
      scene_.textures.push_back(std::move(t));
    }
    out.texture = it->second;
    out.uvSet = static_cast<std::uint32_t>(std::max(texCoord, 0));
    return Status::ok();
  }

  Status convertMaterial(std::size_t index, Material& out) {
    const tg::Material& g = m_.materials[index];
    const std::string who = "material " + std::to_string(index);
    out.name = g.name;
    const auto& pbr = g.pbrMetallicRoughness;
    PbrInput in;
    if (pbr.baseColorFactor.size() == 4) {
      in.baseColor = vec3Of(pbr.baseColorFactor, {1, 1, 1});
      in.alpha = static_cast<float>(pbr.baseColorFactor[3]);
    }
    in.metallic = static_cast<float>(pbr.metallicFactor);
    in.roughness = static_cast<float>(pbr.roughnessFactor);
    const auto ext = [&](const char* name) -> const tg::Value* {
      auto it = g.extensions.find(name);
      return it == g.extensions.end() ? nullptr : &it->second;
    };
    const float strength = ext("KHR_materials_emissive_strength")
                               ? static_cast<float>(number(*ext("KHR_materials_emissive_strength"), "emissiveStrength", 1))
                               : 1.0f;
    in.emissive = vec3Of(g.emissiveFactor, {0, 0, 0}) * strength;
    if (const tg::Value* t = ext("KHR_materials_transmission")) {
      in.transmission = static_cast<float>(number(*t, "transmissionFactor", 0));
      if (t->Has("transmissionTexture")) warn(who + ": transmissionTexture ignored (factor used)");
    }
    if (const tg::Value* t = ext("KHR_materials_ior")) in.ior = std::max(1.0f, static_cast<float>(number(*t, "ior", 1.5)));
    applyMetallicRoughness(in, out);
    out.thinWalled = ext("KHR_materials_volume") == nullptr;
    if (Status s = textureRef(who, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, out.diffuseTexture); !s.isOk())
      return s;
    if (Status s = textureRef(who, g.emissiveTexture.index, g.emissiveTexture.texCoord, out.luminanceTexture); !s.isOk())
      return s;
    if (const tg::Value* sg = ext("KHR_materials_pbrSpecularGlossiness")) {
      // Specular-glossiness is already close to Phong: diffuse and specular colours as given.
      const tg::Value& o = *sg;
      Vec3 diffuse{1, 1, 1}, specular{1, 1, 1};
      float alpha = 1;
      if (o.Has("diffuseFactor") && o.Get("diffuseFactor").ArrayLen() == 4) {
        const tg::Value& d = o.Get("diffuseFactor");
        diffuse = {static_cast<float>(d.Get(0).GetNumberAsDouble()), static_cast<float>(d.Get(1).GetNumberAsDouble()),
                   static_cast<float>(d.Get(2).GetNumberAsDouble())};
        alpha = static_cast<float>(d.Get(3).GetNumberAsDouble());
      }
      if (o.Has("specularFactor") && o.Get("specularFactor").ArrayLen() == 3) {
        const tg::Value& sp = o.Get("specularFactor");
        specular = {static_cast<float>(sp.Get(0).GetNumberAsDouble()), static_cast<float>(sp.Get(1).GetNumberAsDouble()),
                    static_cast<float>(sp.Get(2).GetNumberAsDouble())};
      }
      const float gloss = std::clamp(static_cast<float>(number(o, "glossinessFactor", 1)), 0.0f, 1.0f);
      out.diffuse = out.ambient = diffuse;
      out.specular = specular;
      out.phongExponent = phongExponentFromRoughness(1 - gloss);
      out.reflectivity = specular * (gloss * gloss);
      out.opacity = std::clamp(alpha, 0.0f, 1.0f);
      if (o.Has("diffuseTexture") && o.Get("diffuseTexture").Has("index")) {
        const tg::Value& dt = o.Get("diffuseTexture");
        out.diffuseTexture = {};
        if (Status s = textureRef(who, dt.Get("index").GetNumberAsInt(), static_cast<int>(number(dt, "texCoord", 0)),
                                  out.diffuseTexture);
            !s.isOk())
          return s;
      }
    }
    if (ext("KHR_materials_unlit")) {
      // Unlit: the base colour is the final colour, so it becomes luminance.
      out.luminance = in.baseColor;
      out.luminanceTexture = out.diffuseTexture;
      out.diffuse = out.ambient = out.specular = out.reflectivity = out.refraction = {0, 0, 0};
    }
    if (g.alphaMode == "MASK") {
      out.alphaMode = AlphaMode::kMask;
      out.alphaCutoff = static_cast<float>(g.alphaCutoff);
    } else if (g.alphaMode == "BLEND") {
      out.alphaMode = AlphaMode::kBlend;
    } else {
      out.alphaMode = AlphaMode::kOpaque;
      out.opacity = 1;
    }
    out.twoSided = g.doubleSided;
    if (g.normalTexture.index >= 0) warn(who + ": normal map ignored");
    return Status::ok();
  }

  Status convertMaterials() {
    scene_.materials.resize(m_.materials.size());
    for (std::size_t i = 0; i < m_.materials.size(); ++i)
      if (Status s = convertMaterial(i, scene_.materials[i]); !s.isOk()) return s;
    return Status::ok();
  }

  std::uint32_t defaultMaterial() {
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

  // --- meshes -----------------------------------------------------------------------------

  Status convertPrimitive(std::size_t meshIndex, std::size_t primIndex, Mesh& out, bool& skipped) {
    const tg::Primitive& p = m_.meshes[meshIndex].primitives[primIndex];
    const std::string who = "mesh " + std::to_string(meshIndex) + " primitive " + std::to_string(primIndex);
    const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
    skipped = false;
    if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN) return Status::corrupt(who + ": unknown mode " + std::to_string(mode));
      warn("points and lines are not rendered");
      skipped = true;
      return Status::ok();
    }
    if (p.extensions.count("KHR_draco_mesh_compression"))
      return Status::unsupported(who + ": Draco compression is not supported");
    const auto attr = [&](const char* name) {
      auto it = p.attributes.find(name);
      return it == p.attributes.end() ? -1 : it->second;
    };
    const int pos = attr("POSITION");
    if (pos < 0) return Status::corrupt(who + ": no POSITION attribute");
    std::vector<double> v;
    if (Status s = readAccessorAs(m_, pos, 3, v); !s.isOk()) return s.withContext(who);
    const std::size_t count = v.size() / 3;
    out.positions.resize(count);
    for (std::size_t i = 0; i < count; ++i)
      out.positions[i] = {static_cast<float>(v[3 * i]), static_cast<float>(v[3 * i + 1]), static_cast<float>(v[3 * i + 2])};
    if (const int nrm = attr("NORMAL"); nrm >= 0) {
      if (Status s = readAccessorAs(m_, nrm, 3, v); !s.isOk()) return s.withContext(who);
      if (v.size() / 3 != count) return Status::corrupt(who + ": NORMAL count differs from POSITION count");
      out.normals.resize(count);
      for (std::size_t i = 0; i < count; ++i)
        out.normals[i] = {static_cast<float>(v[3 * i]), static_cast<float>(v[3 * i + 1]), static_cast<float>(v[3 * i + 2])};
    }
    if (const int uv = attr("TEXCOORD_0"); uv >= 0) {
      if (Status s = readAccessorAs(m_, uv, 2, v); !s.isOk()) return s.withContext(who);
      if (v.size() / 2 != count) return Status::corrupt(who + ": TEXCOORD_0 count differs from POSITION count");
      out.uvs.resize(count);
      for (std::size_t i = 0; i < count; ++i) out.uvs[i] = {static_cast<float>(v[2 * i]), static_cast<float>(v[2 * i + 1])};
    }
    std::vector<std::uint32_t> idx;
    if (p.indices >= 0) {
      if (Status s = readIndices(m_, p.indices, idx); !s.isOk()) return s.withContext(who);
      for (std::uint32_t i : idx)
        if (i >= count)
          return Status::corrupt(who + ": index " + std::to_string(i) + " out of range (" + std::to_string(count) + " vertices)");
    } else {
      idx.resize(count);
      for (std::size_t i = 0; i < count; ++i) idx[i] = static_cast<std::uint32_t>(i);
    }
    if (mode == TINYGLTF_MODE_TRIANGLES) {
      idx.resize(idx.size() / 3 * 3);
      out.indices = std::move(idx);
    } else {
      for (std::size_t i = 2; i < idx.size(); ++i) {
        if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
          out.indices.insert(out.indices.end(), {idx[0], idx[i - 1], idx[i]});
        } else if ((i & 1) == 0) {  // strips alternate winding
          out.indices.insert(out.indices.end(), {idx[i - 2], idx[i - 1], idx[i]});
        } else {
          out.indices.insert(out.indices.end(), {idx[i - 1], idx[i - 2], idx[i]});
        }
      }
    }
    if (!p.targets.empty()) warn("morph targets ignored (base shape used)");
    if (p.material >= 0 && static_cast<std::size_t>(p.material) >= m_.materials.size())
      return Status::corrupt(who + ": material " + std::to_string(p.material) + " does not exist");
    out.material = p.material >= 0 ? static_cast<std::uint32_t>(p.material) : defaultMaterial();
    out.name = m_.meshes[meshIndex].name;
    if (m_.meshes[meshIndex].primitives.size() > 1) out.name += "#" + std::to_string(primIndex);
    return Status::ok();
  }

  // The scene meshes of glTF mesh `index`, converted once and shared by every node using it.
  Result<std::vector<std::uint32_t>> meshInstances(int index) {
    if (index < 0 || static_cast<std::size_t>(index) >= m_.meshes.size())
      return Status::corrupt("mesh " + std::to_string(index) + " does not exist");
    auto it = meshMap_.find(index);
    if (it != meshMap_.end()) return it->second;
    std::vector<std::uint32_t> ids;
    for (std::size_t p = 0; p < m_.meshes[static_cast<std::size_t>(index)].primitives.size(); ++p) {
      Mesh mesh;
      bool skipped = false;
      if (Status s = convertPrimitive(static_cast<std::size_t>(index), p, mesh, skipped); !s.isOk()) return s;
      if (skipped || mesh.indices.empty()) continue;
      ids.push_back(static_cast<std::uint32_t>(scene_.meshes.size()));
      scene_.meshes.push_back(std::move(mesh));
    }
    meshMap_.emplace(index, ids);
    return ids;
  }

  // --- nodes, cameras, lights ----------------------------------------------------------------

  Status setLocal(const tg::Node& g, const std::string& who, Node& n) {
    if (g.matrix.size() == 16) {
      Mat4 m;
      for (int i = 0; i < 16; ++i) m.m[i] = static_cast<float>(g.matrix[static_cast<std::size_t>(i)]);
      if (!decomposeTrs(m, n.translation, n.rotation, n.scale)) {
        n.useMatrix = true;
        n.matrix = m;
      }
      return Status::ok();
    }
    if (!g.matrix.empty()) return Status::corrupt(who + ": matrix must have 16 numbers");
    if (g.translation.size() == 3) n.translation = vec3Of(g.translation, {});
    else if (!g.translation.empty()) return Status::corrupt(who + ": translation must have 3 numbers");
    if (g.scale.size() == 3) n.scale = vec3Of(g.scale, {1, 1, 1});
    else if (!g.scale.empty()) return Status::corrupt(who + ": scale must have 3 numbers");
    if (g.rotation.size() == 4)
      n.rotation = normalize(Quat{static_cast<float>(g.rotation[0]), static_cast<float>(g.rotation[1]),
                                  static_cast<float>(g.rotation[2]), static_cast<float>(g.rotation[3])});
    else if (!g.rotation.empty()) return Status::corrupt(who + ": rotation must have 4 numbers");
    return Status::ok();
  }

  Status addCamera(const tg::Node& g, const std::string& who, std::uint32_t node) {
    if (static_cast<std::size_t>(g.camera) >= m_.cameras.size())
      return Status::corrupt(who + ": camera " + std::to_string(g.camera) + " does not exist");
    const tg::Camera& c = m_.cameras[static_cast<std::size_t>(g.camera)];
    const std::string cwho = "camera " + std::to_string(g.camera);
    Camera cam;
    cam.name = c.name.empty() ? cwho : c.name;
    cam.node = node;
    if (c.type == "perspective") {
      const auto& p = c.perspective;
      if (!(p.yfov > 0 && p.yfov < kPi)) return Status::corrupt(cwho + ": yfov must be in (0, pi)");
      cam.yfov = static_cast<float>(p.yfov);
      cam.aspect = p.aspectRatio > 0 ? static_cast<float>(p.aspectRatio) : 0;
      cam.znear = p.znear > 0 ? static_cast<float>(p.znear) : 1e-3f;
      cam.zfar = p.zfar > p.znear ? static_cast<float>(p.zfar) : std::numeric_limits<float>::infinity();
    } else if (c.type == "orthographic") {
      const auto& o = c.orthographic;
      if (o.xmag == 0 || o.ymag == 0) return Status::corrupt(cwho + ": xmag and ymag must not be zero");
      cam.projection = Projection::kOrthographic;
      cam.xmag = std::fabs(static_cast<float>(o.xmag));
      cam.ymag = std::fabs(static_cast<float>(o.ymag));
      cam.aspect = cam.xmag / cam.ymag;
      cam.znear = std::max(0.0f, static_cast<float>(o.znear));
      cam.zfar = o.zfar > o.znear ? static_cast<float>(o.zfar) : std::numeric_limits<float>::infinity();
    } else {
      return Status::corrupt(cwho + ": unknown type '" + c.type + "'");
    }
    scene_.cameras.push_back(cam);
    return Status::ok();
  }

  Status addLight(const tg::Value& ext, const std::string& who, std::uint32_t node) {
    if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsNumber())
      return Status::corrupt(who + ": KHR_lights_punctual without a light index");
    const int index = ext.Get("light").GetNumberAsInt();
    if (index < 0 || static_cast<std::size_t>(index) >= m_.lights.size())
      return Status::corrupt(who + ": light " + std::to_string(index) + " does not exist");
    const tg::Light& l = m_.lights[static_cast<std::size_t>(index)];
    const std::string lwho = "light " + std::to_string(index);
    Light out;
    out.name = l.name.empty() ? lwho : l.name;
    out.node = node;
    out.color = vec3Of(l.color, {1, 1, 1});
    out.intensity = static_cast<float>(l.intensity);
    out.range = l.range > 0 ? static_cast<float>(l.range) : 0;
    if (l.type == "point") {
      out.type = LightType::kPoint;
    } else if (l.type == "spot") {
      out.type = LightType::kSpot;
      out.innerCone = static_cast<float>(l.spot.innerConeAngle);
      out.outerCone = static_cast<float>(l.spot.outerConeAngle);
      if (!(out.innerCone >= 0 && out.innerCone < out.outerCone && out.outerCone <= kPi / 2))
        return Status::corrupt(lwho + ": need 0 <= innerConeAngle < outerConeAngle <= pi/2");
    } else if (l.type == "directional") {
      out.type = LightType::kDirectional;
    } else {
      return Status::corrupt(lwho + ": unknown type '" + l.type + "'");
    }
    scene_.lights.push_back(out);
    return Status::ok();
  }

  // scenes[i].extras.slabfarm = {"fog": {...}, "ambient": [r, g, b], "environment": {...}}:
  // what glTF has no standard for (docs/scene-import.md §7).
  Status convertSceneExtras() {
    if (m_.scenes.empty()) return Status::ok();
    const int si = m_.defaultScene >= 0 ? m_.defaultScene : 0;
    const tg::Value& extras = m_.scenes[static_cast<std::size_t>(si)].extras;
    if (!extras.IsObject() || !extras.Has("slabfarm")) return Status::ok();
    const tg::Value& ours = extras.Get("slabfarm");
    const std::string who = "scene " + std::to_string(si) + " extras.slabfarm";
    if (!ours.IsObject()) return Status::corrupt(who + ": not an object");
    auto colour = [&](const tg::Value& v, const std::string& key, Vec3& out) -> Status {
      if (v.ArrayLen() != 3) return Status::corrupt(who + "." + key + ": not an array of 3 numbers");
      float c[3];
      for (int i = 0; i < 3; ++i) {
        const tg::Value& e = v.Get(i);
        if (!e.IsNumber() || !(e.GetNumberAsDouble() >= 0)) return Status::corrupt(who + "." + key + ": component " + std::to_string(i) + " not a number >= 0");
        c[i] = static_cast<float>(e.GetNumberAsDouble());
      }
      out = {c[0], c[1], c[2]};
      return Status::ok();
    };
    if (ours.Has("ambient"))
      if (Status st = colour(ours.Get("ambient"), "ambient", scene_.ambient); !st.isOk()) return st;
    if (ours.Has("fog")) {
      const tg::Value& f = ours.Get("fog");
      if (!f.IsObject()) return Status::corrupt(who + ".fog: not an object");
      const std::string mode = f.Has("mode") && f.Get("mode").IsString() ? f.Get("mode").Get<std::string>() : "exponential";
      if (mode == "exponential") scene_.fog.mode = FogMode::kExponential;
      else if (mode == "exponential2") scene_.fog.mode = FogMode::kExponential2;
      else if (mode == "linear") scene_.fog.mode = FogMode::kLinear;
      else if (mode == "none") scene_.fog.mode = FogMode::kNone;
      else return Status::corrupt(who + ".fog.mode '" + mode + "': not exponential, exponential2, linear or none");
      scene_.fog.density = static_cast<float>(number(f, "density", 0));
      scene_.fog.nearDistance = static_cast<float>(number(f, "near", 0));
      scene_.fog.farDistance = static_cast<float>(number(f, "far", 100));
      if (!(scene_.fog.density >= 0)) return Status::corrupt(who + ".fog.density: not a number >= 0");
      if (f.Has("color"))
        if (Status st = colour(f.Get("color"), "fog.color", scene_.fog.color); !st.isOk()) return st;
    }
    if (ours.Has("environment")) {
      const tg::Value& e = ours.Get("environment");
      if (!e.IsObject()) return Status::corrupt(who + ".environment: not an object");
      if (e.Has("color"))
        if (Status st = colour(e.Get("color"), "environment.color", scene_.environment.color); !st.isOk()) return st;
      scene_.environment.intensity = static_cast<float>(number(e, "intensity", 1));
      if (!(scene_.environment.intensity >= 0)) return Status::corrupt(who + ".environment.intensity: not a number >= 0");
    }
    return Status::ok();
  }

  Status convertNodes() {
    std::vector<int> roots;
    if (!m_.scenes.empty()) {
      const int s = m_.defaultScene >= 0 ? m_.defaultScene : 0;
      if (static_cast<std::size_t>(s) >= m_.scenes.size()) return Status::corrupt("scene " + std::to_string(s) + " does not exist");
      roots = m_.scenes[static_cast<std::size_t>(s)].nodes;
    } else {  // no scene: every node nobody lists as a child
      std::vector<char> isChild(m_.nodes.size(), 0);
      for (const tg::Node& n : m_.nodes)
        for (int c : n.children)
          if (c >= 0 && static_cast<std::size_t>(c) < isChild.size()) isChild[static_cast<std::size_t>(c)] = 1;
      for (std::size_t i = 0; i < m_.nodes.size(); ++i)
        if (!isChild[i]) roots.push_back(static_cast<int>(i));
    }
    nodeMap_.assign(m_.nodes.size(), -1);
    // Depth-first with an explicit stack: deep trees cannot overflow ours.
    std::vector<std::pair<int, std::int32_t>> stack;  // (glTF node, parent scene node)
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, -1});
    while (!stack.empty()) {
      const auto [gi, parent] = stack.back();
      stack.pop_back();
      const std::string who = "node " + std::to_string(gi);
      if (gi < 0 || static_cast<std::size_t>(gi) >= m_.nodes.size()) return Status::corrupt(who + " does not exist");
      if (nodeMap_[static_cast<std::size_t>(gi)] >= 0)
        return Status::corrupt(who + ": appears twice in the node tree (a cycle or a shared child)");
      const tg::Node& g = m_.nodes[static_cast<std::size_t>(gi)];
      const std::uint32_t id = static_cast<std::uint32_t>(scene_.nodes.size());
      nodeMap_[static_cast<std::size_t>(gi)] = static_cast<std::int32_t>(id);
      Node n;
      n.name = g.name.empty() ? who : g.name;
      n.parent = parent;
      if (Status s = setLocal(g, who, n); !s.isOk()) return s;
      if (g.mesh >= 0) {
        Result<std::vector<std::uint32_t>> ids = meshInstances(g.mesh);
        if (!ids.ok()) return ids.status();
        n.meshes = ids.value();
      }
      if (g.skin >= 0) warn("skins ignored (meshes shown in their bind pose)");
      scene_.nodes.push_back(n);
      if (parent >= 0) scene_.nodes[static_cast<std::size_t>(parent)].children.push_back(id);
      else scene_.roots.push_back(id);
      if (g.camera >= 0)
        if (Status s = addCamera(g, who, id); !s.isOk()) return s;
      if (auto it = g.extensions.find("KHR_lights_punctual"); it != g.extensions.end())
        if (Status s = addLight(it->second, who, id); !s.isOk()) return s;
      for (auto c = g.children.rbegin(); c != g.children.rend(); ++c) stack.push_back({*c, static_cast<std::int32_t>(id)});
    }
    return Status::ok();
  }

  // --- animation ----------------------------------------------------------------------------

  Status convertAnimations() {
    for (std::size_t a = 0; a < m_.animations.size(); ++a) {
      const tg::Animation& ga = m_.animations[a];
      const std::string who = "animation " + std::to_string(a);
      Animation anim;
      anim.name = ga.name;
      for (std::size_t c = 0; c < ga.channels.size(); ++c) {
        const tg::AnimationChannel& ch = ga.channels[c];
        const std::string cwho = who + " channel " + std::to_string(c);
        AnimChannel out;
        if (ch.target_path == "translation") out.path = AnimPath::kTranslation;
        else if (ch.target_path == "rotation") out.path = AnimPath::kRotation;
        else if (ch.target_path == "scale") out.path = AnimPath::kScale;
        else if (ch.target_path == "weights") {
          warn("morph weight animation ignored");
          continue;
        } else return Status::corrupt(cwho + ": unknown target path '" + ch.target_path + "'");
        if (ch.target_node < 0 || static_cast<std::size_t>(ch.target_node) >= m_.nodes.size())
          return Status::corrupt(cwho + ": target node " + std::to_string(ch.target_node) + " does not exist");
        const std::int32_t node = nodeMap_[static_cast<std::size_t>(ch.target_node)];
        if (node < 0) continue;  // a node outside the displayed scene
        out.node = static_cast<std::uint32_t>(node);
        if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= ga.samplers.size())
          return Status::corrupt(cwho + ": sampler " + std::to_string(ch.sampler) + " does not exist");
        const tg::AnimationSampler& s = ga.samplers[static_cast<std::size_t>(ch.sampler)];
        if (s.interpolation == "LINEAR" || s.interpolation.empty()) out.interpolation = Interpolation::kLinear;
        else if (s.interpolation == "STEP") out.interpolation = Interpolation::kStep;
        else if (s.interpolation == "CUBICSPLINE") out.interpolation = Interpolation::kCubicSpline;
        else return Status::corrupt(cwho + ": unknown interpolation '" + s.interpolation + "'");
        std::vector<double> in, values;
        if (Status st = readAccessorAs(m_, s.input, 1, in); !st.isOk()) return st.withContext(cwho);
        const int comps = out.path == AnimPath::kRotation ? 4 : 3;
        if (Status st = readAccessorAs(m_, s.output, comps, values); !st.isOk()) return st.withContext(cwho);
        const std::size_t stride = out.interpolation == Interpolation::kCubicSpline ? 3 : 1;
        if (in.empty() || values.size() != in.size() * stride * static_cast<std::size_t>(comps))
          return Status::corrupt(cwho + ": " + std::to_string(in.size()) + " key times but " +
                                 std::to_string(values.size() / static_cast<std::size_t>(comps)) + " output values");
        for (std::size_t k = 0; k < in.size(); ++k) {
          if (!std::isfinite(in[k]) || (k > 0 && in[k] < in[k - 1]))
            return Status::corrupt(cwho + ": key times must be finite and increasing");
          out.times.push_back(static_cast<float>(in[k]));
        }
        for (std::size_t k = 0; k < values.size(); k += static_cast<std::size_t>(comps))
          out.values.push_back({static_cast<float>(values[k]), static_cast<float>(values[k + 1]),
                                static_cast<float>(values[k + 2]), comps == 4 ? static_cast<float>(values[k + 3]) : 0.0f});
        anim.channels.push_back(std::move(out));
      }
      if (!anim.channels.empty()) scene_.animations.push_back(std::move(anim));
    }
    return Status::ok();
  }

  const tg::Model& m_;
  fs::path dir_;
  Scene scene_;
  std::map<int, std::int32_t> imageToTexture_;
  std::map<int, std::vector<std::uint32_t>> meshMap_;
  std::vector<std::int32_t> nodeMap_;  // glTF node -> scene node, -1 when not in the scene
  std::int32_t defaultMaterial_ = -1;
};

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
      if (!kSupportedExtensions.count(e)) return Status::unsupported("required extension " + e + " is not supported");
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
