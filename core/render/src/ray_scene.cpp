// RayScene: Scene -> Embree child scenes + instances; closest-hit, packet and shadow queries.
#include "ray_scene.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <string>

namespace slabfarm {
namespace {

const RTCSceneFlags kSceneFlags = RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
// Below this transmittance a shadow ray counts as blocked (and stops traversing).
constexpr float kOpaqueTransmittance = 1e-4f;
// Distinct transparent hits remembered per shadow ray to drop repeats (Embree may report a
// primitive twice, e.g. from spatial splits); the intersection_filter tutorial keeps 16. Past
// this many a repeat could count twice.
constexpr std::uint32_t kSeenHits = 64;

// A shadow query's state, reached from the filter through the context pointer (the context is
// the first member, so the cast back is valid).
struct ShadowContext {
  RTCIntersectContext context;
  const void* scene = nullptr;
  float transmittance = 1;
  std::uint32_t seenCount = 0;
  struct Seen {
    std::uint32_t instID, primID;
    float t;
  } seen[kSeenHits];
};

// The same surface crossing again: the same triangle, or another triangle of the same instance at
// the same distance (a ray through a shared edge or vertex reports both neighbours).
bool alreadySeen(const ShadowContext& sc, std::uint32_t instID, std::uint32_t primID, float t) {
  for (std::uint32_t k = 0; k < sc.seenCount; ++k) {
    const ShadowContext::Seen& s = sc.seen[k];
    if (s.instID != instID) continue;
    if (s.primID == primID || std::fabs(s.t - t) <= 1e-5f * std::fmax(1.0f, std::fabs(t))) return true;
  }
  return false;
}

// Shadow opacity of a material: what fraction of light it stops.
float shadowOpacity(const Material& m) {
  switch (m.alphaMode) {
    case AlphaMode::kOpaque: return 1;
    case AlphaMode::kMask: return m.opacity >= m.alphaCutoff ? 1.0f : 0.0f;
    case AlphaMode::kBlend: return std::fmin(1.0f, std::fmax(0.0f, m.opacity));
  }
  return 1;
}

void initRay(const Ray& r, RTCRay& out) {
  out.org_x = r.origin.x;
  out.org_y = r.origin.y;
  out.org_z = r.origin.z;
  out.dir_x = r.direction.x;
  out.dir_y = r.direction.y;
  out.dir_z = r.direction.z;
  out.tnear = r.tnear;
  out.tfar = r.tfar;
  out.time = r.time;
  out.mask = 0xFFFFFFFFu;
  out.id = 0;
  out.flags = 0;
}

Status checkMesh(const Scene& scene, std::size_t i) {
  const Mesh& m = scene.meshes[i];
  const std::string what = "mesh " + std::to_string(i) + " '" + m.name + "'";
  if (m.indices.size() % 3 != 0) return Status::invalidArgument(what + ": index count not a multiple of 3");
  for (std::size_t k = 0; k < m.indices.size(); ++k)
    if (m.indices[k] >= m.positions.size())
      return Status::invalidArgument(what + ": index " + std::to_string(k) + " = " + std::to_string(m.indices[k]) +
                                     " >= vertex count " + std::to_string(m.positions.size()));
  for (std::size_t k = 0; k < m.positions.size(); ++k)
    if (!isFinite(m.positions[k])) return Status::invalidArgument(what + ": vertex " + std::to_string(k) + " not finite");
  if (m.material >= scene.materials.size())
    return Status::invalidArgument(what + ": material " + std::to_string(m.material) + " out of range");
  return Status::ok();
}

bool sameMatrix(const Mat4& a, const Mat4& b) { return std::memcmp(a.m, b.m, sizeof a.m) == 0; }

}  // namespace

Result<std::unique_ptr<RayScene>> RayScene::build(std::shared_ptr<EmbreeDevice> device, const Scene& scene,
                                                  const RaySceneOptions& options) {
  if (!device) return Status::invalidArgument("ray scene: no Embree device");
  std::unique_ptr<RayScene> rs(new RayScene());
  rs->device_ = std::move(device);
  const EmbreeDevice& dev = *rs->device_;
  (void)dev.takeError("");  // start clean: an earlier, unrelated error must not fail this build
  for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
    if (Status s = checkMesh(scene, i); !s.isOk()) return s.withContext("ray scene");
    const Mesh& m = scene.meshes[i];
    RTCScene child = rtcNewScene(dev.handle());
    if (!child) return dev.takeError("ray scene: mesh " + std::to_string(i));
    rs->meshScenes_.push_back(child);  // owned from here on: the destructor releases it
    rtcSetSceneFlags(child, kSceneFlags);
    if (m.triangleCount() > 0) {
      RTCGeometry g = rtcNewGeometry(dev.handle(), RTC_GEOMETRY_TYPE_TRIANGLE);
      if (!g) return dev.takeError("ray scene: mesh " + std::to_string(i) + " '" + m.name + "'");
      // Stride 16: Embree reads 16 bytes from the last vertex, which a float3 array lacks.
      auto* v = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 16, m.positions.size()));
      auto* idx = static_cast<std::uint32_t*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.triangleCount()));
      if (!v || !idx) {
        rtcReleaseGeometry(g);
        return dev.takeError("ray scene: mesh " + std::to_string(i) + " '" + m.name + "'");
      }
      for (std::size_t k = 0; k < m.positions.size(); ++k) {
        v[4 * k + 0] = m.positions[k].x;
        v[4 * k + 1] = m.positions[k].y;
        v[4 * k + 2] = m.positions[k].z;
        v[4 * k + 3] = 0;
      }
      std::memcpy(idx, m.indices.data(), m.indices.size() * sizeof(std::uint32_t));
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(child, g, 0);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(child);
    if (Status s = dev.takeError("ray scene: mesh " + std::to_string(i) + " '" + m.name + "'"); !s.isOk()) return s;
    rs->meshMaterial_.push_back(m.material);
  }
  if (Status s = rs->buildTop(scene, options); !s.isOk()) return s;
  return rs;
}

RayScene::~RayScene() {
  if (top_) rtcReleaseScene(top_);
  for (RTCScene s : meshScenes_) rtcReleaseScene(s);
}

Status RayScene::setShutter(const Scene& scene, const RaySceneOptions& options) {
  if (scene.meshes.size() != meshScenes_.size())
    return Status::invalidArgument("ray scene: new frame has " + std::to_string(scene.meshes.size()) +
                                   " meshes, the built scene " + std::to_string(meshScenes_.size()));
  std::size_t k = 0;
  for (std::uint32_t n = 0; n < scene.nodes.size(); ++n)
    for (std::uint32_t m : scene.nodes[n].meshes) {
      if (k >= instances_.size() || instances_[k].node != n || instances_[k].mesh != m)
        return Status::invalidArgument("ray scene: node " + std::to_string(n) + " '" + scene.nodes[n].name +
                                       "': mesh uses differ from the built scene");
      ++k;
    }
  if (k != instances_.size()) return Status::invalidArgument("ray scene: new frame has fewer mesh instances");
  for (std::size_t i = 0; i < scene.meshes.size(); ++i)
    if (scene.meshes[i].material != meshMaterial_[i] || scene.meshes[i].material >= scene.materials.size())
      return Status::invalidArgument("ray scene: mesh " + std::to_string(i) + ": material differs from the built scene");
  return buildTop(scene, options);
}

Status RayScene::buildTop(const Scene& scene, const RaySceneOptions& options) {
  const EmbreeDevice& dev = *device_;
  if (!(std::isfinite(options.shutterOpen) && std::isfinite(options.shutterClose)) ||
      options.shutterClose < options.shutterOpen)
    return Status::invalidArgument("ray scene: shutter [" + std::to_string(options.shutterOpen) + ", " +
                                   std::to_string(options.shutterClose) + "] is not an interval");
  if (options.timeSteps < 2 || options.timeSteps > RTC_MAX_TIME_STEP_COUNT)
    return Status::invalidArgument("ray scene: timeSteps " + std::to_string(options.timeSteps) + " not in 2..129");
  const std::uint32_t steps = options.shutterClose > options.shutterOpen ? options.timeSteps : 1;
  std::vector<std::vector<Mat4>> world(steps);
  for (std::uint32_t s = 0; s < steps; ++s) {
    const float t = steps == 1 ? options.shutterOpen
                               : options.shutterOpen + (options.shutterClose - options.shutterOpen) *
                                                           static_cast<float>(s) / static_cast<float>(steps - 1);
    world[s] = worldTransforms(scene, t);
  }
  (void)dev.takeError("");
  if (top_) rtcReleaseScene(top_);
  instances_.clear();
  moving_ = false;
  anyTranslucent_ = false;
  top_ = rtcNewScene(dev.handle());
  if (!top_) return dev.takeError("ray scene: top level");
  rtcSetSceneFlags(top_, kSceneFlags);
  for (std::uint32_t n = 0; n < scene.nodes.size(); ++n) {
    bool moves = false;
    for (std::uint32_t s = 1; s < steps; ++s) moves = moves || !sameMatrix(world[s][n], world[0][n]);
    for (std::uint32_t m : scene.nodes[n].meshes) {
      if (m >= meshScenes_.size())
        return Status::invalidArgument("ray scene: node " + std::to_string(n) + " '" + scene.nodes[n].name +
                                       "': mesh " + std::to_string(m) + " out of range");
      RTCGeometry g = rtcNewGeometry(dev.handle(), RTC_GEOMETRY_TYPE_INSTANCE);
      if (!g) return dev.takeError("ray scene: node " + std::to_string(n) + " instance");
      rtcSetGeometryInstancedScene(g, meshScenes_[m]);
      const std::uint32_t used = moves ? steps : 1;
      rtcSetGeometryTimeStepCount(g, used);
      for (std::uint32_t s = 0; s < used; ++s)
        rtcSetGeometryTransform(g, s, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, world[s][n].m);
      rtcCommitGeometry(g);
      const auto id = static_cast<std::uint32_t>(instances_.size());
      rtcAttachGeometryByID(top_, g, id);
      rtcReleaseGeometry(g);
      Instance inst;
      inst.node = n;
      inst.mesh = m;
      inst.opacity = shadowOpacity(scene.materials[scene.meshes[m].material]);
      inst.geometry = rtcGetGeometry(top_, id);
      inst.moves = moves;
      inst.still.world = world[0][n];
      inst.still.normalToWorld = normalMatrix(inst.still.world);
      inst.stillSign = determinant3(inst.still.world) < 0 ? -1.0f : 1.0f;
      anyTranslucent_ = anyTranslucent_ || inst.opacity < 1;
      instances_.push_back(inst);
      moving_ = moving_ || moves;
    }
  }
  rtcCommitScene(top_);
  return dev.takeError("ray scene: top level");
}

void RayScene::fillHit(std::uint32_t instID, std::uint32_t primID, float u, float v, float t, Vec3 ng, float time,
                       RayHit& hit) const {
  const Instance& inst = instances_[instID];
  hit.hit = true;
  hit.node = inst.node;
  hit.mesh = inst.mesh;
  hit.triangle = primID;
  hit.u = u;
  hit.v = v;
  hit.t = t;
  // Embree returns an instanced hit's Ng in the mesh's own space, on the side where vertices
  // 0, 1, 2 run counter-clockwise (tested). To world space by the inverse transpose of the
  // transform at the ray's time; a mirroring transform also flips which side is counter-clockwise.
  hit.instance = instID;
  hit.time = time;
  InstanceTransform scratch;
  const InstanceTransform& x = instanceTransform(hit, scratch);
  const float sign = !inst.moves ? inst.stillSign : determinant3(x.world) < 0 ? -1.0f : 1.0f;
  hit.normal = normalize(transformVector(x.normalToWorld, ng) * sign);
}

const RayScene::InstanceTransform& RayScene::instanceTransform(const RayHit& hit, InstanceTransform& scratch) const {
  const Instance& inst = instances_[hit.instance];
  if (!inst.moves) return inst.still;
  rtcGetGeometryTransform(inst.geometry, hit.time, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, scratch.world.m);
  scratch.normalToWorld = normalMatrix(scratch.world);
  return scratch;
}

RayHit RayScene::intersect(const Ray& ray, RayKind kind, RayCounters& counters) const {
  ++counters[kind];
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(16) RTCRayHit rh;
  initRay(ray, rh.ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(top_, &ctx, &rh);
  RayHit out;
  if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID && rh.hit.instID[0] < instances_.size())
    fillHit(rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v, rh.ray.tfar, {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z},
            ray.time, out);
  return out;
}

void RayScene::intersect16(const std::array<Ray, 16>& rays, std::uint16_t validMask, std::array<RayHit, 16>& hits,
                           RayKind kind, RayCounters& counters) const {
  counters[kind] += static_cast<std::uint64_t>(std::popcount(validMask));
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    const Ray& r = rays[static_cast<std::size_t>(i)];
    valid[i] = (validMask >> i) & 1 ? -1 : 0;
    rh.ray.org_x[i] = r.origin.x;
    rh.ray.org_y[i] = r.origin.y;
    rh.ray.org_z[i] = r.origin.z;
    rh.ray.dir_x[i] = r.direction.x;
    rh.ray.dir_y[i] = r.direction.y;
    rh.ray.dir_z[i] = r.direction.z;
    rh.ray.tnear[i] = r.tnear;
    rh.ray.tfar[i] = r.tfar;
    rh.ray.time[i] = r.time;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, top_, &ctx, &rh);
  for (std::size_t i = 0; i < 16; ++i) {
    hits[i] = RayHit{};
    if (valid[i] && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID && rh.hit.instID[0][i] < instances_.size())
      fillHit(rh.hit.instID[0][i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], rh.ray.tfar[i],
              {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]}, rays[i].time, hits[i]);
  }
}

void RayScene::occlusionFilter(const RTCFilterFunctionNArguments* args) {
  auto* sc = reinterpret_cast<ShadowContext*>(args->context);
  const auto* self = static_cast<const RayScene*>(sc->scene);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    const std::uint32_t instID = RTCHitN_instID(args->hit, args->N, i, 0);
    const std::uint32_t primID = RTCHitN_primID(args->hit, args->N, i);
    const float opacity = instID < self->instances_.size() ? self->instances_[instID].opacity : 1.0f;
    if (opacity >= 1) {  // opaque: accept, the ray is blocked
      sc->transmittance = 0;
      continue;
    }
    args->valid[i] = 0;  // transparent: reject, so traversal goes on to the other blockers
    const float t = RTCRayN_tfar(args->ray, args->N, i);  // the candidate's distance, in a filter
    if (alreadySeen(*sc, instID, primID, t)) continue;
    if (sc->seenCount < kSeenHits) sc->seen[sc->seenCount++] = {instID, primID, t};
    sc->transmittance *= 1 - opacity;
    if (sc->transmittance < kOpaqueTransmittance) {
      sc->transmittance = 0;
      args->valid[i] = -1;  // nearly nothing gets through: stop here
    }
  }
}

float RayScene::transmittance(const Ray& ray, RayKind kind, RayCounters& counters) const {
  if (!anyTranslucent_) return occluded(ray, kind, counters) ? 0.0f : 1.0f;  // no filter needed
  ++counters[kind];
  ShadowContext sc;
  rtcInitIntersectContext(&sc.context);
  sc.context.filter = &RayScene::occlusionFilter;
  sc.scene = this;
  alignas(16) RTCRay r;
  initRay(ray, r);
  rtcOccluded1(top_, &sc.context, &r);
  return r.tfar == -std::numeric_limits<float>::infinity() ? 0.0f : sc.transmittance;
}

bool RayScene::occluded(const Ray& ray, RayKind kind, RayCounters& counters) const {
  ++counters[kind];
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(16) RTCRay r;
  initRay(ray, r);
  rtcOccluded1(top_, &ctx, &r);
  return r.tfar == -std::numeric_limits<float>::infinity();
}

}  // namespace slabfarm
