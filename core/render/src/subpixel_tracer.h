// SubpixelTracer: traces the S x S sub-pixels of one pixel and shades every Phong transparency
// pass of each into the sixteen standard properties (docs/rendering.md, docs/rendering.md).
//
// Pass p shades the p-th surface along the primary ray; its weight is
// w_p = a_p * prod_{q<p}(1 - a_q), where a is the surface's opacity and the last pass the limit
// allows counts as opaque (nothing is lost behind it). A ray that escapes ends the list with an
// "escape" pass that sees the environment with the remaining weight. Colour properties of a pass
// are already fog-attenuated (x (1 - f)); `fog` is f * fogColor; `shade` is the pass's final
// colour (diffuse * lights + the other colour properties + fog). Reflection and refraction are
// traced recursively up to settings.rayDepth; a reflected ray that escapes counts as refl_bm.
//
// Ownership: the tracer borrows everything in its FrameContext (owned by FrameRenderer), which
// must outlive it. Thread contract: tracePixel is const; each thread passes its own TraceScratch.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "camera_rays.h"
#include "ray_scene.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/math.h"
#include "slabfarm/phong_lighting.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/sample_sequence.h"
#include "slabfarm/scene.h"
#include "slabfarm/texture_sampler.h"

namespace slabfarm {

// The properties of one Phong pass of one sub-pixel.
struct PassShade {
  bool hit = false;   // false: the escape pass (the ray left the scene)
  float weight = 0;   // w_p
  Vec3 diffuse{0, 0, 0};  // not fog-attenuated: the surface's colour
  Vec3 lights{0, 0, 0}, luminance{0, 0, 0}, specular{0, 0, 0}, ambient{0, 0, 0};
  Vec3 reflection{0, 0, 0}, reflBm{0, 0, 0}, refraction{0, 0, 0};
  Vec3 fog{0, 0, 0};
  Vec3 shade{0, 0, 0};  // the pass's final colour, unweighted
  uint32_t groupId = 0;
  Vec2 uv{0, 0};
  float uvNatural = 0;
  Vec2 motion{0, 0};   // film pixels moved from shutter open to close
  uint64_t facet = 0;  // 0 = none; else identifies (node, mesh, triangle)
  // What a layer shader's EIShaderShadeRec describes (primary passes only).
  struct Surface {
    Vec3 position{0, 0, 0}, normal{0, 0, 0}, geometricNormal{0, 0, 0};
    Vec3 viewDirection{0, 0, 0};  // unit, from the surface towards the camera
    float depth = 0;              // distance along the primary ray to this surface
    float time = 0;               // shutter time 0..1
    uint32_t material = 0, triangle = 0;
  } surface;
};

// A pass's shade colour from its colour properties (docs/rendering.md; the properties are already
// fog-attenuated, `fog` is f * fogColor).
inline Vec3 passShadeColour(const PassShade& p) {
  return p.diffuse * p.lights + p.ambient + p.specular + p.luminance + p.reflection + p.reflBm +
         p.refraction + p.fog;
}

// Everything of one frame the tracer reads.
struct FrameContext {
  const Scene* scene = nullptr;
  const RayScene* rays = nullptr;
  const TextureSampler* textures = nullptr;
  const RenderSettings* settings = nullptr;
  SampleSequence samples = SampleSequence::create(0, 0, 1).value();
  CameraRays cameraOpen = CameraRays::make(Camera{}, Mat4{}, 1, 1).value();
  CameraRays cameraClose = cameraOpen;
  bool cameraMoves = false;
  bool shutterOpen = false;             // shutter > 0: rays get times, motion vectors exist
  std::vector<Mat4> worldOpen, worldClose;  // node transforms at shutter open / close
  std::vector<Mat4> lightWorld;             // by Scene::lights index, at shutter open
  float pixelFootprint = 0;  // world size of a pixel at distance 1 (perspective) or absolute
  bool orthographic = false;
  bool shadeRecords = false;  // fill PassShade::surface (layer shaders read it; else skipped)
  std::vector<char> meshOpaque;  // by Scene::meshes: its material is opaque (facet shading groups it)
};

// Lanes (sub-pixels) of one pixel that share one shading: under ShadingRate::kFacet the lanes
// whose first surface is the same opaque facet (shaded once at their centroid), or the lanes
// that escaped to an untextured environment; otherwise one lane alone.
struct LaneGroup {
  uint32_t lead = 0;   // the lane whose passes the group's lanes read (its lowest lane)
  uint32_t count = 0;  // lanes in the group
  uint64_t lanes = 0;  // bit i: lane i belongs to it
};

// Per-thread working memory and counters.
struct TraceScratch {
  RayCounters counters;
  std::vector<RecordedRay>* record = nullptr;  // when set, every ray cast is appended
  std::vector<LightSample> lightSamples;
  std::vector<float> transmittance;
  // Output of tracePixel: sub-pixel i (row-major inside the pixel) has passCount[i] passes at
  // passes[laneSource[i] * stride ...] (its group's lead; itself when shaded alone). The groups
  // partition the lanes, in the order of their leads.
  std::vector<PassShade> passes;
  std::vector<uint32_t> passCount;
  std::vector<uint32_t> laneSource;
  std::vector<LaneGroup> groups;
  uint32_t stride = 0;
  // Primary rays of the pixel being traced (sized by tracePixel).
  std::vector<Ray> primaryRays;
  std::vector<RayHit> primaryHits;
  std::vector<float> primaryTimes;

  std::span<const PassShade> lanePasses(uint32_t lane) const {
    return {&passes[size_t(laneSource[lane]) * stride], passCount[lane]};
  }
  std::span<PassShade> lanePasses(uint32_t lane) {
    return {&passes[size_t(laneSource[lane]) * stride], passCount[lane]};
  }
};

// The sub-pixels of the pixel last traced into `s` (bits, row-major inside it, n of them) whose
// first surface is `facet`; 0 for facet 0 (nothing hit).
uint64_t facetMaskOf(const TraceScratch& s, uint32_t n, uint64_t facet);

class SubpixelTracer {
 public:
  explicit SubpixelTracer(const FrameContext& frame) : f_(frame) {}
  // Traces pixel (px, py): fills scratch's passes, passCount, laneSource and groups for its S*S
  // sub-pixels, shading at the rate settings.shading asks.
  void tracePixel(uint32_t px, uint32_t py, TraceScratch& scratch) const;

 private:
  struct Surface;
  RayHit intersect(const Ray& ray, RayKind kind, TraceScratch& s) const;
  float shadowTransmittance(const Ray& ray, TraceScratch& s) const;
  // `sampleTextures` false: the tints stay 1 (a facet group samples its lanes instead).
  Surface surfaceAt(const RayHit& hit, const Ray& ray, bool sampleTextures = true) const;
  Vec3 environment(Vec3 direction) const;
  // Shades a surface: fills the colour properties of `out` (unattenuated, unweighted). With a
  // group of several lanes (a facet shaded once at their centroid), the secondary rays are
  // still each lane's own and averaged.
  void shadeSurface(const Surface& surface, const Ray& ray, uint32_t depth, float time,
                    const LaneGroup* group, TraceScratch& s, PassShade& out) const;
  // Transmittance from `point` towards the light sampled there.
  float shadowFrom(Vec3 point, const LightSample& ls, float time, TraceScratch& s) const;
  // A facet group's transmittance towards `light`, given the centroid's: the centroid's where
  // the group's first and last lanes agree with it, else the mean over every lane.
  float groupTransmittance(const LaneGroup& g, size_t light, float centroid, TraceScratch& s) const;
  // Reflection and refraction of one surface point (depth < settings.rayDepth).
  void secondaryRays(const Surface& surface, const Ray& ray, uint32_t depth, float time, TraceScratch& s,
                     PassShade& out) const;
  // The Phong passes along `ray` whose first hit is `hit`, front to back: each surface shaded
  // (weights, fog-attenuated properties, shade), then the escape pass if the ray leaves the
  // scene. Each pass is written into slot() (a PassShade& where it should live, so primary
  // passes are built in place) and then handed to onPass(const PassShade&). `surfaceData`: also
  // fill group ID, UV, motion and facet (primary rays; the layers read them). The same walk
  // serves primary passes and the transparent surfaces secondary rays cross.
  // `group`: the lanes a primary walk's first (opaque) surface is shaded for, at their centroid;
  // null for one ray's own walk.
  template <class Slot, class OnPass>
  void walkPasses(Ray ray, RayHit hit, RayKind kind, uint32_t depth, float time, bool surfaceData,
                  const LaneGroup* group, TraceScratch& s, Slot&& slot, OnPass&& onPass) const;
  // Groups the pixel's lanes for facet shading (ShadingRate::kFacet) or one lane each.
  void groupLanes(uint32_t n, TraceScratch& s) const;
  // The passes of group g into its lead's slots (the centroid of its lanes when several).
  void shadeGroup(const LaneGroup& g, TraceScratch& s) const;
  // Radiance arriving along `ray` whose first hit is `first` (through transparent surfaces).
  Vec3 radiance(Ray ray, RayHit first, RayKind kind, uint32_t depth, float time,
                TraceScratch& s) const;
  Vec2 motionOf(const RayHit& hit, Vec3 position) const;

  const FrameContext& f_;
};

}  // namespace slabfarm
