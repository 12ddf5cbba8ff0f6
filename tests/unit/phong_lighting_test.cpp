// Phong lighting against closed-form ground truths (docs/testing-render.md "Ground truths"): the Lambert plane
// under a point light (cos^3 law, absolute I/h^2), KHR spot cone and range window, directional
// lux, shadow transmittance, the mirror-direction highlight, the shade identity, back faces.
#include "slabfarm/phong_lighting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "vec3_expect.h"

namespace slabfarm {
namespace {

Light pointLight(float intensity) {
  Light l;
  l.type = LightType::kPoint;
  l.intensity = intensity;
  return l;
}

Mat4 at(Vec3 p) { return trsMatrix(p, Quat{}, {1, 1, 1}); }

// A light at `p` shining straight down (-Y); up is -Z because +Y would be parallel.
Mat4 downFrom(Vec3 p) { return lookAlong(p, {0, -1, 0}, {0, 0, -1}); }

// Pure Lambert material: diffuse 1, nothing else, so shadeColour == lights.
Material lambert() {
  Material m;
  m.diffuse = {1, 1, 1};
  m.specular = {0, 0, 0};
  m.ambient = {0, 0, 0};
  return m;
}

// The "lights" term of a plane point with normal +Y seen from straight above.
Vec3 planeLights(const Light& light, const Mat4& world, Vec3 p) {
  const LightSample s = sampleLight(light, world, p);
  return shadePhong(lambert(), {0, 1, 0}, {0, 1, 0}, {&s, 1}, {}, {}).lights;
}

TEST(PhongLightingTest, LambertPlaneFollowsCosCubed) {
  const float intensity = 10, h = 2;
  const Light light = pointLight(intensity);
  const Mat4 world = at({0, h, 0});
  const Vec3 e0 = planeLights(light, world, {0, 0, 0});
  expectNear(e0, Vec3{1, 1, 1} * (intensity / (h * h)));  // E(0) = I / h^2
  const Vec3 eh = planeLights(light, world, {h, 0, 0});
  const float ratio = eh.x / e0.x;  // E(h)/E(0) = cos^3(45 deg)
  EXPECT_NEAR(ratio, 0.35355f, 0.01f * 0.35355f);
  // The whole curve E(s) = I h / (h^2 + s^2)^(3/2), also off-axis in z.
  for (float s : {0.5f, 1.0f, 3.0f, 7.0f}) {
    const float expected = intensity * h / std::pow(h * h + s * s, 1.5f);
    EXPECT_NEAR(planeLights(light, world, {0, 0, s}).y, expected, 1e-5f * intensity) << s;
  }
  // Doubling the height quarters the peak.
  EXPECT_NEAR(planeLights(light, at({0, 2 * h, 0}), {0, 0, 0}).x, e0.x / 4, 1e-6f);
  // The light colour stays in the lights term.
  Light red = light;
  red.color = {1, 0.5f, 0};
  expectNear(planeLights(red, world, {0, 0, 0}), Vec3{1, 0.5f, 0} * e0.x);
}

TEST(PhongLightingTest, PointLightSampleAndAttenuation) {
  Light light = pointLight(8);
  const LightSample s = sampleLight(light, at({1, 2, 3}), {1, 2, 1});
  expectNear(s.directionToLight, {0, 0, 1});
  EXPECT_FLOAT_EQ(s.distance, 2);
  expectNear(s.radiance, Vec3{2, 2, 2});
  // Node scale changes neither intensity nor range.
  light.range = 5;
  const Vec3 unscaled = sampleLight(light, at({0, 0, 0}), {3, 0, 0}).radiance;
  const Vec3 scaled = sampleLight(light, trsMatrix({}, Quat{}, {4, 4, 4}), {3, 0, 0}).radiance;
  expectNear(scaled, unscaled);
  // All-zero attenuation: no distance falloff.
  light.range = 0;
  light.attenuation = {0, 0, 0};
  expectNear(sampleLight(light, at({0, 0, 0}), {0, 0, 30}).radiance, Vec3{8, 8, 8});
  // Constant + linear + quadratic.
  light.attenuation = {1, 0.5f, 0.25f};
  expectNear(sampleLight(light, at({0, 0, 0}), {0, 2, 0}).radiance, Vec3{8, 8, 8} / (1 + 1 + 1));
  // A point on the light gets nothing (no direction to speak of).
  light.attenuation = {0, 0, 1};
  expectNear(sampleLight(light, at({1, 1, 1}), {1, 1, 1}).radiance, Vec3{0, 0, 0});
}

TEST(PhongLightingTest, RangeWindow) {
  Light light = pointLight(16);
  light.range = 4;
  const Mat4 world = at({0, 0, 0});
  // clamp(1 - (d/range)^4, 0, 1) / d^2 at d = 2: (1 - 1/16) * 16 / 4.
  EXPECT_NEAR(sampleLight(light, world, {2, 0, 0}).radiance.x, 0.9375f * 4, 1e-5f);
  EXPECT_NEAR(sampleLight(light, world, {0, 3, 0}).radiance.x, (1 - 81.0f / 256) * 16 / 9, 1e-5f);
  EXPECT_EQ(sampleLight(light, world, {0, 0, 4}).radiance.x, 0);
  EXPECT_EQ(sampleLight(light, world, {5, 0, 0}).radiance.x, 0);
  // Without range the same point is lit.
  light.range = 0;
  EXPECT_NEAR(sampleLight(light, world, {5, 0, 0}).radiance.x, 16.0f / 25, 1e-6f);
}

TEST(PhongLightingTest, SpotConeInsideBetweenOutside) {
  Light spot = pointLight(9);
  spot.type = LightType::kSpot;
  spot.innerCone = 0.2f;
  spot.outerCone = 0.4f;
  const Vec3 origin{0, 3, 0};
  const Mat4 world = downFrom(origin);
  const float d = 3;
  auto pointAtAngle = [&](float a) { return origin + Vec3{std::sin(a), -std::cos(a), 0} * d; };
  const float full = 9 / (d * d);
  EXPECT_NEAR(sampleLight(spot, world, pointAtAngle(0)).radiance.x, full, 1e-5f);
  EXPECT_NEAR(sampleLight(spot, world, pointAtAngle(0.15f)).radiance.x, full, 1e-5f);
  // Between the half-angles: KHR's linear-in-cosine factor, squared.
  const float t = (std::cos(0.3f) - std::cos(0.4f)) / (std::cos(0.2f) - std::cos(0.4f));
  const float between = sampleLight(spot, world, pointAtAngle(0.3f)).radiance.x;
  EXPECT_NEAR(between, full * t * t, 1e-4f * full);
  EXPECT_GT(between, 0);
  EXPECT_LT(between, full);
  EXPECT_EQ(sampleLight(spot, world, pointAtAngle(0.45f)).radiance.x, 0);
  EXPECT_EQ(sampleLight(spot, world, origin + Vec3{0, 1, 0}).radiance.x, 0);  // behind the spot
  // The cone follows the node's rotation: tilted 0.3 rad about Z, the 0.3 point is on axis.
  const Mat4 tilted = trsMatrix(origin, quatFromAxisAngle({0, 0, 1}, 0.3f), {1, 1, 1}) *
                      trsMatrix({}, quatFromAxisAngle({1, 0, 0}, -1.5707964f), {1, 1, 1});
  EXPECT_NEAR(sampleLight(spot, tilted, pointAtAngle(0.3f)).radiance.x, full, 1e-4f);
}

TEST(PhongLightingTest, DirectionalIsLuxWithoutFalloff) {
  Light sun;
  sun.type = LightType::kDirectional;
  sun.intensity = 3;
  sun.color = {1, 0.5f, 0.25f};
  sun.range = 1;  // ignored for directional lights
  const float tilt = 0.5f;
  const Mat4 world = trsMatrix({5, 5, 5}, quatFromAxisAngle({0, 0, 1}, tilt), {1, 1, 1}) * downFrom({});
  for (Vec3 p : {Vec3{0, 0, 0}, Vec3{100, -20, 7}}) {
    const LightSample s = sampleLight(sun, world, p);
    EXPECT_EQ(s.distance, std::numeric_limits<float>::infinity());
    expectNear(s.radiance, Vec3{3, 1.5f, 0.75f});
    expectNear(s.directionToLight, {-std::sin(tilt), std::cos(tilt), 0});
    // Plane illuminance: E_perp * cos(theta).
    expectNear(planeLights(sun, world, p), Vec3{3, 1.5f, 0.75f} * std::cos(tilt));
  }
}

TEST(PhongLightingTest, ShadowTransmittanceScalesLightsAndSpecular) {
  Material m;
  m.specular = {0.5f, 0.5f, 0.5f};
  m.phongExponent = 8;
  const std::vector<LightSample> lights = {{normalize(Vec3{1, 1, 0}), 2, {4, 4, 4}},
                                           {normalize(Vec3{-1, 2, 0}), 3, {1, 2, 3}}};
  const Vec3 n{0, 1, 0}, v = normalize(Vec3{-1, 1, 0});
  const PhongTerms open = shadePhong(m, n, v, lights, {}, {0.1f, 0.1f, 0.1f});
  const std::vector<float> quarter = {0.25f, 0.25f};
  const PhongTerms shadowed = shadePhong(m, n, v, lights, quarter, {0.1f, 0.1f, 0.1f});
  EXPECT_GT(open.lights.x, 0);
  EXPECT_GT(open.specular.x, 0);
  expectNear(shadowed.lights, open.lights * 0.25f);
  expectNear(shadowed.specular, open.specular * 0.25f);
  expectNear(shadowed.ambient, open.ambient);  // shadows block direct light only
  // One light fully blocked leaves exactly the other one.
  const std::vector<float> firstBlocked = {0, 1};
  const PhongTerms one = shadePhong(m, n, v, lights, firstBlocked, {});
  const PhongTerms secondOnly = shadePhong(m, n, v, {&lights[1], 1}, {}, {});
  expectNear(one.lights, secondOnly.lights);
  expectNear(one.specular, secondOnly.specular);
}

TEST(PhongLightingTest, SpecularPeaksAtTheMirrorDirection) {
  Material m;
  m.specular = {0.5f, 0.25f, 1};
  m.phongExponent = 20;
  const Vec3 n{0, 1, 0};
  const Vec3 l = normalize(Vec3{1, 2, 0});
  const LightSample s{l, 1, {2, 2, 2}};
  const Vec3 mirror = 2 * dot(n, l) * n - l;
  const PhongTerms peak = shadePhong(m, n, mirror, {&s, 1}, {}, {});
  expectNear(peak.specular, Vec3{0.5f, 0.25f, 1} * 2);  // (R.V)^n = 1: no normalisation
  // Every other view direction sees less; (R.V)^n exactly.
  for (float a = -1.2f; a <= 1.2f; a += 0.1f) {
    const Vec3 v{std::sin(a), std::cos(a), 0};
    const float rv = std::fmax(0.0f, dot(mirror, v));
    const PhongTerms t = shadePhong(m, n, v, {&s, 1}, {}, {});
    EXPECT_NEAR(t.specular.z, 2 * std::pow(rv, 20.0f), 1e-5f) << a;
    EXPECT_LE(t.specular.z, peak.specular.z + 1e-6f) << a;
  }
  // A light below the surface gives neither diffuse nor highlight.
  const LightSample below{normalize(Vec3{1, -2, 0}), 1, {2, 2, 2}};
  const PhongTerms none = shadePhong(m, n, normalize(Vec3{-1, 2, 0}), {&below, 1}, {}, {});
  expectNear(none.lights, {0, 0, 0});
  expectNear(none.specular, {0, 0, 0});
}

TEST(PhongLightingTest, ShadeColourIsTheSumOfTerms) {
  Material m;
  m.diffuse = {0.6f, 0.3f, 0.2f};
  m.specular = {0.2f, 0.2f, 0.2f};
  m.phongExponent = 4;
  m.ambient = {0.5f, 0.4f, 0.3f};
  m.luminance = {0.05f, 0.1f, 0.15f};
  const LightSample s{normalize(Vec3{0.3f, 1, 0.2f}), 2, {3, 2.5f, 2}};
  const PhongTerms t = shadePhong(m, {0, 1, 0}, normalize(Vec3{-0.2f, 1, 0}), {&s, 1}, {}, {0.2f, 0.3f, 0.4f});
  expectNear(t.diffuse, m.diffuse);
  expectNear(t.ambient, Vec3{0.1f, 0.12f, 0.12f});
  expectNear(t.luminance, m.luminance);
  EXPECT_GT(t.specular.x, 0);
  const Vec3 reflection{0.01f, 0.02f, 0.03f}, refraction{0.3f, 0.2f, 0.1f};
  const Vec3 c = shadeColour(t, reflection, refraction);
  const Vec3 sum = t.diffuse * t.lights + t.ambient + t.specular + t.luminance + reflection + refraction;
  EXPECT_EQ(c.x, sum.x);
  EXPECT_EQ(c.y, sum.y);
  EXPECT_EQ(c.z, sum.z);
  // Non-unit inputs are normalised, so scaling them changes nothing.
  const PhongTerms scaled = shadePhong(m, {0, 7, 0}, normalize(Vec3{-0.2f, 1, 0}) * 3.0f, {&s, 1}, {},
                                       {0.2f, 0.3f, 0.4f});
  expectNear(scaled.lights, t.lights);
  expectNear(scaled.specular, t.specular);
}

TEST(PhongLightingTest, BackFaceRules) {
  Material m = lambert();
  m.specular = {0.5f, 0.5f, 0.5f};
  m.ambient = {1, 1, 1};
  m.luminance = {0.25f, 0.25f, 0.25f};
  const Vec3 n{0, 1, 0};
  const Vec3 below{0, -1, 0};  // viewer and light both under the plane
  const LightSample s{below, 1, {2, 2, 2}};
  const Vec3 ambient{0.1f, 0.1f, 0.1f};

  m.twoSided = false;
  const PhongTerms one = shadePhong(m, n, below, {&s, 1}, {}, ambient);
  EXPECT_TRUE(one.backFace);
  expectNear(one.lights, {0, 0, 0});
  expectNear(one.specular, {0, 0, 0});
  expectNear(one.ambient, ambient);  // ambient and emission do not depend on the side
  expectNear(one.luminance, m.luminance);

  m.twoSided = true;
  const PhongTerms two = shadePhong(m, n, below, {&s, 1}, {}, ambient);
  EXPECT_TRUE(two.backFace);
  expectNear(two.normal, below);
  expectNear(two.lights, {2, 2, 2});
  expectNear(two.specular, {1, 1, 1});
  // A two-sided back face is not lit by a light on the front side.
  const LightSample above{n, 1, {2, 2, 2}};
  expectNear(shadePhong(m, n, below, {&above, 1}, {}, ambient).lights, {0, 0, 0});
  // Front faces behave the same either way.
  const PhongTerms front = shadePhong(m, n, n, {&above, 1}, {}, ambient);
  EXPECT_FALSE(front.backFace);
  expectNear(front.lights, {2, 2, 2});
  // A zero normal gets no direct light.
  expectNear(shadePhong(m, {0, 0, 0}, n, {&above, 1}, {}, ambient).lights, {0, 0, 0});
}

}  // namespace
}  // namespace slabfarm
