// glTF meshes -> Scene meshes: triangle primitives (lists, strips and fans as triangle lists),
// positions, normals and the first UV set; each glTF mesh converted once and shared by the
// nodes that use it.
#include "scene_gltf_accessor.h"
#include "scene_gltf_converter.h"

namespace slabfarm::scene_import {
namespace {

namespace tg = tinygltf;

int attribute(const tg::Primitive& p, const char* name) {
  auto it = p.attributes.find(name);
  return it == p.attributes.end() ? -1 : it->second;
}

// Strips alternate their winding; fans turn around their first vertex.
void triangulate(const std::vector<std::uint32_t>& idx, int mode, std::vector<std::uint32_t>& out) {
  for (std::size_t i = 2; i < idx.size(); ++i) {
    if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      out.insert(out.end(), {idx[0], idx[i - 1], idx[i]});
    } else if ((i & 1) == 0) {
      out.insert(out.end(), {idx[i - 2], idx[i - 1], idx[i]});
    } else {
      out.insert(out.end(), {idx[i - 1], idx[i - 2], idx[i]});
    }
  }
}

}  // namespace

// The scene meshes of glTF mesh `index`, converted once and shared by every node using it.
Result<std::vector<std::uint32_t>> GltfConverter::meshInstances(int index) {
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

Status GltfConverter::convertPrimitive(std::size_t meshIndex, std::size_t primIndex, Mesh& out, bool& skipped) {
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
  if (Status s = readVertices(p, who, out); !s.isOk()) return s;
  if (Status s = readTriangles(p, mode, who, out); !s.isOk()) return s;
  if (!p.targets.empty()) warn("morph targets ignored (base shape used)");
  if (p.material >= 0 && static_cast<std::size_t>(p.material) >= m_.materials.size())
    return Status::corrupt(who + ": material " + std::to_string(p.material) + " does not exist");
  out.material = p.material >= 0 ? static_cast<std::uint32_t>(p.material) : defaultMaterial();
  out.name = m_.meshes[meshIndex].name;
  if (m_.meshes[meshIndex].primitives.size() > 1) out.name += "#" + std::to_string(primIndex);
  return Status::ok();
}

// POSITION, and NORMAL and TEXCOORD_0 when present (each as many as the positions).
Status GltfConverter::readVertices(const tg::Primitive& p, const std::string& who, Mesh& out) {
  const int pos = attribute(p, "POSITION");
  if (pos < 0) return Status::corrupt(who + ": no POSITION attribute");
  std::vector<double> v;
  if (Status s = readAccessorAs(m_, pos, 3, v); !s.isOk()) return s.withContext(who);
  const std::size_t count = v.size() / 3;
  out.positions.resize(count);
  for (std::size_t i = 0; i < count; ++i)
    out.positions[i] = {static_cast<float>(v[3 * i]), static_cast<float>(v[3 * i + 1]), static_cast<float>(v[3 * i + 2])};
  if (const int nrm = attribute(p, "NORMAL"); nrm >= 0) {
    if (Status s = readAccessorAs(m_, nrm, 3, v); !s.isOk()) return s.withContext(who);
    if (v.size() / 3 != count) return Status::corrupt(who + ": NORMAL count differs from POSITION count");
    out.normals.resize(count);
    for (std::size_t i = 0; i < count; ++i)
      out.normals[i] = {static_cast<float>(v[3 * i]), static_cast<float>(v[3 * i + 1]), static_cast<float>(v[3 * i + 2])};
  }
  if (const int uv = attribute(p, "TEXCOORD_0"); uv >= 0) {
    if (Status s = readAccessorAs(m_, uv, 2, v); !s.isOk()) return s.withContext(who);
    if (v.size() / 2 != count) return Status::corrupt(who + ": TEXCOORD_0 count differs from POSITION count");
    out.uvs.resize(count);
    for (std::size_t i = 0; i < count; ++i) out.uvs[i] = {static_cast<float>(v[2 * i]), static_cast<float>(v[2 * i + 1])};
  }
  return Status::ok();
}

// The indices (or 0..count-1 without them), each checked against the vertex count, as a
// triangle list.
Status GltfConverter::readTriangles(const tg::Primitive& p, int mode, const std::string& who, Mesh& out) {
  const std::size_t count = out.positions.size();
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
    triangulate(idx, mode, out.indices);
  }
  return Status::ok();
}

}  // namespace slabfarm::scene_import
