// EmbreeRecast: side (a) of bench_render — plain Embree 3 casting exactly the rays a render
// recorded (FrameRenderer::recordRays), with nothing of ours around the queries: no shading,
// no hit records, no filter callbacks, no counters. What is left is the floor under a render.
//
// The Embree scene has the layout RayScene (core/render/src/ray_scene.h) gives the renderer, so both
// sides traverse the same BVHs: one child scene per Mesh holding one triangle geometry
// (vertices copied, stride 16), a top scene with one instance per (node, mesh) use carrying
// the node's world transform at time 0, scene flags ROBUST | CONTEXT_FILTER_FUNCTION on all,
// Embree's default (medium) build quality. Only still scenes: rays carry time but the
// instances have one transform (bench_render renders frame 0 with a closed shutter).
// Rays are cast from per-kind index lists into the recording, in recorded order, so a
// "packet" is 16 consecutive rays of one kind (the renderer records a pixel's 16 sub-pixel
// primary rays back to back).
// Ownership: EmbreeRecast owns its Embree scenes and holds the device. Thread contract: cast()
// is const and starts its own worker threads (each sets FTZ/DAZ); one cast() at a time is
// what a benchmark wants, but concurrent calls would be safe.
#pragma once

#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "embree_device.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm::bench {

// How a batch of rays is handed to Embree. Packets take 16 consecutive rays, streams 256.
enum class CastMethod : uint8_t {
  kIntersect1,             // rtcIntersect1 per ray
  kIntersect16,            // rtcIntersect16, COHERENT context
  kIntersect1M,            // rtcIntersect1M, 256-ray AOS stream, INCOHERENT context
  kIntersect1MCoherent,    // the same with the COHERENT context flag
  kOccluded1,              // rtcOccluded1 per ray
  kOccluded16,             // rtcOccluded16, COHERENT context
  kOccluded1M,             // rtcOccluded1M, 256-ray stream, INCOHERENT
  kOccluded1MCoherent,     // rtcOccluded1M, COHERENT
  kOccludedNpCoherent,     // rtcOccludedNp, 256-ray SOA stream, COHERENT
};
const char* castMethodName(CastMethod method);  // "rtcIntersect16", "rtcOccluded1M/coherent", ...
// Candidates for closest-hit kinds (primary, reflection, refraction) and for shadow rays.
std::vector<CastMethod> intersectMethods();
std::vector<CastMethod> occludedMethods();

// What (a) casts separately: the renderer's four ray kinds, and the rays that continue a walk
// past a translucent surface (any kind; the renderer casts them one at a time).
constexpr int kCastKinds = kRenderRayKinds + 1;
constexpr int kPassContinuation = kRenderRayKinds;
const char* castKindName(int kind);  // renderRayKindName, or "pass" for kPassContinuation

// The recorded rays of one render split by kind: indices into `rays`, in recorded order.
struct RaysByKind {
  std::vector<RecordedRay> rays;
  std::array<std::vector<uint32_t>, kCastKinds> index;
  std::array<uint64_t, kRenderRayKinds> rendererKinds{};  // as the renderer counts them
};
// Splits a recording (kinds out of range are an error naming the ray).
Result<RaysByKind> splitByKind(std::vector<RecordedRay> rays);

struct CastResult {
  double seconds = 0;  // wall clock, thread start to last join
  uint64_t rays = 0;
  uint64_t hits = 0;   // closest-hit: some geometry hit; shadow: occluded
};

class EmbreeRecast {
 public:
  // Builds (and commits) the scene on `device`; the build is Embree's, timed by the caller.
  static Result<std::unique_ptr<EmbreeRecast>> build(std::shared_ptr<EmbreeDevice> device, const Scene& scene);
  ~EmbreeRecast();
  EmbreeRecast(const EmbreeRecast&) = delete;
  EmbreeRecast& operator=(const EmbreeRecast&) = delete;

  // Casts rays.rays[i] for every i of `indices` with `method` on `threads` threads (chunks of
  // consecutive indices handed out dynamically).
  CastResult cast(const RaysByKind& rays, const std::vector<uint32_t>& indices, CastMethod method,
                  uint32_t threads) const;

  uint64_t triangleCount() const { return triangles_; }
  size_t instanceCount() const { return instances_; }

 private:
  EmbreeRecast() = default;
  std::shared_ptr<EmbreeDevice> device_;
  std::vector<RTCScene> meshScenes_;
  RTCScene top_ = nullptr;
  uint64_t triangles_ = 0;  // summed over instances
  size_t instances_ = 0;
};

}  // namespace slabfarm::bench
