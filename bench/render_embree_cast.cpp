// EmbreeRecast: the plain Embree scene (RayScene's layout) and the recorded rays cast through
// Embree's single-ray, packet and stream calls.
#include "render_embree_cast.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <thread>

namespace slabfarm::bench {
namespace {

const RTCSceneFlags kSceneFlags = RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
constexpr uint32_t kStream = 256;  // rays per stream call, as in docs/benchmarks.md "Reference measurements"
// Indices a worker takes at a time: a multiple of the packet and stream sizes, small enough
// to balance two threads, large enough that the atomic is never contended.
constexpr size_t kChunk = 16 * kStream;

void initContext(RTCIntersectContext& ctx, bool coherent) {
  rtcInitIntersectContext(&ctx);
  ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
}

void initRay(const RecordedRay& r, RTCRay& out) {
  out.org_x = r.origin[0];
  out.org_y = r.origin[1];
  out.org_z = r.origin[2];
  out.dir_x = r.direction[0];
  out.dir_y = r.direction[1];
  out.dir_z = r.direction[2];
  out.tnear = r.tnear;
  out.tfar = r.tfar;
  out.time = r.time;
  out.mask = 0xFFFFFFFFu;
  out.id = 0;
  out.flags = 0;
}

// One lane of an RTCRay16 (also the ray half of an RTCRayHit16).
void initLane(const RecordedRay& r, RTCRay16& p, int i) {
  p.org_x[i] = r.origin[0];
  p.org_y[i] = r.origin[1];
  p.org_z[i] = r.origin[2];
  p.dir_x[i] = r.direction[0];
  p.dir_y[i] = r.direction[1];
  p.dir_z[i] = r.direction[2];
  p.tnear[i] = r.tnear;
  p.tfar[i] = r.tfar;
  p.time[i] = r.time;
  p.mask[i] = 0xFFFFFFFFu;
  p.id[i] = static_cast<unsigned>(i);
  p.flags[i] = 0;
}

constexpr float kOccludedTfar = -std::numeric_limits<float>::infinity();

// Casts rays[idx[begin..end)] with one method; returns the hits.
uint64_t castRange(RTCScene scene, const std::vector<RecordedRay>& rays, const uint32_t* idx, size_t n,
                   CastMethod method) {
  uint64_t hits = 0;
  RTCIntersectContext ctx;
  switch (method) {
    case CastMethod::kIntersect1: {
      initContext(ctx, false);
      for (size_t k = 0; k < n; ++k) {
        alignas(16) RTCRayHit rh;
        initRay(rays[idx[k]], rh.ray);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        hits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      }
      break;
    }
    case CastMethod::kOccluded1: {
      initContext(ctx, false);
      for (size_t k = 0; k < n; ++k) {
        alignas(16) RTCRay r;
        initRay(rays[idx[k]], r);
        rtcOccluded1(scene, &ctx, &r);
        hits += r.tfar == kOccludedTfar;
      }
      break;
    }
    case CastMethod::kIntersect16: {
      initContext(ctx, true);
      for (size_t k = 0; k < n; k += 16) {
        const int lanes = static_cast<int>(std::min<size_t>(16, n - k));
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        for (int i = 0; i < 16; ++i) {
          valid[i] = i < lanes ? -1 : 0;
          initLane(rays[idx[k + static_cast<size_t>(i < lanes ? i : 0)]], rh.ray, i);
          rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
          rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(valid, scene, &ctx, &rh);
        for (int i = 0; i < lanes; ++i) hits += rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
      }
      break;
    }
    case CastMethod::kOccluded16: {
      initContext(ctx, true);
      for (size_t k = 0; k < n; k += 16) {
        const int lanes = static_cast<int>(std::min<size_t>(16, n - k));
        alignas(64) RTCRay16 r;
        alignas(64) int valid[16];
        for (int i = 0; i < 16; ++i) {
          valid[i] = i < lanes ? -1 : 0;
          initLane(rays[idx[k + static_cast<size_t>(i < lanes ? i : 0)]], r, i);
        }
        rtcOccluded16(valid, scene, &ctx, &r);
        for (int i = 0; i < lanes; ++i) hits += r.tfar[i] == kOccludedTfar;
      }
      break;
    }
    case CastMethod::kIntersect1M:
    case CastMethod::kIntersect1MCoherent: {
      initContext(ctx, method == CastMethod::kIntersect1MCoherent);
      alignas(64) RTCRayHit rh[kStream];
      for (size_t k = 0; k < n; k += kStream) {
        const auto m = static_cast<unsigned>(std::min<size_t>(kStream, n - k));
        for (unsigned i = 0; i < m; ++i) {
          initRay(rays[idx[k + i]], rh[i].ray);
          rh[i].hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rh[i].hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect1M(scene, &ctx, rh, m, sizeof(RTCRayHit));
        for (unsigned i = 0; i < m; ++i) hits += rh[i].hit.geomID != RTC_INVALID_GEOMETRY_ID;
      }
      break;
    }
    case CastMethod::kOccluded1M:
    case CastMethod::kOccluded1MCoherent: {
      initContext(ctx, method == CastMethod::kOccluded1MCoherent);
      alignas(64) RTCRay r[kStream];
      for (size_t k = 0; k < n; k += kStream) {
        const auto m = static_cast<unsigned>(std::min<size_t>(kStream, n - k));
        for (unsigned i = 0; i < m; ++i) initRay(rays[idx[k + i]], r[i]);
        rtcOccluded1M(scene, &ctx, r, m, sizeof(RTCRay));
        for (unsigned i = 0; i < m; ++i) hits += r[i].tfar == kOccludedTfar;
      }
      break;
    }
    case CastMethod::kOccludedNpCoherent: {
      initContext(ctx, true);
      alignas(64) float ox[kStream], oy[kStream], oz[kStream], dx[kStream], dy[kStream], dz[kStream];
      alignas(64) float tn[kStream], tf[kStream], tm[kStream];
      alignas(64) unsigned mask[kStream], id[kStream], flags[kStream];
      RTCRayNp np{ox, oy, oz, tn, dx, dy, dz, tm, tf, mask, id, flags};
      for (size_t k = 0; k < n; k += kStream) {
        const auto m = static_cast<unsigned>(std::min<size_t>(kStream, n - k));
        for (unsigned i = 0; i < m; ++i) {
          const RecordedRay& r = rays[idx[k + i]];
          ox[i] = r.origin[0];
          oy[i] = r.origin[1];
          oz[i] = r.origin[2];
          dx[i] = r.direction[0];
          dy[i] = r.direction[1];
          dz[i] = r.direction[2];
          tn[i] = r.tnear;
          tf[i] = r.tfar;
          tm[i] = r.time;
          mask[i] = 0xFFFFFFFFu;
          id[i] = i;
          flags[i] = 0;
        }
        rtcOccludedNp(scene, &ctx, &np, m);
        for (unsigned i = 0; i < m; ++i) hits += tf[i] == kOccludedTfar;
      }
      break;
    }
  }
  return hits;
}

}  // namespace

const char* castMethodName(CastMethod method) {
  switch (method) {
    case CastMethod::kIntersect1: return "rtcIntersect1";
    case CastMethod::kIntersect16: return "rtcIntersect16/coherent";
    case CastMethod::kIntersect1M: return "rtcIntersect1M/incoherent";
    case CastMethod::kIntersect1MCoherent: return "rtcIntersect1M/coherent";
    case CastMethod::kOccluded1: return "rtcOccluded1";
    case CastMethod::kOccluded16: return "rtcOccluded16/coherent";
    case CastMethod::kOccluded1M: return "rtcOccluded1M/incoherent";
    case CastMethod::kOccluded1MCoherent: return "rtcOccluded1M/coherent";
    case CastMethod::kOccludedNpCoherent: return "rtcOccludedNp/coherent";
  }
  return "?";
}

std::vector<CastMethod> intersectMethods() {
  return {CastMethod::kIntersect1, CastMethod::kIntersect16, CastMethod::kIntersect1M,
          CastMethod::kIntersect1MCoherent};
}

std::vector<CastMethod> occludedMethods() {
  return {CastMethod::kOccluded1, CastMethod::kOccluded16, CastMethod::kOccluded1M, CastMethod::kOccluded1MCoherent,
          CastMethod::kOccludedNpCoherent};
}

const char* castKindName(int kind) { return kind == kPassContinuation ? "pass" : renderRayKindName(kind); }

Result<RaysByKind> splitByKind(std::vector<RecordedRay> rays) {
  if (rays.size() > std::numeric_limits<uint32_t>::max())
    return Status::invalidArgument("recorded rays: " + std::to_string(rays.size()) + " rays, more than 2^32 - 1");
  RaysByKind out;
  std::array<size_t, kCastKinds> counts{};
  auto castKind = [](const RecordedRay& r) {
    return (r.kind & kRecordedPassContinuation) ? size_t(kPassContinuation) : size_t(r.kind);
  };
  for (size_t i = 0; i < rays.size(); ++i) {
    const uint8_t kind = rays[i].kind & uint8_t(~kRecordedPassContinuation);
    if (kind >= kRenderRayKinds)
      return Status::invalidArgument("recorded rays: ray " + std::to_string(i) + ": kind " +
                                     std::to_string(rays[i].kind) + " unknown");
    ++counts[castKind(rays[i])];
    ++out.rendererKinds[kind];
  }
  for (int k = 0; k < kCastKinds; ++k) out.index[static_cast<size_t>(k)].reserve(counts[static_cast<size_t>(k)]);
  for (size_t i = 0; i < rays.size(); ++i) out.index[castKind(rays[i])].push_back(static_cast<uint32_t>(i));
  out.rays = std::move(rays);
  return out;
}

Result<std::unique_ptr<EmbreeRecast>> EmbreeRecast::build(std::shared_ptr<EmbreeDevice> device, const Scene& scene) {
  if (!device) return Status::invalidArgument("embree recast: no device");
  std::unique_ptr<EmbreeRecast> r(new EmbreeRecast());
  r->device_ = std::move(device);
  const RTCDevice dev = r->device_->handle();
  (void)r->device_->takeError("");
  for (size_t i = 0; i < scene.meshes.size(); ++i) {
    const Mesh& m = scene.meshes[i];
    const std::string what = "embree recast: mesh " + std::to_string(i) + " '" + m.name + "'";
    for (uint32_t v : m.indices)
      if (v >= m.positions.size())
        return Status::invalidArgument(what + ": index " + std::to_string(v) + " out of range");
    RTCScene child = rtcNewScene(dev);
    if (!child) return r->device_->takeError(what);
    r->meshScenes_.push_back(child);
    rtcSetSceneFlags(child, kSceneFlags);
    if (m.triangleCount() > 0) {
      RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 16, m.positions.size()));
      auto* idx = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.triangleCount()));
      if (!v || !idx) {
        rtcReleaseGeometry(g);
        return r->device_->takeError(what);
      }
      for (size_t k = 0; k < m.positions.size(); ++k) {
        v[4 * k + 0] = m.positions[k].x;
        v[4 * k + 1] = m.positions[k].y;
        v[4 * k + 2] = m.positions[k].z;
        v[4 * k + 3] = 0;
      }
      std::memcpy(idx, m.indices.data(), m.indices.size() * sizeof(uint32_t));
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(child, g, 0);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(child);
    if (Status s = r->device_->takeError(what); !s.isOk()) return s;
  }
  const std::vector<Mat4> world = worldTransforms(scene, 0);
  r->top_ = rtcNewScene(dev);
  if (!r->top_) return r->device_->takeError("embree recast: top scene");
  rtcSetSceneFlags(r->top_, kSceneFlags);
  uint32_t id = 0;
  for (size_t n = 0; n < scene.nodes.size(); ++n)
    for (uint32_t m : scene.nodes[n].meshes) {
      if (m >= r->meshScenes_.size())
        return Status::invalidArgument("embree recast: node " + std::to_string(n) + ": mesh " + std::to_string(m) +
                                       " out of range");
      RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(g, r->meshScenes_[m]);
      rtcSetGeometryTimeStepCount(g, 1);
      rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT4X4_COLUMN_MAJOR, world[n].m);
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(r->top_, g, id++);
      rtcReleaseGeometry(g);
      r->triangles_ += scene.meshes[m].triangleCount();
    }
  r->instances_ = id;
  rtcCommitScene(r->top_);
  if (Status s = r->device_->takeError("embree recast: top scene"); !s.isOk()) return s;
  return r;
}

EmbreeRecast::~EmbreeRecast() {
  if (top_) rtcReleaseScene(top_);
  for (RTCScene s : meshScenes_) rtcReleaseScene(s);
}

CastResult EmbreeRecast::cast(const RaysByKind& rays, const std::vector<uint32_t>& indices, CastMethod method,
                              uint32_t threads) const {
  CastResult result;
  result.rays = indices.size();
  std::atomic<size_t> next{0};
  std::vector<uint64_t> hits(std::max<uint32_t>(threads, 1), 0);
  auto work = [&](size_t t) {
    enableFlushDenormalsToZero();  // per thread, as Embree asks (denormals slow traversal)
    uint64_t h = 0;
    for (;;) {
      const size_t begin = next.fetch_add(kChunk, std::memory_order_relaxed);
      if (begin >= indices.size()) break;
      const size_t n = std::min(kChunk, indices.size() - begin);
      h += castRange(top_, rays.rays, indices.data() + begin, n, method);
    }
    hits[t] = h;
  };
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (size_t t = 1; t < hits.size(); ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  for (uint64_t h : hits) result.hits += h;
  return result;
}

}  // namespace slabfarm::bench
