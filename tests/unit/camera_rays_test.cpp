// CameraRays: film positions to world rays for perspective and orthographic cameras, the -Z
// convention, world transforms, near/far clipping, determinism, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "camera_rays.h"
#include "vec3_expect.h"

namespace slabfarm {
namespace {

constexpr float kHalfPi = 1.5707963f;

TEST(CameraRays, PerspectiveThroughCentreAndCorner) {
  Camera cam;
  cam.yfov = kHalfPi;  // tan(45 deg) = 1: the top edge is at y = z
  cam.znear = 0.5f;
  Result<CameraRays> r = CameraRays::make(cam, Mat4{}, 200, 100);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Ray c = r.value().at(100, 50, 0.25f);
  expectNear(c.origin, {0, 0, 0});
  expectNear(c.direction, {0, 0, -1});
  EXPECT_NEAR(c.tnear, 0.5f, 1e-6f);
  EXPECT_TRUE(std::isinf(c.tfar));
  EXPECT_EQ(c.time, 0.25f);
  // Top-left corner: x = -aspect, y = +1 at depth 1.
  const Ray tl = r.value().at(0, 0);
  expectNear(tl.direction, normalize(Vec3{-2, 1, -1}));
  EXPECT_NEAR(tl.tnear, 0.5f * std::sqrt(6.0f), 1e-5f);  // on the near plane z = -0.5
  expectNear(tl.origin + tl.direction * tl.tnear, {-1, 0.5f, -0.5f});
  const Ray br = r.value().at(200, 100);
  expectNear(br.direction, normalize(Vec3{2, -1, -1}));
}

TEST(CameraRays, HorizontalFovFromTheSource) {
  Camera cam;
  cam.xfov = kHalfPi;  // the source fixed the horizontal angle
  Result<CameraRays> r = CameraRays::make(cam, Mat4{}, 200, 100);
  ASSERT_TRUE(r.ok());
  expectNear(r.value().at(200, 50).direction, normalize(Vec3{1, 0, -1}));
  expectNear(r.value().at(100, 0).direction, normalize(Vec3{0, 0.5f, -1}));
}

TEST(CameraRays, OrthographicUsesYmagAndImageAspect) {
  Camera cam;
  cam.projection = Projection::kOrthographic;
  cam.ymag = 2;
  cam.znear = 1;
  cam.zfar = 11;
  Result<CameraRays> r = CameraRays::make(cam, Mat4{}, 200, 100);
  ASSERT_TRUE(r.ok());
  const Ray tl = r.value().at(0, 0);
  expectNear(tl.origin, {-4, 2, 0});
  expectNear(tl.direction, {0, 0, -1});
  EXPECT_NEAR(tl.tnear, 1, 1e-6f);
  EXPECT_NEAR(tl.tfar, 11, 1e-6f);
  expectNear(r.value().at(150, 75).origin, {2, -1, 0});
}

TEST(CameraRays, WorldTransformPlacesAndTurnsTheCamera) {
  Camera cam;
  // At (1, 2, 3), turned +90 deg about Y: -Z becomes -X.
  const Mat4 world = trsMatrix({1, 2, 3}, quatFromAxisAngle({0, 1, 0}, kHalfPi), {2, 2, 2});
  Result<CameraRays> r = CameraRays::make(cam, world, 64, 64);
  ASSERT_TRUE(r.ok());
  const Ray c = r.value().at(32, 32);
  expectNear(c.origin, {1, 2, 3});
  expectNear(c.direction, {-1, 0, 0});
  EXPECT_NEAR(c.tnear, cam.znear * 2, 1e-6f);  // the node's scale scales the clip distances
  const Ray top = r.value().at(32, 0);
  EXPECT_GT(top.direction.y, 0);  // +Y stays up
  // lookAlong gives the same convention.
  Result<CameraRays> l = CameraRays::make(cam, lookAlong({0, 0, 5}, {0, 0, -1}, {0, 1, 0}), 64, 64);
  ASSERT_TRUE(l.ok());
  expectNear(l.value().at(32, 32).direction, {0, 0, -1});
}

TEST(CameraRays, Deterministic) {
  Camera cam;
  const Mat4 world = trsMatrix({0.3f, -1, 7}, quatFromAxisAngle({1, 1, 0}, 0.7f), {1, 1, 1});
  Result<CameraRays> a = CameraRays::make(cam, world, 1920, 1080);
  Result<CameraRays> b = CameraRays::make(cam, world, 1920, 1080);
  ASSERT_TRUE(a.ok() && b.ok());
  for (float x : {0.125f, 960.5f, 1919.875f}) {
    const Ray ra = a.value().at(x, 333.375f), rb = b.value().at(x, 333.375f);
    EXPECT_EQ(std::memcmp(&ra, &rb, sizeof ra), 0);
  }
}

TEST(CameraRays, BadInputIsStatus) {
  Camera cam;
  cam.name = "cam";
  EXPECT_FALSE(CameraRays::make(cam, Mat4{}, 0, 10).ok());
  Mat4 flat;
  flat.at(2, 2) = 0;
  Result<CameraRays> s = CameraRays::make(cam, flat, 10, 10);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("camera 'cam'"), std::string::npos);
  Camera ortho;
  ortho.projection = Projection::kOrthographic;
  ortho.ymag = 0;
  EXPECT_FALSE(CameraRays::make(ortho, Mat4{}, 10, 10).ok());
  Camera wide;
  wide.yfov = 3.2f;
  EXPECT_FALSE(CameraRays::make(wide, Mat4{}, 10, 10).ok());
  Camera clip;
  clip.znear = 2;
  clip.zfar = 1;
  EXPECT_FALSE(CameraRays::make(clip, Mat4{}, 10, 10).ok());
}

}  // namespace
}  // namespace slabfarm
