// EIAS-style Phong lighting (docs/rendering.md; KHR_lights_punctual falloff, docs/scene-import.md §7.1).
#include "slabfarm/phong_lighting.h"

#include <cmath>
#include <limits>

namespace slabfarm {
namespace {

float clamp01(float v) { return std::fmin(std::fmax(v, 0.0f), 1.0f); }  // NaN -> 0

// Distance falloff of point and spot lights: the attenuation polynomial times the glTF range window.
float distanceFalloff(const Light& light, float d) {
  const Vec3 a = light.attenuation;
  float f = 1;
  if (a.x != 0 || a.y != 0 || a.z != 0) {
    const float denom = a.x + a.y * d + a.z * d * d;
    if (!(denom > 0)) return 0;  // a light right on the point (or a bad polynomial) adds nothing
    f = 1 / denom;
  }
  if (light.range > 0) {
    const float r = d / light.range;
    f *= clamp01(1 - r * r * r * r);
  }
  return f;
}

// KHR_lights_punctual's reference cone falloff: linear in the cosine between the half-angles,
// then squared so the edge fades smoothly.
float coneFalloff(const Light& light, float cosAngle) {
  const float cosOuter = std::cos(light.outerCone);
  const float scale = 1 / std::fmax(1e-3f, std::cos(light.innerCone) - cosOuter);
  const float t = clamp01((cosAngle - cosOuter) * scale);
  return t * t;
}

}  // namespace

LightSample sampleLight(const Light& light, const Mat4& lightWorld, Vec3 position) {
  LightSample s;
  // The light shines down its node's -Z; normalising drops node scale, as glTF asks.
  const Vec3 axis = normalize(transformVector(lightWorld, Vec3{0, 0, -1}));
  const Vec3 emitted = light.color * light.intensity;
  if (light.type == LightType::kDirectional) {
    s.directionToLight = -axis;
    s.distance = std::numeric_limits<float>::infinity();
    s.radiance = emitted;
    return s;
  }
  const Vec3 toLight = translationOf(lightWorld) - position;
  const float d = length(toLight);
  s.distance = d;
  if (!(d > 0)) return s;  // on the light: no direction, no contribution
  s.directionToLight = toLight / d;
  float f = distanceFalloff(light, d);
  if (light.type == LightType::kSpot) f *= coneFalloff(light, dot(-s.directionToLight, axis));
  s.radiance = emitted * f;
  return s;
}

PhongTerms shadePhong(const Material& material, Vec3 normal, Vec3 view,
                      std::span<const LightSample> lights, std::span<const float> shadowTransmittance,
                      Vec3 ambientLight) {
  PhongTerms t;
  t.diffuse = material.diffuse;
  t.ambient = material.ambient * ambientLight;
  t.luminance = material.luminance;

  Vec3 n = normalize(normal);
  const Vec3 v = normalize(view);
  t.normal = n;
  if (dot(n, n) == 0 || dot(v, v) == 0) return t;
  t.backFace = dot(n, v) < 0;
  if (t.backFace) {
    if (!material.twoSided) return t;  // one-sided back face: no direct light
    n = -n;
    t.normal = n;
  }

  const float exponent = std::fmax(material.phongExponent, 1.0f);
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const LightSample& ls = lights[i];
    const float nl = dot(n, ls.directionToLight);
    if (!(nl > 0)) continue;  // light behind the surface: neither diffuse nor highlight
    const float transmittance = i < shadowTransmittance.size() ? clamp01(shadowTransmittance[i]) : 1.0f;
    if (transmittance == 0) continue;
    const Vec3 arriving = ls.radiance * transmittance;
    t.lights = t.lights + arriving * nl;
    const Vec3 r = 2 * nl * n - ls.directionToLight;  // mirror of L about N
    const float rv = dot(r, v);
    if (rv > 0) t.specular = t.specular + material.specular * arriving * std::pow(rv, exponent);
  }
  return t;
}

Vec3 shadeColour(const PhongTerms& terms, Vec3 reflection, Vec3 refraction) {
  return terms.diffuse * terms.lights + terms.ambient + terms.specular + terms.luminance + reflection +
         refraction;
}

}  // namespace slabfarm
