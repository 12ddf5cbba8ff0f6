// math.h and the scene functions on hand-built scenes: TRS round trips, inverses, world
// transforms of a hierarchy, bounds, and the default camera and light.
#include <gtest/gtest.h>

#include <cmath>

#include "slabfarm/math.h"
#include "slabfarm/scene.h"
#include "vec3_expect.h"

namespace slabfarm {
namespace {

TEST(SceneMathTest, TrsRoundTripAndInverse) {
  const Quat q = quatFromAxisAngle({1, 2, 3}, 0.7f);
  const Mat4 m = trsMatrix({1, -2, 3}, q, {2, 3, 0.5f});
  Vec3 t, s;
  Quat r;
  ASSERT_TRUE(decomposeTrs(m, t, r, s));
  expectNear(t, {1, -2, 3});
  expectNear(s, {2, 3, 0.5f});
  expectNear(rotate(r, {0, 1, 0}), rotate(q, {0, 1, 0}));
  const Vec3 p{0.3f, -4, 2};
  expectNear(transformPoint(inverseAffine(m), transformPoint(m, p)), p, 1e-4f);
  expectNear(transformPoint(m, {0, 1, 0}), Vec3{1, -2, 3} + rotate(q, {0, 3, 0}), 1e-5f);
  // A shear is not a TRS.
  Mat4 shear;
  shear.at(0, 1) = 0.5f;
  EXPECT_FALSE(decomposeTrs(shear, t, r, s));
  // A mirror decomposes with a negative scale and recomposes exactly.
  const Mat4 mirror = trsMatrix({}, q, {-1, 1, 1});
  ASSERT_TRUE(decomposeTrs(mirror, t, r, s));
  EXPECT_LT(determinant3(mirror), 0);
  expectNear(transformPoint(trsMatrix(t, r, s), {1, 2, 3}), transformPoint(mirror, {1, 2, 3}));
}

TEST(SceneMathTest, LookAlongPointsMinusZ) {
  const Mat4 m = lookAlong({1, 2, 3}, {0, -1, 0}, {0, 1, 0});  // up parallel to forward: replaced
  expectNear(transformVector(m, {0, 0, -1}), {0, -1, 0});
  expectNear(translationOf(m), {1, 2, 3});
  EXPECT_NEAR(determinant3(m), 1.0f, 1e-5f);
}

Scene twoLevelScene() {
  Scene s;
  Mesh box;
  box.positions = {{-1, -1, -1}, {1, -1, -1}, {1, 1, 1}};
  box.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  box.indices = {0, 1, 2};
  s.meshes.push_back(box);
  s.materials.push_back(Material{});
  Node root;
  root.name = "root";
  root.translation = {10, 0, 0};
  root.rotation = quatFromAxisAngle({0, 1, 0}, 3.14159265f / 2);
  root.children = {1};
  Node child;
  child.name = "child";
  child.parent = 0;
  child.translation = {0, 0, 2};
  child.scale = {2, 2, 2};
  child.meshes = {0};
  s.nodes = {root, child};
  s.roots = {0};
  return s;
}

TEST(SceneMathTest, WorldTransformsComposeParentsFirst) {
  const Scene s = twoLevelScene();
  const std::vector<Mat4> w = worldTransforms(s, 0);
  // Child origin: root translation + rotate90y((0,0,2)) = (10 + 2, 0, 0).
  expectNear(translationOf(w[1]), {12, 0, 0});
  const Bounds b = sceneBounds(s, 0);
  ASSERT_FALSE(b.empty());
  // The child's box (scaled 2, about its origin) spans 4 units around (12, 0, 0).
  expectNear(b.lo, {10, -2, -2}, 1e-4f);
  expectNear(b.hi, {14, 2, 2}, 1e-4f);
}

TEST(SceneMathTest, DefaultsFrameTheBoundsAndAddAKeyLight) {
  Scene s = twoLevelScene();
  const AddedDefaults added = addDefaultsWhereMissing(s, 16.0f / 9.0f);
  EXPECT_TRUE(added.camera);
  EXPECT_TRUE(added.light);
  ASSERT_EQ(s.cameras.size(), 1u);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_GT(s.ambient.x, 0.0f);
  const Camera& c = s.cameras[0];
  const std::vector<Mat4> w = worldTransforms(s, 0);
  const Mat4 view = inverseAffine(w[c.node]);
  const Bounds b = sceneBounds(s, 0);
  const float tanV = std::tan(c.verticalFov(16.0f / 9.0f) / 2), tanH = tanV * 16.0f / 9.0f;
  for (int k = 0; k < 8; ++k) {  // every corner of the bounds is in front and inside the frustum
    const Vec3 p = transformPoint(view, {(k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z});
    ASSERT_LT(p.z, -c.znear);
    EXPECT_GT(-p.z, c.znear);
    EXPECT_LT(-p.z, c.zfar);
    EXPECT_LE(std::fabs(p.x / -p.z), tanH);
    EXPECT_LE(std::fabs(p.y / -p.z), tanV);
  }
  // The key light shines downwards; a second call adds nothing.
  EXPECT_LT(transformVector(w[s.lights[0].node], {0, 0, -1}).y, 0.0f);
  const AddedDefaults again = addDefaultsWhereMissing(s, 1.0f);
  EXPECT_FALSE(again.camera);
  EXPECT_FALSE(again.light);
  EXPECT_EQ(s.cameras.size(), 1u);
}

TEST(SceneMathTest, HorizontalFovKeptAcrossAspects) {
  Camera c;
  c.xfov = 1.0f;
  const float v = c.verticalFov(2.0f);
  EXPECT_NEAR(2 * std::atan(std::tan(v / 2) * 2.0f), 1.0f, 1e-5f);
  Camera g;
  g.yfov = 0.7f;
  EXPECT_FLOAT_EQ(g.verticalFov(3.0f), 0.7f);
}

}  // namespace
}  // namespace slabfarm
