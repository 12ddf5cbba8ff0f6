// Checks and helpers shared by the glTF and Assimp importers (scene_import.h).
#include "scene_import.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace slabfarm::scene_import {

Status validateScene(Scene& scene) {
  const std::size_t nodeCount = scene.nodes.size();
  for (std::size_t n = 0; n < nodeCount; ++n) {
    const Node& node = scene.nodes[n];
    if (node.parent >= static_cast<std::int64_t>(nodeCount))
      return Status::corrupt("node " + std::to_string(n) + ": parent out of range");
    for (std::uint32_t m : node.meshes)
      if (m >= scene.meshes.size())
        return Status::corrupt("node " + std::to_string(n) + ": mesh " + std::to_string(m) + " out of range");
    // A walk up longer than the node count means a cycle.
    std::size_t steps = 0;
    for (std::int32_t p = node.parent; p >= 0; p = scene.nodes[static_cast<std::size_t>(p)].parent)
      if (++steps > nodeCount) return Status::corrupt("node " + std::to_string(n) + ": the node tree has a cycle");
    scene.nodes[n].objectId = static_cast<std::uint32_t>(n + 1);
  }
  if (scene.materials.empty()) {
    Material d;
    d.name = "default";
    scene.materials.push_back(d);
  }
  std::size_t triangles = 0;
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    Mesh& mesh = scene.meshes[m];
    const std::string where = "mesh " + std::to_string(m) + (mesh.name.empty() ? "" : " '" + mesh.name + "'");
    if (mesh.indices.size() % 3 != 0) return Status::corrupt(where + ": index count not a multiple of 3");
    for (std::uint32_t i : mesh.indices)
      if (i >= mesh.positions.size())
        return Status::corrupt(where + ": vertex index " + std::to_string(i) + " out of range (" +
                               std::to_string(mesh.positions.size()) + " vertices)");
    for (std::size_t v = 0; v < mesh.positions.size(); ++v)
      if (!isFinite(mesh.positions[v])) return Status::corrupt(where + ": vertex " + std::to_string(v) + " is not finite");
    if (mesh.normals.size() != mesh.positions.size()) makeFlatNormals(mesh);
    sanitizeNormals(mesh);
    if (!mesh.uvs.empty() && mesh.uvs.size() != mesh.positions.size()) mesh.uvs.clear();
    for (Vec2& uv : mesh.uvs)
      if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = {};
    if (mesh.material >= scene.materials.size()) mesh.material = 0;
    triangles += mesh.triangleCount();
  }
  for (const Camera& c : scene.cameras)
    if (c.node >= nodeCount) return Status::corrupt("camera '" + c.name + "': node out of range");
  for (const Light& l : scene.lights)
    if (l.node >= nodeCount) return Status::corrupt("light '" + l.name + "': node out of range");
  for (Material& mat : scene.materials)
    for (TextureRef* t : {&mat.diffuseTexture, &mat.luminanceTexture})
      if (t->texture >= static_cast<std::int64_t>(scene.textures.size())) t->texture = -1;
  for (std::size_t a = 0; a < scene.animations.size(); ++a)
    for (const AnimChannel& c : scene.animations[a].channels) {
      const std::size_t stride = c.interpolation == Interpolation::kCubicSpline ? 3 : 1;
      if (c.node >= nodeCount || c.values.size() != c.times.size() * stride || c.times.empty())
        return Status::corrupt("animation " + std::to_string(a) + ": a channel has a bad node or key count");
      for (std::size_t k = 1; k < c.times.size(); ++k)
        if (!(c.times[k] >= c.times[k - 1]))
          return Status::corrupt("animation " + std::to_string(a) + ": key times not increasing");
    }
  if (triangles == 0) {
    const bool skipped = std::find(scene.warnings.begin(), scene.warnings.end(), "points and lines are not rendered") !=
                         scene.warnings.end();
    return Status::unsupported(std::string("no triangles to render") + (skipped ? " (points and lines are not rendered)" : ""));
  }
  return Status::ok();
}

void makeFlatNormals(Mesh& mesh) {
  Mesh flat;
  flat.name = mesh.name;
  flat.material = mesh.material;
  const bool uv = mesh.uvs.size() == mesh.positions.size();
  const std::size_t corners = mesh.indices.size() / 3 * 3;
  flat.positions.reserve(corners);
  flat.normals.reserve(corners);
  flat.indices.reserve(corners);
  for (std::size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const Vec3 a = mesh.positions[mesh.indices[i]], b = mesh.positions[mesh.indices[i + 1]],
               c = mesh.positions[mesh.indices[i + 2]];
    Vec3 n = normalize(cross(b - a, c - a));
    if (!(length(n) > 0.5f)) n = {0, 0, 1};
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t src = mesh.indices[i + static_cast<std::size_t>(k)];
      flat.indices.push_back(static_cast<std::uint32_t>(flat.positions.size()));
      flat.positions.push_back(mesh.positions[src]);
      flat.normals.push_back(n);
      if (uv) flat.uvs.push_back(mesh.uvs[src]);
    }
  }
  mesh = std::move(flat);
}

void sanitizeNormals(Mesh& mesh) {
  for (Vec3& n : mesh.normals) {
    n = normalize(n);
    if (!isFinite(n) || !(length(n) > 0.5f)) n = {0, 0, 1};
  }
}

float phongExponentFromRoughness(float roughness) {
  const float r = std::clamp(roughness, 0.0f, 1.0f);
  const float alpha = std::max(r * r, 1e-2f);  // alpha 0.01 -> n = 19998, capped below
  return std::clamp(2.0f / (alpha * alpha) - 2.0f, 1.0f, 10000.0f);
}

void applyMetallicRoughness(const PbrInput& in, Material& out) {
  const float m = std::clamp(in.metallic, 0.0f, 1.0f);
  const float r = std::clamp(in.roughness, 0.0f, 1.0f);
  const float tr = std::clamp(in.transmission, 0.0f, 1.0f);
  const float f = (in.ior - 1) / (in.ior + 1);
  const float f0 = f * f;  // 0.04 at ior 1.5
  const Vec3 specular = Vec3{f0, f0, f0} * (1 - m) + in.baseColor * m;
  const float gloss = (1 - r) * (1 - r);
  out.diffuse = in.baseColor * ((1 - m) * (1 - tr));
  out.ambient = out.diffuse;
  out.specular = specular;
  out.phongExponent = phongExponentFromRoughness(r);
  out.reflectivity = specular * gloss;
  out.refraction = in.baseColor * ((1 - m) * tr);
  out.ior = in.ior;
  out.luminance = in.emissive;
  out.opacity = std::clamp(in.alpha, 0.0f, 1.0f);
}

}  // namespace slabfarm::scene_import
