// SubpixelTracer: primary packets, Phong passes, shadows, reflection, refraction, fog.
#include "subpixel_tracer.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "slabfarm/phong_lighting.h"

namespace slabfarm {
namespace {

constexpr uint32_t kMaxMaskSkips = 16;  // alpha-masked cut-outs a ray may pass per pass

// Self-intersection margin at p: relative to the coordinates' magnitude, as float spacing is.
float epsilonAt(Vec3 p) {
  const float m = std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z), 1.0f});
  return 1e-4f * m;
}

Vec3 reflectDir(Vec3 d, Vec3 n) { return d - n * (2 * dot(d, n)); }

void record(TraceScratch& s, const Ray& r, RayKind kind, bool passContinuation = false) {
  if (!s.record) return;
  RecordedRay rr{{r.origin.x, r.origin.y, r.origin.z},
                 {r.direction.x, r.direction.y, r.direction.z},
                 r.tnear, r.tfar, r.time,
                 static_cast<uint8_t>(static_cast<uint8_t>(kind) | (passContinuation ? kRecordedPassContinuation : 0))};
  s.record->push_back(rr);
}

bool isZero(Vec3 v) { return v.x == 0 && v.y == 0 && v.z == 0; }

}  // namespace

struct SubpixelTracer::Surface {
  Vec3 position;
  Vec3 normal;     // shading normal, unit, the mesh's front side
  Vec3 geometric;  // unit geometric normal, front side
  const Material* material = nullptr;
  Vec3 diffuseTint{1, 1, 1};
  Vec3 luminanceTint{1, 1, 1};
  float opacity = 1;  // effective: 1 for opaque surfaces
  bool cutOut = false;  // alpha mask says: not there
  Vec2 uv{0, 0};
  bool naturalUv = false;
  bool textured = false;  // it has a texture at its uv (the tints depend on the point)
};

RayHit SubpixelTracer::intersect(const Ray& ray, RayKind kind, TraceScratch& s) const {
  record(s, ray, kind);
  return f_.rays->intersect(ray, kind, s.counters);
}

float SubpixelTracer::shadowTransmittance(const Ray& ray, TraceScratch& s) const {
  record(s, ray, RayKind::kShadow);
  return f_.rays->transmittance(ray, RayKind::kShadow, s.counters);
}

Vec3 SubpixelTracer::environment(Vec3 direction) const {
  const Environment& e = f_.scene->environment;
  Vec3 c = e.color * e.intensity;
  if (e.texture >= 0 && !isZero(c)) c = c * f_.textures->environment(e.texture, direction);
  return c;
}

SubpixelTracer::Surface SubpixelTracer::surfaceAt(const RayHit& hit, const Ray& ray, bool sampleTextures) const {
  const Mesh& mesh = f_.scene->meshes[hit.mesh];
  const uint32_t i0 = mesh.indices[3 * hit.triangle], i1 = mesh.indices[3 * hit.triangle + 1],
                 i2 = mesh.indices[3 * hit.triangle + 2];
  const float b0 = 1 - hit.u - hit.v;
  Surface s;
  s.position = ray.origin + ray.direction * hit.t;
  s.geometric = hit.normal;
  const Vec3 nObj = mesh.normals[i0] * b0 + mesh.normals[i1] * hit.u + mesh.normals[i2] * hit.v;
  RayScene::InstanceTransform scratch;
  const RayScene::InstanceTransform& x = f_.rays->instanceTransform(hit, scratch);
  Vec3 n = transformVector(x.normalToWorld, nObj);
  const float len = length(n);
  s.normal = len > 0 && std::isfinite(len) ? n / len : hit.normal;
  s.material = &f_.scene->materials[mesh.material];
  const Material& m = *s.material;
  if (!mesh.uvs.empty()) {
    const Vec2 a = mesh.uvs[i0], b = mesh.uvs[i1], c = mesh.uvs[i2];
    s.uv = {a.x * b0 + b.x * hit.u + c.x * hit.v, a.y * b0 + b.y * hit.u + c.y * hit.v};
    s.naturalUv = true;
  }
  float alpha = m.opacity;
  s.textured = s.naturalUv && (m.diffuseTexture.valid() || m.luminanceTexture.valid());
  if (s.textured && sampleTextures) {
    // Isotropic footprint: the pixel's world size at this distance over the triangle's
    // world-per-uv scale (texture_sampler filters with it).
    const Vec3 pa = transformPoint(x.world, mesh.positions[i0]);
    const Vec3 pb = transformPoint(x.world, mesh.positions[i1]);
    const Vec3 pc = transformPoint(x.world, mesh.positions[i2]);
    const float worldArea = length(cross(pb - pa, pc - pa));
    const Vec2 ua = mesh.uvs[i0], ub = mesh.uvs[i1], uc = mesh.uvs[i2];
    const float uvArea = std::fabs((ub.x - ua.x) * (uc.y - ua.y) - (uc.x - ua.x) * (ub.y - ua.y));
    const float uvPerMetre = worldArea > 0 ? std::sqrt(uvArea / worldArea) : 0;
    const float footprint = f_.orthographic ? f_.pixelFootprint : f_.pixelFootprint * hit.t;
    const float d = uvPerMetre * footprint / static_cast<float>(f_.settings->subpixels);
    const Vec2 dx{d, 0}, dy{0, d};
    if (m.diffuseTexture.valid()) {
      const Vec4 t = f_.textures->sample(m.diffuseTexture.texture, s.uv, dx, dy);
      s.diffuseTint = {t.x, t.y, t.z};
      alpha *= t.w;
    }
    if (m.luminanceTexture.valid()) {
      const Vec4 t = f_.textures->sample(m.luminanceTexture.texture, s.uv, dx, dy);
      s.luminanceTint = {t.x, t.y, t.z};
    }
  }
  switch (m.alphaMode) {
    case AlphaMode::kOpaque: s.opacity = 1; break;
    case AlphaMode::kMask: s.opacity = 1; s.cutOut = !(alpha >= m.alphaCutoff); break;
    case AlphaMode::kBlend: s.opacity = std::clamp(alpha, 0.0f, 1.0f); break;
  }
  return s;
}

Vec2 SubpixelTracer::motionOf(const RayHit& hit, Vec3 position) const {
  if (!f_.shutterOpen) return {0, 0};
  RayScene::InstanceTransform scratch;
  const Vec3 obj = transformPoint(inverseAffine(f_.rays->instanceTransform(hit, scratch).world), position);
  const Vec3 pOpen = transformPoint(f_.worldOpen[hit.node], obj);
  const Vec3 pClose = transformPoint(f_.worldClose[hit.node], obj);
  float x0, y0, x1, y1;
  if (!f_.cameraOpen.project(pOpen, x0, y0) || !f_.cameraClose.project(pClose, x1, y1)) return {0, 0};
  return {x1 - x0, y1 - y0};
}

float SubpixelTracer::shadowFrom(Vec3 point, const LightSample& ls, float time, TraceScratch& s) const {
  const float eps = epsilonAt(point);
  Ray shadow;
  shadow.origin = point;
  shadow.direction = ls.directionToLight;
  shadow.tnear = eps;
  shadow.tfar = std::isinf(ls.distance) ? std::numeric_limits<float>::infinity()
                                        : std::max(eps, ls.distance * (1 - 1e-4f));
  shadow.time = time;
  return shadowTransmittance(shadow, s);
}

float SubpixelTracer::groupTransmittance(const LaneGroup& g, size_t light, float centroid, TraceScratch& s) const {
  auto laneShadow = [&](uint32_t i) {
    const Ray& r = s.primaryRays[i];
    const Vec3 p = r.origin + r.direction * s.primaryHits[i].t;
    return shadowFrom(p, sampleLight(f_.scene->lights[light], f_.lightWorld[light], p), s.primaryTimes[i], s);
  };
  // The facet's first and last lanes lie at opposite ends of its part of the pixel: a shadow
  // edge that crosses the part almost always separates one of them from the centroid.
  const uint32_t first = g.lead, last = uint32_t(63 - std::countl_zero(g.lanes));
  const float a = laneShadow(first);
  const float b = laneShadow(last);
  if (a == centroid && b == centroid) return centroid;
  // An edge crosses the facet's part of the pixel: every lane's own shadow ray, averaged (the
  // lights term is linear in it), so the edge is anti-aliased as at sub-pixel rate.
  float sum = a + b;
  for (uint64_t bits = g.lanes; bits; bits &= bits - 1) {
    const uint32_t i = uint32_t(std::countr_zero(bits));
    if (i != first && i != last) sum += laneShadow(i);
  }
  return sum / float(g.count);
}

void SubpixelTracer::shadeSurface(const Surface& sf, const Ray& ray, uint32_t depth, float time,
                                  const LaneGroup* group, TraceScratch& s, PassShade& out) const {
  const Scene& scene = *f_.scene;
  const Material& m = *sf.material;
  const Vec3 view = -ray.direction;
  // The side the ray came from: where lights must be, and the normal reflections use.
  const bool front = dot(sf.normal, view) >= 0;
  const Vec3 facing = front ? sf.normal : -sf.normal;
  const bool direct = front || m.twoSided;

  s.lightSamples.resize(scene.lights.size());
  s.transmittance.assign(scene.lights.size(), 0.0f);
  for (size_t l = 0; l < scene.lights.size(); ++l) {
    LightSample& ls = s.lightSamples[l];
    ls = sampleLight(scene.lights[l], f_.lightWorld[l], sf.position);
    if (!direct || isZero(ls.radiance) || dot(facing, ls.directionToLight) <= 0) continue;
    s.transmittance[l] = shadowFrom(sf.position, ls, time, s);
    if (group && group->count > 1) s.transmittance[l] = groupTransmittance(*group, l, s.transmittance[l], s);
  }
  PhongTerms t = shadePhong(m, sf.normal, view, s.lightSamples, s.transmittance, scene.ambient);
  out.diffuse = t.diffuse * sf.diffuseTint;
  out.lights = t.lights;
  out.specular = t.specular;
  out.ambient = t.ambient * sf.diffuseTint;
  out.luminance = t.luminance * sf.luminanceTint;
  out.reflection = out.reflBm = out.refraction = {0, 0, 0};
  if (depth >= f_.settings->rayDepth || (isZero(m.reflectivity) && isZero(m.refraction))) return;
  if (!group || group->count == 1) {
    secondaryRays(sf, ray, depth, time, s, out);
    return;
  }
  // A facet shaded once: what it reflects and refracts still differs from lane to lane (sharp
  // edges seen in a mirror), so each lane casts its own secondary rays from its own point and
  // the facet takes their mean — exactly what the box filter makes of the lanes' own values.
  Vec3 reflection{0, 0, 0}, reflBm{0, 0, 0}, refraction{0, 0, 0};
  for (uint64_t bits = group->lanes; bits; bits &= bits - 1) {
    const uint32_t i = uint32_t(std::countr_zero(bits));
    PassShade lane;
    secondaryRays(surfaceAt(s.primaryHits[i], s.primaryRays[i]), s.primaryRays[i], depth, s.primaryTimes[i], s, lane);
    reflection = reflection + lane.reflection;
    reflBm = reflBm + lane.reflBm;
    refraction = refraction + lane.refraction;
  }
  const float k = float(group->count);
  out.reflection = reflection / k;
  out.reflBm = reflBm / k;
  out.refraction = refraction / k;
}

void SubpixelTracer::secondaryRays(const Surface& sf, const Ray& ray, uint32_t depth, float time, TraceScratch& s,
                                   PassShade& out) const {
  const Material& m = *sf.material;
  const bool front = dot(sf.normal, -ray.direction) >= 0;
  const Vec3 facing = front ? sf.normal : -sf.normal;
  const float eps = epsilonAt(sf.position);
  if (!isZero(m.reflectivity)) {
    Ray r;
    r.origin = sf.position;
    r.direction = normalize(reflectDir(ray.direction, facing));
    r.tnear = eps;
    r.time = time;
    const RayHit h = intersect(r, RayKind::kReflection, s);
    if (h.hit) out.reflection = m.reflectivity * radiance(r, h, RayKind::kReflection, depth + 1, time, s);
    else out.reflBm = m.reflectivity * environment(r.direction);
  }
  if (!isZero(m.refraction)) {
    Vec3 dir = ray.direction;
    if (!m.thinWalled) {
      const bool entering = dot(ray.direction, sf.geometric) < 0;
      const float eta = entering ? 1.0f / m.ior : m.ior;
      const float cosi = -dot(ray.direction, facing);
      const float k = 1 - eta * eta * (1 - cosi * cosi);
      dir = k < 0 ? reflectDir(ray.direction, facing)  // total internal reflection
                  : normalize(ray.direction * eta + facing * (eta * cosi - std::sqrt(k)));
    }
    Ray r;
    r.origin = sf.position;
    r.direction = dir;
    r.tnear = eps;
    r.time = time;
    const RayHit h = intersect(r, RayKind::kRefraction, s);
    out.refraction = m.refraction * (h.hit ? radiance(r, h, RayKind::kRefraction, depth + 1, time, s)
                                           : environment(r.direction));
  }
}

template <class Slot, class OnPass>
void SubpixelTracer::walkPasses(Ray ray, RayHit hit, RayKind kind, uint32_t depth, float time,
                                bool surfaceData, const LaneGroup* group, TraceScratch& s, Slot&& slot,
                                OnPass&& onPass) const {
  const Scene& scene = *f_.scene;
  const uint32_t limit = f_.settings->passes;
  float through = 1, travelled = 0;
  uint32_t skips = 0;
  for (uint32_t count = 0; count < limit;) {
    if (!hit.hit) {
      PassShade& p = slot();
      p = PassShade{};
      p.weight = through;
      p.reflBm = p.shade = environment(ray.direction);
      if (surfaceData && f_.shadeRecords) {
        p.surface.viewDirection = ray.direction * -1.0f;
        p.surface.time = time;
      }
      onPass(p);
      return;
    }
    const bool sharedShading = group && group->count > 1;
    Surface sf = surfaceAt(hit, ray, !sharedShading);
    if (sharedShading && sf.textured) {
      // A facet shaded once still shows its texture as every lane sees it: the tints are the
      // mean of the lanes' own samples (each filtered as one sub-pixel), which the shading is
      // linear in; the centroid samples none.
      Vec3 diffuseTint{0, 0, 0}, luminanceTint{0, 0, 0};
      for (uint64_t bits = group->lanes; bits; bits &= bits - 1) {
        const uint32_t i = uint32_t(std::countr_zero(bits));
        const Surface lane = surfaceAt(s.primaryHits[i], s.primaryRays[i]);
        diffuseTint = diffuseTint + lane.diffuseTint;
        luminanceTint = luminanceTint + lane.luminanceTint;
      }
      sf.diffuseTint = diffuseTint / float(group->count);
      sf.luminanceTint = luminanceTint / float(group->count);
    }
    travelled += hit.t;
    if (!sf.cutOut || ++skips > kMaxMaskSkips) {
      PassShade& p = slot();
      p = PassShade{};
      p.hit = true;
      shadeSurface(sf, ray, depth, time, group, s, p);
      const float a = ++count == limit ? 1.0f : sf.opacity;
      p.weight = through * a;
      const float fogF = fogFactor(scene.fog, travelled);
      const float keep = 1 - fogF;
      p.lights = p.lights * keep;
      p.luminance = p.luminance * keep;
      p.specular = p.specular * keep;
      p.ambient = p.ambient * keep;
      p.reflection = p.reflection * keep;
      p.reflBm = p.reflBm * keep;
      p.refraction = p.refraction * keep;
      p.fog = scene.fog.color * fogF;
      p.shade = passShadeColour(p);
      if (surfaceData) {
        p.groupId = scene.nodes[hit.node].objectId;
        p.uv = sf.uv;
        p.uvNatural = sf.naturalUv ? 1.0f : 0.0f;
        p.motion = motionOf(hit, sf.position);
        p.facet = ((uint64_t(hit.node) << 40) ^ (uint64_t(hit.mesh) << 32) ^ hit.triangle) + 1;
      }
      if (surfaceData && f_.shadeRecords) {
        p.surface.position = sf.position;
        p.surface.normal = sf.normal;
        p.surface.geometricNormal = sf.geometric;
        p.surface.viewDirection = ray.direction * -1.0f;
        p.surface.depth = travelled;
        p.surface.time = time;
        p.surface.material = scene.meshes[hit.mesh].material;
        p.surface.triangle = hit.triangle;
      }
      onPass(p);
      through *= 1 - a;
      if (!(through > 0)) return;
    }
    ray.origin = sf.position;
    ray.tnear = epsilonAt(sf.position);
    ray.tfar = std::numeric_limits<float>::infinity();
    record(s, ray, kind, true);
    hit = f_.rays->intersect(ray, kind, s.counters);
  }
}

Vec3 SubpixelTracer::radiance(Ray ray, RayHit hit, RayKind kind, uint32_t depth, float time,
                              TraceScratch& s) const {
  Vec3 sum{0, 0, 0};
  PassShade pass;
  walkPasses(ray, hit, kind, depth, time, false, nullptr, s, [&]() -> PassShade& { return pass; },
             [&](const PassShade& p) { sum = sum + p.shade * p.weight; });
  return sum;
}

void SubpixelTracer::tracePixel(uint32_t px, uint32_t py, TraceScratch& s) const {
  const RenderSettings& rs = *f_.settings;
  const uint32_t S = static_cast<uint32_t>(rs.subpixels);
  const uint32_t n = S * S;
  s.stride = rs.passes + 1;
  s.passes.resize(size_t(n) * s.stride);
  s.passCount.assign(n, 0);
  s.laneSource.resize(n);
  s.primaryRays.resize(n);
  s.primaryHits.resize(n);
  s.primaryTimes.resize(n);

  // Primary rays, 16 sub-pixels to a packet (one packet per pixel at S = 4).
  std::array<Ray, 16> rays{};
  std::array<RayHit, 16> hits{};
  for (uint32_t base = 0; base < n; base += 16) {
    const uint32_t lanes = std::min<uint32_t>(16, n - base);
    for (uint32_t k = 0; k < lanes; ++k) {
      const uint32_t i = base + k;
      const int32_t sx = static_cast<int32_t>(px * S + i % S), sy = static_cast<int32_t>(py * S + i / S);
      // The cell centre needs no random numbers; only an open shutter draws the lane's time.
      const Sample2 film = SubpixelSamples::cellCentre(sx, sy, int32_t(S));
      const float time = f_.shutterOpen ? f_.samples.at(sx, sy).shutterTime(0, 1) : 0.0f;
      s.primaryTimes[i] = time;
      Ray r = f_.cameraOpen.at(film.u, film.v, time);
      if (f_.cameraMoves) {
        const Ray c = f_.cameraClose.at(film.u, film.v, time);
        r.origin = r.origin + (c.origin - r.origin) * time;
        r.direction = normalize(r.direction + (c.direction - r.direction) * time);
      }
      rays[k] = r;
      record(s, r, RayKind::kPrimary);
    }
    const uint16_t mask = static_cast<uint16_t>(lanes == 16 ? 0xFFFFu : ((1u << lanes) - 1u));
    f_.rays->intersect16(rays, mask, hits, RayKind::kPrimary, s.counters);
    std::copy_n(rays.begin(), lanes, s.primaryRays.begin() + base);
    std::copy_n(hits.begin(), lanes, s.primaryHits.begin() + base);
  }
  groupLanes(n, s);
  for (const LaneGroup& g : s.groups) shadeGroup(g, s);
}

void SubpixelTracer::groupLanes(uint32_t n, TraceScratch& s) const {
  s.groups.clear();
  auto alone = [&](uint32_t i) {
    s.laneSource[i] = i;
    s.groups.push_back(LaneGroup{i, 1, uint64_t(1) << i});
  };
  if (f_.settings->shading == ShadingRate::kSubpixel) {
    for (uint32_t i = 0; i < n; ++i) alone(i);
    return;
  }
  const Scene& scene = *f_.scene;
  // Escaped lanes share one shading only where the environment is the same in every direction
  // (and no shader reads each lane's view direction): then sharing changes nothing.
  const bool escapesShare = scene.environment.texture < 0 && !f_.shadeRecords;
  constexpr uint64_t kEscape = ~uint64_t(0);
  // Group keys of the groups made so far (a pixel shows a few facets: a linear search).
  uint64_t keys[64];
  size_t groupOf[64];
  size_t keyCount = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const RayHit& h = s.primaryHits[i];
    uint64_t key;
    if (!h.hit) {
      if (!escapesShare) {
        alone(i);
        continue;
      }
      key = kEscape;
    } else {
      // Only an opaque first surface is shaded once: behind a translucent or cut-out one each
      // lane sees something of its own.
      if (!f_.meshOpaque[h.mesh]) {
        alone(i);
        continue;
      }
      key = ((uint64_t(h.node) << 40) ^ (uint64_t(h.mesh) << 32) ^ h.triangle) + 1;
    }
    size_t k = 0;
    while (k < keyCount && keys[k] != key) ++k;
    if (k == keyCount) {
      keys[keyCount] = key;
      groupOf[keyCount++] = s.groups.size();
      s.laneSource[i] = i;
      s.groups.push_back(LaneGroup{i, 1, uint64_t(1) << i});
      continue;
    }
    LaneGroup& g = s.groups[groupOf[k]];
    s.laneSource[i] = g.lead;
    g.count += 1;
    g.lanes |= uint64_t(1) << i;
  }
}

void SubpixelTracer::shadeGroup(const LaneGroup& g, TraceScratch& s) const {
  PassShade* out = &s.passes[size_t(g.lead) * s.stride];
  uint32_t count = 0;
  auto slot = [&]() -> PassShade& { return out[count++]; };
  auto none = [](const PassShade&) {};
  const Ray& leadRay = s.primaryRays[g.lead];
  const RayHit& leadHit = s.primaryHits[g.lead];
  if (g.count == 1 || !leadHit.hit) {
    // One lane, or escapes that all see the same environment: the lead's own ray.
    walkPasses(leadRay, leadHit, RayKind::kPrimary, 0, s.primaryTimes[g.lead], true, nullptr, s, slot, none);
  } else {
    // The facet at the centroid of its lanes' hits: their mean point (on the facet's plane, and
    // inside it, since it is convex) seen from their mean origin, with their mean barycentrics
    // and time. Sums run in lane order, so the bytes do not depend on anything else.
    Vec3 origin{0, 0, 0}, point{0, 0, 0};
    float u = 0, v = 0, time = 0;
    for (uint64_t bits = g.lanes; bits; bits &= bits - 1) {
      const uint32_t i = uint32_t(std::countr_zero(bits));
      const Ray& r = s.primaryRays[i];
      const RayHit& h = s.primaryHits[i];
      origin = origin + r.origin;
      point = point + r.origin + r.direction * h.t;
      u += h.u;
      v += h.v;
      time += s.primaryTimes[i];
    }
    const float k = float(g.count);
    origin = origin / k;
    point = point / k;
    Ray ray = leadRay;
    const Vec3 d = point - origin;
    const float t = length(d);
    ray.origin = origin;
    ray.direction = t > 0 ? d / t : leadRay.direction;
    ray.time = time / k;
    RayHit hit = leadHit;
    hit.u = u / k;
    hit.v = v / k;
    hit.t = t > 0 ? t : leadHit.t;
    hit.time = ray.time;
    walkPasses(ray, hit, RayKind::kPrimary, 0, ray.time, true, &g, s, slot, none);
  }
  for (uint64_t bits = g.lanes; bits; bits &= bits - 1) s.passCount[std::countr_zero(bits)] = count;
}

uint64_t facetMaskOf(const TraceScratch& s, uint32_t n, uint64_t facet) {
  uint64_t mask = 0;
  if (facet == 0) return 0;
  for (uint32_t j = 0; j < n; ++j)
    if (s.passCount[j] > 0 && s.lanePasses(j)[0].facet == facet) mask |= uint64_t(1) << j;
  return mask;
}

}  // namespace slabfarm
