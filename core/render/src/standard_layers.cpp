// Standard layers: registration data and the per-sub-pixel fill rules.
#include "standard_layers.h"

#include <cstring>

#include "slabfarm/layer_encoding.h"

namespace slabfarm {
LayerResolve standardLayerResolve(LayerContent content) {
  switch (content) {
    case LayerContent::kCoverage: case LayerContent::kUv: case LayerContent::kMotionBlur:
      return LayerResolve::kBox;
    case LayerContent::kGroupId: return LayerResolve::kMajority;
    case LayerContent::kPixelMask: return LayerResolve::kMaskShare;
    default: return LayerResolve::kFilter;
  }
}

RangeContents& RangeContents::operator+=(const RangeContents& o) {
  hits += o.hits;
  diffuse = diffuse + o.diffuse;
  lights = lights + o.lights;
  luminance = luminance + o.luminance;
  specular = specular + o.specular;
  ambient = ambient + o.ambient;
  reflection = reflection + o.reflection;
  reflBm = reflBm + o.reflBm;
  refraction = refraction + o.refraction;
  fog = fog + o.fog;
  transparency = transparency + o.transparency;
  shade = shade + o.shade;
  uv = {uv.x + o.uv.x, uv.y + o.uv.y};
  uvNatural += o.uvNatural;
  motion = {motion.x + o.motion.x, motion.y + o.motion.y};
  return *this;
}

RangeContents scaledContents(const RangeContents& c, float k) {
  RangeContents s = c;
  s.hits = c.hits * k;
  s.diffuse = c.diffuse * k;
  s.lights = c.lights * k;
  s.luminance = c.luminance * k;
  s.specular = c.specular * k;
  s.ambient = c.ambient * k;
  s.reflection = c.reflection * k;
  s.reflBm = c.reflBm * k;
  s.refraction = c.refraction * k;
  s.fog = c.fog * k;
  s.transparency = c.transparency * k;
  s.shade = c.shade * k;
  s.uv = {c.uv.x * k, c.uv.y * k};
  s.uvNatural = c.uvNatural * k;
  s.motion = {c.motion.x * k, c.motion.y * k};
  return s;
}

RangeContents rangeContents(std::span<const PassShade> passes, int32_t passFirst, int32_t passLast) {
  RangeContents c;
  for (size_t i = 0; i < passes.size(); ++i) {
    const uint32_t pass = static_cast<uint32_t>(i + 1);
    if (!passInRange(passFirst, passLast, pass)) continue;
    const PassShade& p = passes[i];
    const float w = p.weight;
    if (p.hit && c.hits == 0) {  // the first surface inside the range
      c.hits = 1;
      c.diffuse = p.diffuse;
      c.groupId = p.groupId;
      if (p.uvNatural > 0) {
        c.uv = p.uv;
        c.uvNatural = p.uvNatural;
      }
      c.motion = p.motion;
    }
    c.lights = c.lights + p.lights * w;
    c.luminance = c.luminance + p.luminance * w;
    c.specular = c.specular + p.specular * w;
    c.ambient = c.ambient + p.ambient * w;
    c.reflection = c.reflection + p.reflection * w;
    c.reflBm = c.reflBm + p.reflBm * w;
    c.refraction = c.refraction + p.refraction * w;
    c.fog = c.fog + p.fog * w;
    c.shade = c.shade + p.shade * w;
    if (pass >= 2) c.transparency = c.transparency + p.shade * w;
  }
  return c;
}

void standardLayerArgb(LayerContent content, const RangeContents& c, float count, float argb[4]) {
  auto colour = [&](Vec3 v) {
    argb[0] = count;
    argb[1] = v.x;
    argb[2] = v.y;
    argb[3] = v.z;
  };
  switch (content) {
    case LayerContent::kDiffuse: colour(c.diffuse); return;
    case LayerContent::kLights: colour(c.lights); return;
    case LayerContent::kLuminance: colour(c.luminance); return;
    case LayerContent::kSpecular: colour(c.specular); return;
    case LayerContent::kAmbient: colour(c.ambient); return;
    case LayerContent::kReflection: colour(c.reflection); return;
    case LayerContent::kReflBm: colour(c.reflBm); return;
    case LayerContent::kRefraction: colour(c.refraction); return;
    case LayerContent::kFog: colour(c.fog); return;
    case LayerContent::kTransparency: colour(c.transparency); return;
    case LayerContent::kShadeColor: colour(c.shade); return;
    case LayerContent::kCoverage: colour({c.hits, c.hits, c.hits}); return;
    case LayerContent::kGroupId:
      argb[0] = c.groupId ? count : 0;
      argb[1] = float(c.groupId);
      argb[2] = argb[3] = 0;
      return;
    case LayerContent::kUv:
      argb[0] = c.uvNatural;
      argb[1] = c.uv.x;
      argb[2] = c.uv.y;
      argb[3] = 0;
      return;
    case LayerContent::kMotionBlur:
      argb[0] = count;
      argb[1] = c.motion.x;
      argb[2] = c.motion.y;
      argb[3] = 0;
      return;
    case LayerContent::kPixelMask:
    case LayerContent::kCustom:
      argb[0] = argb[1] = argb[2] = argb[3] = 0;
      return;
  }
}

}  // namespace slabfarm
