// Shadow queries: transmittance through transparent blockers (product of 1 - opacity, each
// surface once), opaque blockers, alpha-mask rules, and plain occlusion.
#include <gtest/gtest.h>

#include "embree_device.h"
#include "ray_scene.h"
#include "slabfarm/scene.h"

namespace slabfarm {
namespace {

// A 2x2 quad in the plane z = 0, split along its diagonal y = x.
Mesh quad(std::uint32_t material) {
  Mesh m;
  m.name = "quad";
  m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = material;
  return m;
}

Material blend(float opacity) {
  Material m;
  m.alphaMode = AlphaMode::kBlend;
  m.opacity = opacity;
  return m;
}

void addNode(Scene& s, float z, std::uint32_t mesh) {
  Node n;
  n.translation = {0, 0, z};
  n.meshes = {mesh};
  s.nodes.push_back(n);
  s.roots.push_back(static_cast<std::uint32_t>(s.nodes.size() - 1));
}

// Half-transparent quads at z = 1 (own mesh) and z = 2, 3 (one mesh shared by both nodes), an
// opaque quad at z = 5.
Scene blockers() {
  Scene s;
  s.materials = {blend(0.5f), blend(0.5f), Material{}};
  s.meshes = {quad(0), quad(1), quad(2)};
  addNode(s, 1, 0);
  addNode(s, 2, 1);
  addNode(s, 3, 1);
  addNode(s, 5, 2);
  return s;
}

Ray up(float x, float y, float tfar) {
  Ray r;
  r.origin = {x, y, 0};
  r.direction = {0, 0, 1};
  r.tfar = tfar;
  return r;
}

std::unique_ptr<RayScene> build(const Scene& s) {
  Result<std::shared_ptr<EmbreeDevice>> d = EmbreeDevice::process({});
  EXPECT_TRUE(d.ok());
  Result<std::unique_ptr<RayScene>> r = RayScene::build(d.value(), s, {});
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? std::move(r).value() : nullptr;
}

TEST(RayShadow, TransmittanceIsProductOverBlockers) {
  auto rs = build(blockers());
  ASSERT_TRUE(rs);
  RayCounters c;
  EXPECT_FLOAT_EQ(rs->transmittance(up(0.3f, -0.4f, 0.5f), RayKind::kShadow, c), 1.0f);   // nothing
  EXPECT_FLOAT_EQ(rs->transmittance(up(0.3f, -0.4f, 1.5f), RayKind::kShadow, c), 0.5f);   // one
  EXPECT_FLOAT_EQ(rs->transmittance(up(0.3f, -0.4f, 2.5f), RayKind::kShadow, c), 0.25f);  // two 50 %
  EXPECT_FLOAT_EQ(rs->transmittance(up(0.3f, -0.4f, 4.0f), RayKind::kShadow, c), 0.125f); // shared mesh twice
  EXPECT_EQ(rs->transmittance(up(0.3f, -0.4f, 10.0f), RayKind::kShadow, c), 0.0f);         // opaque
  EXPECT_FLOAT_EQ(rs->transmittance(up(3.0f, 0.0f, 10.0f), RayKind::kShadow, c), 1.0f);    // beside all
  EXPECT_EQ(c[RayKind::kShadow], 6u);
}

TEST(RayShadow, SharedEdgeCountsOnce) {
  // Through the diagonal both triangles of each quad may report the same crossing.
  auto rs = build(blockers());
  ASSERT_TRUE(rs);
  RayCounters c;
  EXPECT_FLOAT_EQ(rs->transmittance(up(0.3f, 0.3f, 2.5f), RayKind::kShadow, c), 0.25f);
  EXPECT_FLOAT_EQ(rs->transmittance(up(0.0f, 0.0f, 1.5f), RayKind::kShadow, c), 0.5f);
}

TEST(RayShadow, OpaqueAndMaskRules) {
  Scene s = blockers();
  s.materials[0] = Material{};  // opaque mode: opacity is ignored
  s.materials[0].opacity = 0.1f;
  s.materials[1].alphaMode = AlphaMode::kMask;  // 0.5 >= cutoff 0.5: opaque
  auto rs = build(s);
  ASSERT_TRUE(rs);
  RayCounters c;
  EXPECT_EQ(rs->transmittance(up(0.3f, -0.4f, 1.5f), RayKind::kShadow, c), 0.0f);
  s.materials[0] = blend(0.5f);
  s.materials[1].alphaCutoff = 0.6f;  // below the cutoff: not there at all
  auto masked = build(s);
  ASSERT_TRUE(masked);
  EXPECT_FLOAT_EQ(masked->transmittance(up(0.3f, -0.4f, 4.0f), RayKind::kShadow, c), 0.5f);
}

TEST(RayShadow, OccludedIgnoresTransparency) {
  auto rs = build(blockers());
  ASSERT_TRUE(rs);
  RayCounters c;
  EXPECT_TRUE(rs->occluded(up(0.3f, -0.4f, 1.5f), RayKind::kShadow, c));
  EXPECT_FALSE(rs->occluded(up(0.3f, -0.4f, 0.5f), RayKind::kShadow, c));
  EXPECT_FALSE(rs->occluded(up(3.0f, 0.0f, 10.0f), RayKind::kRefraction, c));
  EXPECT_EQ(c[RayKind::kShadow], 2u);
  EXPECT_EQ(c[RayKind::kRefraction], 1u);
}

}  // namespace
}  // namespace slabfarm
