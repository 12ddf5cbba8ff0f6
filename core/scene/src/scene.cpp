// loadScene dispatch, animation sampling, transforms, bounds and the default camera and light.
#include "slabfarm/scene.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>

#include "scene_import.h"
#include "slabfarm/demo_scene.h"

namespace slabfarm {
namespace {

std::string lowerExtension(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return e;
}

bool hasGlbMagic(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  char magic[4] = {};
  return in.read(magic, 4) && magic[0] == 'g' && magic[1] == 'l' && magic[2] == 'T' && magic[3] == 'F';
}

Vec4 lerp4(Vec4 a, Vec4 b, float t) {
  return {a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t, a.w + (b.w - a.w) * t};
}
Vec4 hermite(Vec4 v0, Vec4 out0, Vec4 v1, Vec4 in1, float s, float dt) {
  const float s2 = s * s, s3 = s2 * s;
  const float h00 = 2 * s3 - 3 * s2 + 1, h10 = (s3 - 2 * s2 + s) * dt, h01 = -2 * s3 + 3 * s2,
              h11 = (s3 - s2) * dt;
  return {h00 * v0.x + h10 * out0.x + h01 * v1.x + h11 * in1.x, h00 * v0.y + h10 * out0.y + h01 * v1.y + h11 * in1.y,
          h00 * v0.z + h10 * out0.z + h01 * v1.z + h11 * in1.z, h00 * v0.w + h10 * out0.w + h01 * v1.w + h11 * in1.w};
}

// The channel's value at time t (glTF sampler rules; rotations are normalised by the caller).
Vec4 sample(const AnimChannel& c, float t) {
  const bool cubic = c.interpolation == Interpolation::kCubicSpline;
  const std::size_t stride = cubic ? 3 : 1, value = cubic ? 1 : 0;
  const std::size_t n = c.times.size();
  if (n == 0 || c.values.size() < n * stride) return {};
  if (n == 1 || t <= c.times.front()) return c.values[value];
  if (t >= c.times.back()) return c.values[(n - 1) * stride + value];
  const std::size_t k1 = static_cast<std::size_t>(std::upper_bound(c.times.begin(), c.times.end(), t) - c.times.begin());
  const std::size_t k0 = k1 - 1;
  const float dt = c.times[k1] - c.times[k0];
  const float s = dt > 0 ? (t - c.times[k0]) / dt : 0;
  switch (c.interpolation) {
    case Interpolation::kStep:
      return c.values[k0];
    case Interpolation::kCubicSpline:
      return hermite(c.values[k0 * 3 + 1], c.values[k0 * 3 + 2], c.values[k1 * 3 + 1], c.values[k1 * 3], s, dt);
    case Interpolation::kLinear:
      if (c.path == AnimPath::kRotation) {
        const Vec4 a = c.values[k0], b = c.values[k1];
        const Quat q = slerp({a.x, a.y, a.z, a.w}, {b.x, b.y, b.z, b.w}, s);
        return {q.x, q.y, q.z, q.w};
      }
      return lerp4(c.values[k0], c.values[k1], s);
  }
  return {};
}

}  // namespace

float Camera::verticalFov(float imageAspect) const {
  if (xfov > 0 && imageAspect > 0) return 2 * std::atan(std::tan(xfov / 2) / imageAspect);
  return yfov;
}

float fogFactor(const Fog& fog, float distance) {
  switch (fog.mode) {
    case FogMode::kNone:
      return 0;
    case FogMode::kLinear: {
      const float span = fog.farDistance - fog.nearDistance;
      if (!(span > 0)) return distance >= fog.farDistance ? 1.0f : 0.0f;
      return std::clamp((distance - fog.nearDistance) / span, 0.0f, 1.0f);
    }
    case FogMode::kExponential:
      return 1 - std::exp(-fog.density * distance);
    case FogMode::kExponential2: {
      const float x = fog.density * distance;
      return 1 - std::exp(-x * x);
    }
  }
  return 0;
}

Vec2 environmentUv(Vec3 d) {
  constexpr float kPi = 3.14159265358979f;
  const float u = 0.5f + std::atan2(d.x, -d.z) / (2 * kPi);
  const float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) / kPi;
  return {u, v};
}

float Scene::animationDuration() const {
  float d = 0;
  for (const Animation& a : animations)
    for (const AnimChannel& c : a.channels)
      if (!c.times.empty()) d = std::max(d, c.times.back());
  return d;
}

Result<Scene> loadScene(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    return Status::ioError(name + ": " + (std::filesystem::exists(file, ec) ? "not a regular file" : "no such file"));
  const std::string ext = lowerExtension(file);
  if (ext == kDemoSceneFileExtension) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    if (line != kDemoSceneFileLine)
      return Status::corrupt(name + ": a .sfdemo file starts with \"" + std::string(kDemoSceneFileLine) + "\"");
    Scene demo = makeDemoScene();
    demo.source = file;
    return demo;
  }
  Result<Scene> r = (ext == ".gltf" || ext == ".glb" || hasGlbMagic(file)) ? scene_import::importGltf(file)
                                                                             : scene_import::importAssimp(file);
  if (!r.ok()) return r.status().withContext(name);
  Scene scene = std::move(r).value();
  scene.source = file;
  if (Status s = scene_import::validateScene(scene); !s.isOk()) return s.withContext(name);
  return scene;
}

std::vector<Mat4> localTransforms(const Scene& scene, float t) {
  struct Trs {
    Vec3 t, s;
    Quat r;
  };
  std::vector<Trs> trs(scene.nodes.size());
  for (std::size_t i = 0; i < scene.nodes.size(); ++i)
    trs[i] = {scene.nodes[i].translation, scene.nodes[i].scale, scene.nodes[i].rotation};
  for (const Animation& a : scene.animations)
    for (const AnimChannel& c : a.channels) {
      if (c.node >= trs.size() || scene.nodes[c.node].useMatrix) continue;
      const Vec4 v = sample(c, t);
      switch (c.path) {
        case AnimPath::kTranslation: trs[c.node].t = {v.x, v.y, v.z}; break;
        case AnimPath::kScale: trs[c.node].s = {v.x, v.y, v.z}; break;
        case AnimPath::kRotation: trs[c.node].r = normalize(Quat{v.x, v.y, v.z, v.w}); break;
      }
    }
  std::vector<Mat4> out(scene.nodes.size());
  for (std::size_t i = 0; i < scene.nodes.size(); ++i)
    out[i] = scene.nodes[i].useMatrix ? scene.nodes[i].matrix : trsMatrix(trs[i].t, trs[i].r, trs[i].s);
  return out;
}

std::vector<Mat4> worldTransforms(const Scene& scene, float t) {
  std::vector<Mat4> local = localTransforms(scene, t);
  std::vector<Mat4> world(scene.nodes.size());
  std::vector<char> done(scene.nodes.size(), 0);
  // Parents first by walking up; validateScene guarantees the tree is acyclic.
  std::vector<std::uint32_t> chain;
  for (std::uint32_t i = 0; i < scene.nodes.size(); ++i) {
    chain.clear();
    std::int32_t n = static_cast<std::int32_t>(i);
    while (n >= 0 && !done[static_cast<std::size_t>(n)] && chain.size() <= scene.nodes.size()) {
      chain.push_back(static_cast<std::uint32_t>(n));
      n = scene.nodes[static_cast<std::size_t>(n)].parent;
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      const std::int32_t p = scene.nodes[*it].parent;
      world[*it] = p >= 0 ? world[static_cast<std::size_t>(p)] * local[*it] : local[*it];
      done[*it] = 1;
    }
  }
  return world;
}

Bounds sceneBounds(const Scene& scene, float t) {
  Bounds b;
  const std::vector<Mat4> world = worldTransforms(scene, t);
  std::vector<Bounds> local(scene.meshes.size());
  for (std::size_t m = 0; m < scene.meshes.size(); ++m)
    for (Vec3 p : scene.meshes[m].positions) local[m].extend(p);
  for (std::size_t n = 0; n < scene.nodes.size(); ++n)
    for (std::uint32_t m : scene.nodes[n].meshes) {
      if (m >= local.size() || local[m].empty()) continue;
      const Bounds& lb = local[m];
      for (int c = 0; c < 8; ++c)  // the 8 corners: exact for affine maps of a box
        b.extend(transformPoint(world[n], {(c & 1) ? lb.hi.x : lb.lo.x, (c & 2) ? lb.hi.y : lb.lo.y,
                                           (c & 4) ? lb.hi.z : lb.lo.z}));
    }
  return b;
}

uint32_t addRootNode(Scene& scene, const std::string& name, const Mat4& transform) {
  Node n;
  n.name = name;
  Vec3 t, sc;
  Quat q;
  if (decomposeTrs(transform, t, q, sc)) {
    n.translation = t;
    n.rotation = q;
    n.scale = sc;
  } else {
    n.useMatrix = true;
    n.matrix = transform;
  }
  n.objectId = static_cast<std::uint32_t>(scene.nodes.size() + 1);
  scene.nodes.push_back(n);
  scene.roots.push_back(static_cast<std::uint32_t>(scene.nodes.size() - 1));
  return static_cast<std::uint32_t>(scene.nodes.size() - 1);
}

AddedDefaults addDefaultsWhereMissing(Scene& scene, float aspect) {
  AddedDefaults added;
  const Bounds b = sceneBounds(scene, 0);
  const Vec3 centre = b.empty() ? Vec3{0, 0, 0} : (b.lo + b.hi) * 0.5f;
  const float radius = b.empty() ? 1.0f : std::max(length(b.hi - b.lo) * 0.5f, 1e-3f);
  // Seen from the front (+Z), a little above and to the left: the usual "product shot" framing.
  const Vec3 viewDir = normalize(Vec3{0.35f, -0.3f, -1.0f});
  if (scene.cameras.empty()) {
    Camera cam;
    cam.name = "default camera";
    cam.yfov = 40.0f * 3.14159265f / 180.0f;
    cam.aspect = aspect > 0 ? aspect : 1.0f;
    // The bounding sphere fits the narrower of the two angles, with 10 % margin.
    const float halfV = cam.yfov / 2;
    const float halfH = std::atan(std::tan(halfV) * cam.aspect);
    const float dist = 1.1f * radius / std::sin(std::min(halfV, halfH));
    cam.znear = std::max(dist - radius * 1.5f, dist * 1e-3f);
    cam.zfar = dist + radius * 1.5f;
    cam.node = addRootNode(scene, cam.name, lookAlong(centre - viewDir * dist, viewDir, {0, 1, 0}));
    scene.cameras.push_back(cam);
    added.camera = true;
  }
  if (scene.lights.empty()) {
    // A directional key light from above, left and in front of the default view; with it, an
    // ambient of 0.15 so faces turned away stay readable.
    Light key;
    key.name = "default key light";
    key.type = LightType::kDirectional;
    key.intensity = 1.0f;
    key.node = addRootNode(scene, key.name, lookAlong(centre, normalize(Vec3{0.5f, -1.0f, -0.6f}), {0, 1, 0}));
    scene.lights.push_back(key);
    if (scene.ambient.x == 0 && scene.ambient.y == 0 && scene.ambient.z == 0) scene.ambient = {0.15f, 0.15f, 0.15f};
    added.light = true;
  }
  return added;
}

}  // namespace slabfarm
