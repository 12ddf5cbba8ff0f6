// glTF's node tree -> Scene nodes (the default scene's, or every node nobody lists as a child),
// with their local transforms, cameras and KHR_lights_punctual lights. A node reached twice (a
// cycle, a shared child) is refused.
#include <algorithm>
#include <cmath>
#include <limits>

#include "scene_gltf_converter.h"

namespace slabfarm::scene_import {
namespace {

namespace tg = tinygltf;

constexpr float kPi = 3.14159265358979f;

}  // namespace

Status GltfConverter::convertNodes() {
  Result<std::vector<int>> roots = rootNodes();
  if (!roots.ok()) return roots.status();
  nodeMap_.assign(m_.nodes.size(), -1);
  // Depth-first with an explicit stack: deep trees cannot overflow ours.
  std::vector<std::pair<int, std::int32_t>> stack;  // (glTF node, parent scene node)
  for (auto it = roots.value().rbegin(); it != roots.value().rend(); ++it) stack.push_back({*it, -1});
  while (!stack.empty()) {
    const auto [gi, parent] = stack.back();
    stack.pop_back();
    if (Status s = convertNode(gi, parent, stack); !s.isOk()) return s;
  }
  return Status::ok();
}

// The default scene's nodes; without a scene, every node nobody lists as a child.
Result<std::vector<int>> GltfConverter::rootNodes() const {
  std::vector<int> roots;
  if (!m_.scenes.empty()) {
    const int s = m_.defaultScene >= 0 ? m_.defaultScene : 0;
    if (static_cast<std::size_t>(s) >= m_.scenes.size()) return Status::corrupt("scene " + std::to_string(s) + " does not exist");
    return m_.scenes[static_cast<std::size_t>(s)].nodes;
  }
  std::vector<char> isChild(m_.nodes.size(), 0);
  for (const tg::Node& n : m_.nodes)
    for (int c : n.children)
      if (c >= 0 && static_cast<std::size_t>(c) < isChild.size()) isChild[static_cast<std::size_t>(c)] = 1;
  for (std::size_t i = 0; i < m_.nodes.size(); ++i)
    if (!isChild[i]) roots.push_back(static_cast<int>(i));
  return roots;
}

// glTF node `gi` as a scene node under `parent` (-1: a root); its children go on the stack.
Status GltfConverter::convertNode(int gi, std::int32_t parent, std::vector<std::pair<int, std::int32_t>>& stack) {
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
  return Status::ok();
}

// A matrix that decomposes into TRS is stored as TRS; one that does not (a shear) stays a matrix.
Status GltfConverter::setLocal(const tg::Node& g, const std::string& who, Node& n) {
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
  if (g.translation.size() == 3) n.translation = gltfVec3(g.translation, {});
  else if (!g.translation.empty()) return Status::corrupt(who + ": translation must have 3 numbers");
  if (g.scale.size() == 3) n.scale = gltfVec3(g.scale, {1, 1, 1});
  else if (!g.scale.empty()) return Status::corrupt(who + ": scale must have 3 numbers");
  if (g.rotation.size() == 4)
    n.rotation = normalize(Quat{static_cast<float>(g.rotation[0]), static_cast<float>(g.rotation[1]),
                                static_cast<float>(g.rotation[2]), static_cast<float>(g.rotation[3])});
  else if (!g.rotation.empty()) return Status::corrupt(who + ": rotation must have 4 numbers");
  return Status::ok();
}

Status GltfConverter::addCamera(const tg::Node& g, const std::string& who, std::uint32_t node) {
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

Status GltfConverter::addLight(const tg::Value& ext, const std::string& who, std::uint32_t node) {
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
  out.color = gltfVec3(l.color, {1, 1, 1});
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

}  // namespace slabfarm::scene_import
