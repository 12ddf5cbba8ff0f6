// EIAS-style Phong lighting of one surface point: per-light samples and the separate terms.
//
// sampleLight turns one KHR_lights_punctual light (point, spot, directional) into what reaches a
// surface point: the unit direction towards the light, its distance and the radiance scale
// (colour * intensity * distance and cone falloff). shadePhong combines the samples with a
// Material into the EIAS terms that the layers show one by one, and shadeColour adds them up:
//   shade = diffuse * lights + ambient + specular + luminance + reflection + refraction.
// Shadows are not traced here: the caller passes one transmittance per light (0 = blocked).
// Units, the missing 1/pi and the back-face rules are in docs/shading.md.
//
// Everything is a pure function of its arguments on small values: no ownership, no state,
// callable from any number of threads.
#pragma once

#include <span>

#include "slabfarm/math.h"
#include "slabfarm/scene.h"

namespace slabfarm {

// What one light delivers to one surface point, before N.L and shadows.
struct LightSample {
  Vec3 directionToLight{0, 0, 1};  // unit, from the point towards the light
  float distance = 0;              // to the light in metres; +infinity for directional lights
  // colour * intensity * falloff: irradiance at normal incidence (lux-like units); zero when the
  // light cannot reach the point (outside the cone or range, or the point sits on the light).
  Vec3 radiance{0, 0, 0};
};

// The light at `lightWorld` (its node's world transform: origin = position, -Z = direction; node
// scale changes neither intensity nor range) seen from `position`. Point and spot: intensity /
// (x + y*d + z*d^2) with light.attenuation = (x, y, z) (all zero: no distance falloff), times the
// range window clamp(1 - (d/range)^4, 0, 1) when range > 0; spot also times the KHR cone factor
// t^2, t = clamp((cos(angle) - cos(outer)) / max(1e-3, cos(inner) - cos(outer)), 0, 1).
// Directional: intensity in lux with no falloff, range ignored.
LightSample sampleLight(const Light& light, const Mat4& lightWorld, Vec3 position);

// The EIAS terms of one surface point. Colours are linear RGB.
struct PhongTerms {
  Vec3 lights{0, 0, 0};     // sum of radiance * max(0, N.L) * transmittance, with light colours
  Vec3 diffuse{0, 0, 0};    // the material's diffuse colour (textures multiply it later)
  Vec3 specular{0, 0, 0};   // sum of specular * max(0, R.V)^n * radiance * transmittance
  Vec3 ambient{0, 0, 0};    // material ambient * scene ambient light
  Vec3 luminance{0, 0, 0};  // emitted radiance, independent of lights
  Vec3 normal{0, 0, 1};     // the unit normal that was shaded (flipped for two-sided back faces)
  bool backFace = false;    // the point was seen from behind its normal
};

// Shades a point with unit-or-not `normal` (the surface's front side) seen along `view` (from
// the point towards the eye). lights[i] is shadowed by shadowTransmittance[i] in [0, 1]; a light
// without an entry (the span is shorter, e.g. empty) is unshadowed. Seen from behind: a two-sided
// material flips the normal towards the viewer; a one-sided one gets no direct light (lights and
// specular zero) but keeps ambient and luminance. A zero normal or view also gets no direct light.
PhongTerms shadePhong(const Material& material, Vec3 normal, Vec3 view,
                      std::span<const LightSample> lights, std::span<const float> shadowTransmittance,
                      Vec3 ambientLight);

// diffuse * lights + ambient + specular + luminance + reflection + refraction. `reflection` and
// `refraction` are the already weighted traced contributions (reflectivity * traced colour, ...).
Vec3 shadeColour(const PhongTerms& terms, Vec3 reflection, Vec3 refraction);

}  // namespace slabfarm
