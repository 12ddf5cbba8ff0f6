// mesh_primitives.h: every builder gives a valid mesh (indices in range, unit normals on the
// counter-clockwise front side, UVs in [0, 1] with the documented orientation), closed shapes
// are watertight with the right volume, and isClosedMesh rejects open, flipped and degenerate
// meshes.
#include "slabfarm/mesh_primitives.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "vec3_expect.h"

namespace slabfarm {
namespace {

constexpr float kPi = 3.14159265358979f;

Vec3 corner(const Mesh& m, std::size_t triangle, int k) { return m.positions[m.indices[triangle * 3 + static_cast<std::size_t>(k)]]; }

// Sizes, ranges, unit normals, UVs in [0, 1], no degenerate triangle, and every triangle's
// counter-clockwise face normal on the same side as its three vertex normals.
void expectValidMesh(const Mesh& m) {
  ASSERT_FALSE(m.positions.empty());
  ASSERT_EQ(m.normals.size(), m.positions.size());
  ASSERT_EQ(m.uvs.size(), m.positions.size());
  ASSERT_EQ(m.indices.size() % 3, 0u);
  ASSERT_GT(m.triangleCount(), 0u);
  for (std::uint32_t i : m.indices) ASSERT_LT(i, m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    EXPECT_TRUE(isFinite(m.positions[v])) << "vertex " << v;
    EXPECT_NEAR(length(m.normals[v]), 1.0f, 1e-5f) << "vertex " << v;
    EXPECT_GE(m.uvs[v].x, 0.0f) << "vertex " << v;
    EXPECT_LE(m.uvs[v].x, 1.0f) << "vertex " << v;
    EXPECT_GE(m.uvs[v].y, 0.0f) << "vertex " << v;
    EXPECT_LE(m.uvs[v].y, 1.0f) << "vertex " << v;
  }
  for (std::size_t t = 0; t < m.triangleCount(); ++t) {
    const Vec3 face = cross(corner(m, t, 1) - corner(m, t, 0), corner(m, t, 2) - corner(m, t, 0));
    ASSERT_GT(length(face), 0.0f) << "triangle " << t << " is degenerate";
    for (int k = 0; k < 3; ++k)
      EXPECT_GT(dot(normalize(face), m.normals[m.indices[t * 3 + static_cast<std::size_t>(k)]]), 0.0f)
          << "triangle " << t << " winds against its normals";
  }
}

// Signed volume by the divergence theorem: positive for outward-facing closed surfaces.
double signedVolume(const Mesh& m) {
  double v = 0;
  for (std::size_t t = 0; t < m.triangleCount(); ++t)
    v += dot(corner(m, t, 0), cross(corner(m, t, 1), corner(m, t, 2))) / 6.0;
  return v;
}

// The vertex nearest to p (the builders put vertices exactly at their corners).
std::size_t vertexAt(const Mesh& m, Vec3 p, Vec3 normal) {
  std::size_t best = 0;
  float bestDistance = 1e30f;
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const float d = length(m.positions[v] - p) + length(m.normals[v] - normal);
    if (d < bestDistance) {
      bestDistance = d;
      best = v;
    }
  }
  EXPECT_LT(bestDistance, 1e-5f) << "no vertex at (" << p.x << ", " << p.y << ", " << p.z << ")";
  return best;
}

TEST(MeshPrimitivesTest, PlaneFacesUpWithGridAndUvs) {
  const Mesh m = makePlane(4, 2, 0.5f, 3, 2);
  expectValidMesh(m);
  EXPECT_EQ(m.triangleCount(), 2u * 3 * 2);
  EXPECT_EQ(m.positions.size(), 4u * 3);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    EXPECT_EQ(m.positions[v].y, 0.5f);
    expectNear(m.normals[v], {0, 1, 0});
    EXPECT_NEAR(m.uvs[v].x, (m.positions[v].x + 2) / 4, 1e-6f);
    EXPECT_NEAR(m.uvs[v].y, (m.positions[v].z + 1) / 2, 1e-6f);
  }
  const Vec2 farLeft = m.uvs[vertexAt(m, {-2, 0.5f, -1}, {0, 1, 0})];
  EXPECT_EQ(farLeft.x, 0.0f);
  EXPECT_EQ(farLeft.y, 0.0f);
  EXPECT_FALSE(isClosedMesh(m));
  // Zero segments are taken as one.
  EXPECT_EQ(makePlane(1, 1, 0, 0, 0).triangleCount(), 2u);
}

TEST(MeshPrimitivesTest, BoxIsClosedOutwardAndUprightPerFace) {
  const Mesh m = makeBox({2, 4, 6});
  expectValidMesh(m);
  EXPECT_EQ(m.triangleCount(), 12u);
  EXPECT_EQ(m.positions.size(), 24u);
  EXPECT_TRUE(isClosedMesh(m));
  EXPECT_NEAR(signedVolume(m), 48.0, 1e-4);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3 p = m.positions[v];
    EXPECT_EQ(std::fabs(p.x), 1.0f);
    EXPECT_EQ(std::fabs(p.y), 2.0f);
    EXPECT_EQ(std::fabs(p.z), 3.0f);
    EXPECT_GT(dot(m.normals[v], p), 0.0f);  // outward
  }
  // Front (+Z): top-left corner (u, v) = (0, 0), bottom-right (1, 1).
  const Vec2 frontTl = m.uvs[vertexAt(m, {-1, 2, 3}, {0, 0, 1})];
  const Vec2 frontBr = m.uvs[vertexAt(m, {1, -2, 3}, {0, 0, 1})];
  EXPECT_EQ(frontTl.x, 0.0f);
  EXPECT_EQ(frontTl.y, 0.0f);
  EXPECT_EQ(frontBr.x, 1.0f);
  EXPECT_EQ(frontBr.y, 1.0f);
  // Right (+X), seen from +X: its left edge is at +Z.
  const Vec2 rightTl = m.uvs[vertexAt(m, {1, 2, 3}, {1, 0, 0})];
  EXPECT_EQ(rightTl.x, 0.0f);
  EXPECT_EQ(rightTl.y, 0.0f);
  // Back (-Z), seen from behind: its left edge is at +X.
  const Vec2 backTl = m.uvs[vertexAt(m, {1, 2, -3}, {0, 0, -1})];
  EXPECT_EQ(backTl.x, 0.0f);
  EXPECT_EQ(backTl.y, 0.0f);
  // Top: v = 0 at -Z; bottom: v = 0 at +Z; both with u along +X.
  const Vec2 topTl = m.uvs[vertexAt(m, {-1, 2, -3}, {0, 1, 0})];
  const Vec2 bottomTl = m.uvs[vertexAt(m, {-1, -2, 3}, {0, -1, 0})];
  EXPECT_EQ(topTl.x, 0.0f);
  EXPECT_EQ(topTl.y, 0.0f);
  EXPECT_EQ(bottomTl.x, 0.0f);
  EXPECT_EQ(bottomTl.y, 0.0f);
  // Side faces: v = 0 at the top.
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    if (m.normals[v].y == 0) {
      EXPECT_EQ(m.uvs[v].y, m.positions[v].y > 0 ? 0.0f : 1.0f);
    }
  EXPECT_NEAR(signedVolume(makeBox(1.5f)), 1.5 * 1.5 * 1.5, 1e-5);  // the cube overload
}

TEST(MeshPrimitivesTest, UvSphereIsClosedRoundAndMapsLongitude) {
  const float r = 1.5f;
  const Mesh m = makeUvSphere(r, 24, 12);
  expectValidMesh(m);
  EXPECT_EQ(m.triangleCount(), 2u * 24 * 11);
  EXPECT_TRUE(isClosedMesh(m));
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    EXPECT_NEAR(length(m.positions[v]), r, 1e-5f);
    expectNear(m.normals[v], m.positions[v] / r, 1e-5f);
    // v from the north pole: cos(pi v) = y / r.
    EXPECT_NEAR(std::cos(kPi * m.uvs[v].y), m.positions[v].y / r, 1e-5f);
  }
  // Inscribed polyhedron: a little less than the sphere's volume.
  const double sphere = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_LT(signedVolume(m), sphere);
  EXPECT_GT(signedVolume(m), 0.95 * sphere);
  // u = 0.5 faces +Z and grows towards +X there (not mirrored seen from outside); the seam at -Z.
  const Vec2 front = m.uvs[vertexAt(m, {0, 0, r}, {0, 0, 1})];
  const Vec2 right = m.uvs[vertexAt(m, {r, 0, 0}, {1, 0, 0})];
  EXPECT_NEAR(front.x, 0.5f, 1e-6f);
  EXPECT_NEAR(front.y, 0.5f, 1e-6f);
  EXPECT_NEAR(right.x, 0.75f, 1e-6f);
  // Too few segments and rings are raised to the minimum, still closed.
  const Mesh tiny = makeUvSphere(1, 0, 0);
  expectValidMesh(tiny);
  EXPECT_EQ(tiny.triangleCount(), 2u * 3 * 1);
  EXPECT_TRUE(isClosedMesh(tiny));
}

TEST(MeshPrimitivesTest, CylinderClosedWithCapsOpenWithout) {
  const float r = 0.5f, h = 2;
  const Mesh m = makeCylinder(r, h, 32);
  expectValidMesh(m);
  EXPECT_EQ(m.triangleCount(), 2u * 32 + 2 * 32);
  EXPECT_TRUE(isClosedMesh(m));
  const double exact = kPi * r * r * h;
  EXPECT_LT(signedVolume(m), exact);
  EXPECT_GT(signedVolume(m), 0.99 * exact);
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const Vec3 p = m.positions[v], n = m.normals[v];
    EXPECT_NEAR(std::fabs(p.y), h / 2, 1e-6f);
    if (n.y == 0) {  // side: horizontal outward normal, v = 0 on the top edge
      expectNear(n, Vec3{p.x, 0, p.z} / r, 1e-5f);
      EXPECT_EQ(m.uvs[v].y, p.y > 0 ? 0.0f : 1.0f);
    } else {  // caps: flat, planar UVs (top: v = 0 at -Z, bottom: v = 0 at +Z)
      expectNear(n, {0, p.y > 0 ? 1.0f : -1.0f, 0});
      EXPECT_NEAR(m.uvs[v].x, 0.5f + p.x / (2 * r), 1e-6f);
      EXPECT_NEAR(m.uvs[v].y, 0.5f + (p.y > 0 ? 1 : -1) * p.z / (2 * r), 1e-6f);
    }
  }
  const Mesh open = makeCylinder(r, h, 32, false);
  expectValidMesh(open);
  EXPECT_EQ(open.triangleCount(), 64u);
  EXPECT_FALSE(isClosedMesh(open));
}

TEST(MeshPrimitivesTest, ClosedMeshCheckRejectsHolesFlipsAndDegenerates) {
  const Mesh box = makeBox(1);
  ASSERT_TRUE(isClosedMesh(box));
  EXPECT_FALSE(isClosedMesh(Mesh{}));

  Mesh holed = box;
  holed.indices.resize(holed.indices.size() - 3);
  EXPECT_FALSE(isClosedMesh(holed));

  Mesh flipped = box;
  std::swap(flipped.indices[1], flipped.indices[2]);
  EXPECT_FALSE(isClosedMesh(flipped));

  Mesh degenerate = box;
  degenerate.indices.insert(degenerate.indices.end(), {0, 0, 1});
  EXPECT_FALSE(isClosedMesh(degenerate));

  Mesh outOfRange = box;
  outOfRange.indices.back() = 1000;
  EXPECT_FALSE(isClosedMesh(outOfRange));

  // A triangle doubled: its edges occur twice.
  Mesh doubled = box;
  doubled.indices.insert(doubled.indices.end(), box.indices.begin(), box.indices.begin() + 3);
  EXPECT_FALSE(isClosedMesh(doubled));

  // Two separate closed boxes are still closed.
  Mesh two = box;
  const auto offset = static_cast<std::uint32_t>(two.positions.size());
  for (Vec3 p : box.positions) two.positions.push_back(p + Vec3{3, 0, 0});
  two.normals.insert(two.normals.end(), box.normals.begin(), box.normals.end());
  two.uvs.insert(two.uvs.end(), box.uvs.begin(), box.uvs.end());
  for (std::uint32_t i : box.indices) two.indices.push_back(i + offset);
  EXPECT_TRUE(isClosedMesh(two));
}

}  // namespace
}  // namespace slabfarm
