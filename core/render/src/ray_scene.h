// RayScene: a Scene (scene.h) as Embree 3 geometry over one shutter interval, and its ray queries.
//
// Layout: one child scene per Mesh holding one triangle geometry (vertices copied once), and a
// top scene with one instance per (node, mesh) use, in node order, carrying the node's world
// transform (the hierarchy is flattened: Embree here has one instance level). A node whose world
// transform changes over the shutter gets RaySceneOptions::timeSteps transforms (motion blur);
// a still node gets one. setShutter() rebuilds only the top scene, for a new frame.
// Scene flags: ROBUST (watertight edges for coverage) and CONTEXT_FILTER_FUNCTION (transparent
// shadows) on the top scene and every child scene.
// Ray time is the fraction of the shutter in [0, 1]. Counters are the caller's (one RayCounters
// per render thread, summed at the end), so queries share nothing writable.
// Ownership: RayScene owns its Embree scenes and holds a shared_ptr to the device.
// Thread contract: queries are const and safe from any number of threads; setShutter() must not
// overlap any query (Embree forbids changing a scene while it is traced).
#pragma once

#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "embree_device.h"
#include "slabfarm/math.h"
#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm {

enum class RayKind : std::uint8_t { kPrimary, kShadow, kReflection, kRefraction };
constexpr int kRayKindCount = 4;

// Rays cast, by kind (for the render benchmark, which re-casts exactly these).
struct RayCounters {
  std::array<std::uint64_t, kRayKindCount> count{};
  std::uint64_t& operator[](RayKind k) { return count[static_cast<std::size_t>(k)]; }
  std::uint64_t operator[](RayKind k) const { return count[static_cast<std::size_t>(k)]; }
  RayCounters& operator+=(const RayCounters& o) {
    for (std::size_t i = 0; i < count.size(); ++i) count[i] += o.count[i];
    return *this;
  }
  std::uint64_t total() const { return count[0] + count[1] + count[2] + count[3]; }
};

struct Ray {
  Vec3 origin;
  Vec3 direction;  // need not be unit; t is in units of |direction|
  float tnear = 0;
  float tfar = std::numeric_limits<float>::infinity();
  float time = 0;  // fraction of the shutter, [0, 1]
};

// What a ray hit. Valid only when hit; indices refer to the Scene the RayScene was built from.
struct RayHit {
  bool hit = false;
  std::uint32_t node = 0;      // Scene::nodes index
  std::uint32_t mesh = 0;      // Scene::meshes index
  std::uint32_t triangle = 0;  // triangle of that mesh (indices[3*triangle ..])
  float u = 0, v = 0;          // barycentrics: point = (1-u-v)*p0 + u*p1 + v*p2
  float t = 0;                 // ray parameter of the hit
  Vec3 normal;                 // world-space unit geometric normal, on the side where the
                               // triangle's vertices run counter-clockwise (glTF's front)
  std::uint32_t instance = 0;  // which instance (for instanceTransform)
  float time = 0;              // the ray's time (a moving instance's transform depends on it)
};

struct RaySceneOptions {
  float shutterOpen = 0;   // scene time (seconds) of ray time 0
  float shutterClose = 0;  // scene time of ray time 1; == open: no motion blur
  std::uint32_t timeSteps = 2;  // transforms per moving node, 2..129 (linearly interpolated)
};

class RayScene {
 public:
  static Result<std::unique_ptr<RayScene>> build(std::shared_ptr<EmbreeDevice> device, const Scene& scene,
                                                 const RaySceneOptions& options);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  // New world transforms for another frame or shutter; the meshes are not rebuilt. `scene` must
  // have the same meshes and node->mesh uses as at build() (only transforms and animation change).
  Status setShutter(const Scene& scene, const RaySceneOptions& options);

  // Closest hit of one ray (incoherent: reflection, refraction, or single primary rays).
  RayHit intersect(const Ray& ray, RayKind kind, RayCounters& counters) const;
  // Closest hits of 16 coherent rays (one 4x4-sub-pixel pixel); lanes whose bit in `validMask`
  // is clear are not cast and come back as misses.
  void intersect16(const std::array<Ray, 16>& rays, std::uint16_t validMask, std::array<RayHit, 16>& hits,
                   RayKind kind, RayCounters& counters) const;
  // Transmittance along the ray between tnear and tfar: the product of (1 - opacity) over the
  // distinct surfaces crossed (material opacity; opaque and alpha-masked-out rules of scene.h);
  // 0 as soon as an opaque surface blocks. Counted as `kind` (normally kShadow).
  float transmittance(const Ray& ray, RayKind kind, RayCounters& counters) const;
  // True when anything at all blocks the ray (transparency ignored).
  bool occluded(const Ray& ray, RayKind kind, RayCounters& counters) const;

  // The world transform of a hit's instance at the hit's time and its normal matrix (inverse
  // transpose). Still instances return their cached pair; moving ones are computed into
  // `scratch`, which the result may then refer to.
  struct InstanceTransform {
    Mat4 world, normalToWorld;
  };
  const InstanceTransform& instanceTransform(const RayHit& hit, InstanceTransform& scratch) const;

  std::size_t instanceCount() const { return instances_.size(); }
  bool moving() const { return moving_; }  // some instance has more than one time step
  const EmbreeDevice& device() const { return *device_; }

 private:
  struct Instance {
    std::uint32_t node = 0, mesh = 0;
    float opacity = 1;     // shadow transmittance is 1 - opacity
    RTCGeometry geometry = nullptr;  // the instance, owned by top_; for its transform at a time
    bool moves = false;
    InstanceTransform still;  // a still instance's transforms, computed once per shutter
    float stillSign = 1;      // -1 where `still` mirrors (flips which side is counter-clockwise)
  };
  RayScene() = default;
  Status buildTop(const Scene& scene, const RaySceneOptions& options);
  void fillHit(std::uint32_t instID, std::uint32_t primID, float u, float v, float t, Vec3 ng, float time,
               RayHit& hit) const;
  static void occlusionFilter(const RTCFilterFunctionNArguments* args);

  std::shared_ptr<EmbreeDevice> device_;
  std::vector<RTCScene> meshScenes_;  // per Scene::meshes
  std::vector<std::uint32_t> meshMaterial_;
  std::vector<Instance> instances_;   // by instID
  RTCScene top_ = nullptr;
  bool moving_ = false;
  bool anyTranslucent_ = false;  // some instance lets light through: shadows need the filter
};

}  // namespace slabfarm
