// RayScene closest hits: t and barycentrics on a unit triangle, world normals, 16-wide packets
// equal to single rays, instancing, motion blur over the shutter, transform updates, errors,
// and a real glTF model hit by the default camera's centre ray.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "camera_rays.h"
#include "embree_device.h"
#include "ray_scene.h"
#include "slabfarm/scene.h"

namespace slabfarm {
namespace {

std::shared_ptr<EmbreeDevice> device() {
  Result<std::shared_ptr<EmbreeDevice>> d = EmbreeDevice::process({});
  EXPECT_TRUE(d.ok()) << d.status().message();
  return d.ok() ? d.value() : nullptr;
}

// The triangle (0,0,0) (1,0,0) (0,1,0): counter-clockwise seen from +Z.
Mesh unitTriangle() {
  Mesh m;
  m.name = "tri";
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.indices = {0, 1, 2};
  return m;
}

std::uint32_t addNode(Scene& s, Vec3 t, std::vector<std::uint32_t> meshes, Quat q = {}, Vec3 scale = {1, 1, 1}) {
  Node n;
  n.name = "n" + std::to_string(s.nodes.size());
  n.translation = t;
  n.rotation = q;
  n.scale = scale;
  n.meshes = std::move(meshes);
  n.objectId = static_cast<std::uint32_t>(s.nodes.size() + 1);
  s.nodes.push_back(n);
  s.roots.push_back(static_cast<std::uint32_t>(s.nodes.size() - 1));
  return static_cast<std::uint32_t>(s.nodes.size() - 1);
}

Scene triangleScene() {
  Scene s;
  s.materials.push_back(Material{});
  s.meshes.push_back(unitTriangle());
  addNode(s, {0, 0, 0}, {0});
  return s;
}

std::unique_ptr<RayScene> build(const Scene& s, RaySceneOptions o = {}) {
  Result<std::unique_ptr<RayScene>> r = RayScene::build(device(), s, o);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? std::move(r).value() : nullptr;
}

Ray down(float x, float y, float z = 5, float time = 0) {
  Ray r;
  r.origin = {x, y, z};
  r.direction = {0, 0, -1};
  r.time = time;
  return r;
}

TEST(RayScene, HitsTriangleAtExpectedTAndBarycentrics) {
  const Scene s = triangleScene();
  auto rs = build(s);
  ASSERT_TRUE(rs);
  RayCounters c;
  const RayHit h = rs->intersect(down(0.25f, 0.5f), RayKind::kPrimary, c);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.node, 0u);
  EXPECT_EQ(h.mesh, 0u);
  EXPECT_EQ(h.triangle, 0u);
  EXPECT_NEAR(h.t, 5.0f, 1e-5f);
  EXPECT_NEAR(h.u, 0.25f, 1e-5f);  // weight of vertex 1 (x)
  EXPECT_NEAR(h.v, 0.5f, 1e-5f);   // weight of vertex 2 (y)
  EXPECT_NEAR(h.normal.z, 1.0f, 1e-6f);
  EXPECT_FALSE(rs->intersect(down(0.75f, 0.75f), RayKind::kPrimary, c).hit);  // past the hypotenuse
  Ray shortRay = down(0.25f, 0.25f);
  shortRay.tfar = 4.9f;
  EXPECT_FALSE(rs->intersect(shortRay, RayKind::kPrimary, c).hit);
  // From below: still hit (no culling here), same normal (the counter-clockwise side).
  Ray up = down(0.25f, 0.25f, -2);
  up.direction = {0, 0, 2};
  const RayHit hu = rs->intersect(up, RayKind::kReflection, c);
  ASSERT_TRUE(hu.hit);
  EXPECT_NEAR(hu.t, 1.0f, 1e-5f);  // t in units of |direction|
  EXPECT_NEAR(hu.normal.z, 1.0f, 1e-6f);
  EXPECT_EQ(c[RayKind::kPrimary], 3u);
  EXPECT_EQ(c[RayKind::kReflection], 1u);
  EXPECT_EQ(c.total(), 4u);
}

// Three nodes share the triangle: shifted left, mirrored right, rotated down.
Scene instancedScene() {
  Scene s = triangleScene();
  s.nodes.clear();
  s.roots.clear();
  addNode(s, {-3, 0, 0}, {0});
  addNode(s, {3, 0, 0}, {0}, Quat{}, {-1, 1, 1});  // covers x in [2, 3]
  addNode(s, {0, -5, 0}, {0}, quatFromAxisAngle({1, 0, 0}, -1.5707963f));  // in the plane y = -5
  return s;
}

TEST(RayScene, InstancesHitAtTheirOwnPlaces) {
  const Scene s = instancedScene();
  auto rs = build(s);
  ASSERT_TRUE(rs);
  EXPECT_EQ(rs->instanceCount(), 3u);
  EXPECT_FALSE(rs->moving());
  RayCounters c;
  EXPECT_FALSE(rs->intersect(down(0.25f, 0.25f), RayKind::kPrimary, c).hit);
  const RayHit a = rs->intersect(down(-2.75f, 0.25f), RayKind::kPrimary, c);
  ASSERT_TRUE(a.hit);
  EXPECT_EQ(a.node, 0u);
  EXPECT_NEAR(a.u, 0.25f, 1e-5f);
  EXPECT_NEAR(a.normal.z, 1.0f, 1e-6f);
  const RayHit b = rs->intersect(down(2.75f, 0.25f), RayKind::kPrimary, c);
  ASSERT_TRUE(b.hit);
  EXPECT_EQ(b.node, 1u);
  EXPECT_EQ(b.mesh, 0u);
  EXPECT_NEAR(b.u, 0.25f, 1e-5f);
  EXPECT_NEAR(b.normal.z, -1.0f, 1e-6f);  // mirrored: the counter-clockwise side now faces -Z
  Ray side;
  side.origin = {0.25f, 0, -0.25f};
  side.direction = {0, -1, 0};
  const RayHit r = rs->intersect(side, RayKind::kPrimary, c);
  ASSERT_TRUE(r.hit);
  EXPECT_EQ(r.node, 2u);
  EXPECT_NEAR(r.t, 5.0f, 1e-5f);
  EXPECT_NEAR(r.normal.y, 1.0f, 1e-5f);  // +Z of the mesh rotated to +Y
  EXPECT_NEAR(r.normal.x, 0.0f, 1e-5f);
}

TEST(RayScene, Packet16EqualsSingleRays) {
  const Scene s = instancedScene();
  auto rs = build(s);
  ASSERT_TRUE(rs);
  std::array<Ray, 16> rays;
  for (int i = 0; i < 16; ++i) {
    // A 4x4 fan over both lower instances, a few lanes missing everything.
    const float x = -3.1f + 0.4f * static_cast<float>(i % 4) + (i >= 8 ? 5.9f : 0.0f);
    const float y = 0.13f + 0.21f * static_cast<float>((i / 4) % 2);
    rays[static_cast<std::size_t>(i)] = down(x, y);
  }
  std::array<RayHit, 16> packet;
  RayCounters cp, cs;
  rs->intersect16(rays, 0xFFFF, packet, RayKind::kPrimary, cp);
  int hits = 0;
  for (std::size_t i = 0; i < 16; ++i) {
    const RayHit single = rs->intersect(rays[i], RayKind::kPrimary, cs);
    ASSERT_EQ(packet[i].hit, single.hit) << "lane " << i;
    if (!single.hit) continue;
    ++hits;
    EXPECT_EQ(packet[i].node, single.node) << i;
    EXPECT_EQ(packet[i].mesh, single.mesh) << i;
    EXPECT_EQ(packet[i].triangle, single.triangle) << i;
    EXPECT_EQ(packet[i].t, single.t) << i;
    EXPECT_EQ(packet[i].u, single.u) << i;
    EXPECT_EQ(packet[i].v, single.v) << i;
    EXPECT_EQ(packet[i].normal.z, single.normal.z) << i;
  }
  EXPECT_EQ(hits, 5);  // 3 on the left instance, 2 on the mirrored one
  EXPECT_EQ(cp[RayKind::kPrimary], 16u);
  EXPECT_EQ(cs[RayKind::kPrimary], 16u);
  // Lanes off the mask are not cast, whatever they would hit.
  std::array<RayHit, 16> masked;
  RayCounters cm;
  rs->intersect16(rays, 0x00FF, masked, RayKind::kPrimary, cm);
  EXPECT_EQ(cm[RayKind::kPrimary], 8u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(masked[i].hit, i < 8 && packet[i].hit) << i;
}

// Node 0 moves from x = 0 to x = 10 over one second.
Scene movingScene() {
  Scene s = triangleScene();
  Animation a;
  AnimChannel ch;
  ch.node = 0;
  ch.path = AnimPath::kTranslation;
  ch.times = {0, 1};
  ch.values = {{0, 0, 0, 0}, {10, 0, 0, 0}};
  a.channels.push_back(ch);
  s.animations.push_back(a);
  return s;
}

TEST(RayScene, MotionBlurOverTheShutter) {
  const Scene s = movingScene();
  RaySceneOptions o;
  o.shutterOpen = 0;
  o.shutterClose = 1;
  auto rs = build(s, o);
  ASSERT_TRUE(rs);
  EXPECT_TRUE(rs->moving());
  RayCounters c;
  EXPECT_TRUE(rs->intersect(down(0.25f, 0.25f, 5, 0), RayKind::kPrimary, c).hit);
  EXPECT_FALSE(rs->intersect(down(0.25f, 0.25f, 5, 1), RayKind::kPrimary, c).hit);
  EXPECT_TRUE(rs->intersect(down(10.25f, 0.25f, 5, 1), RayKind::kPrimary, c).hit);
  const RayHit mid = rs->intersect(down(5.25f, 0.25f, 5, 0.5f), RayKind::kPrimary, c);
  ASSERT_TRUE(mid.hit);
  EXPECT_NEAR(mid.u, 0.25f, 1e-4f);
  // Shutter closed: no motion, the frame at t = 0 only.
  auto still = build(s, {});
  ASSERT_TRUE(still);
  EXPECT_FALSE(still->moving());
  EXPECT_TRUE(still->intersect(down(0.25f, 0.25f, 5, 1), RayKind::kPrimary, c).hit);
}

TEST(RayScene, NewShutterMovesInstancesWithoutRebuild) {
  const Scene s = movingScene();
  auto rs = build(s, {});
  ASSERT_TRUE(rs);
  RayCounters c;
  EXPECT_TRUE(rs->intersect(down(0.25f, 0.25f), RayKind::kPrimary, c).hit);
  RaySceneOptions next;
  next.shutterOpen = next.shutterClose = 1;  // the next "frame": the triangle sits at x = 10
  ASSERT_TRUE(rs->setShutter(s, next).isOk());
  EXPECT_FALSE(rs->intersect(down(0.25f, 0.25f), RayKind::kPrimary, c).hit);
  EXPECT_TRUE(rs->intersect(down(10.25f, 0.25f), RayKind::kPrimary, c).hit);
  Scene other = s;
  other.nodes[0].meshes.push_back(0);
  EXPECT_FALSE(rs->setShutter(other, next).isOk());
}

TEST(RayScene, BadInputIsStatus) {
  Scene s = triangleScene();
  s.meshes[0].indices[2] = 7;
  Result<std::unique_ptr<RayScene>> r = RayScene::build(device(), s, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("mesh 0 'tri': index 2 = 7 >= vertex count 3"), std::string::npos)
      << r.status().message();
  EXPECT_FALSE(RayScene::build(nullptr, triangleScene(), {}).ok());
  RaySceneOptions backwards;
  backwards.shutterOpen = 1;
  backwards.shutterClose = 0;
  EXPECT_FALSE(RayScene::build(device(), triangleScene(), backwards).ok());
  RaySceneOptions steps;
  steps.timeSteps = 1;
  EXPECT_FALSE(RayScene::build(device(), triangleScene(), steps).ok());
  Scene badNode = triangleScene();
  badNode.nodes[0].meshes = {3};
  EXPECT_FALSE(RayScene::build(device(), badNode, {}).ok());
}

void expectCentreRayHits(const std::filesystem::path& file) {
  Result<Scene> loaded = loadScene(file);
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  Scene s = std::move(loaded).value();
  s.cameras.clear();  // the default camera frames the bounds
  const std::uint32_t w = 64, h = 48;
  ASSERT_TRUE(addDefaultsWhereMissing(s, static_cast<float>(w) / h).camera);
  auto rs = build(s);
  ASSERT_TRUE(rs);
  const Camera& cam = s.cameras.front();
  Result<CameraRays> cr = CameraRays::make(cam, worldTransforms(s, 0)[cam.node], w, h);
  ASSERT_TRUE(cr.ok()) << cr.status().message();
  RayCounters c;
  const RayHit hit = rs->intersect(cr.value().at(w / 2.0f, h / 2.0f), RayKind::kPrimary, c);
  ASSERT_TRUE(hit.hit) << file;
  ASSERT_LT(hit.node, s.nodes.size());
  const std::vector<std::uint32_t>& uses = s.nodes[hit.node].meshes;
  EXPECT_NE(std::find(uses.begin(), uses.end(), hit.mesh), uses.end());
  EXPECT_LT(hit.triangle, s.meshes[hit.mesh].triangleCount());
  EXPECT_GT(hit.t, 0.0f);
  EXPECT_NEAR(length(hit.normal), 1.0f, 1e-4f);
}

TEST(RayScene, RealModelsHitByDefaultCameraCentreRay) {
  const std::filesystem::path models = "/usr/share/assimp/models/glTF2";
  expectCentreRayHits(models / "BoxTextured-glTF/BoxTextured.gltf");
  expectCentreRayHits(models / "2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
}

}  // namespace
}  // namespace slabfarm
