// FrameRenderer: renders the frames of one scene as a sequence of slabs in this process — the
// "Camera" of the Multi-Layers document. It loads the job's layer shaders (the bundled
// `standard` one for settings.layers first) and runs their InitLayers. For each slab it traces
// every sub-pixel (Phong transparency passes, reflection/refraction, fog, environment), gives
// the standard layers their sub-pixel values, runs the shaders' SlabLayers and FillLayers per
// pass, anti-aliases every layer into final pixels (per pixel while tracing for the box filter
// and data layers, through sub-pixel storage otherwise) and encodes them as PSD channel rows (a
// SlabResult). assembleFrame turns a frame's slab results into the PsdDocument;
// renderProcessedLayers runs the Proc phase (docs/rendering.md, docs/shader-api.md).
//
// Every output byte is a function of (scene, settings, frame) only: not of the slab split, the
// thread count or the order slabs are rendered in (docs/rendering.md; a test holds it).
// Ownership: a FrameRenderer owns its ray scene, texture system, layer registry and the loaded
// shaders; it keeps a copy of the Scene. SlabResults own their encoded rows.
// Thread contract: one caller at a time per FrameRenderer (setFrame, renderSlab); renderSlab
// runs its steps on the process's thread pool (thread_pool.h), on at most settings.threads
// threads, the calling thread among them. Separate FrameRenderers may run at once.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/psd_document.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/scene.h"
#include "slabfarm/slab_result.h"
#include "slabfarm/status.h"

namespace slabfarm {

// One ray as Embree took it (for the render benchmark, which re-casts exactly these).
struct RecordedRay {
  float origin[3];
  float direction[3];
  float tnear, tfar, time;
  uint8_t kind;  // 0..3 as renderRayKindName, | kRecordedPassContinuation
};
// Set in RecordedRay::kind on a ray that continues a walk past a translucent or cut-out surface
// (the next transparency pass): counted as its kind, cast alone rather than in a packet.
inline constexpr uint8_t kRecordedPassContinuation = 0x80;

// The kernels Embree runs on this CPU with `threads` render threads ("avx2", ...): what a
// worker's hello reports. Creates the process's device for the call (docs/farm.md).
Result<std::string> rayTracingIsa(uint32_t threads);

class FrameRenderer {
 public:
  // Validates the settings, picks the camera, builds the ray scene for frame settings.frameFirst,
  // loads the shaders (standard for settings.layers, then settings.shaders) and runs their
  // InitLayers. Errors name the setting, the scene or the shader.
  static Result<std::unique_ptr<FrameRenderer>> create(const Scene& scene,
                                                       const RenderSettings& settings);
  ~FrameRenderer();
  FrameRenderer(const FrameRenderer&) = delete;
  FrameRenderer& operator=(const FrameRenderer&) = delete;

  // Moves to another frame: new transforms, camera and shutter; meshes are not rebuilt.
  Status setFrame(int32_t frame);
  int32_t frame() const;

  const RenderSettings& settings() const;
  const LayerRegistry& layers() const;
  // The pixel rows per slab: settings.slabRows, or chosen from the memory budget when 0.
  uint32_t slabRows() const;
  // The bytes a slab keeps per pixel row (stored sub-pixels, shader passes): a slab of H rows
  // holds about H times this while it renders (the farm's slab planner bounds H with it).
  uint64_t storedBytesPerRow() const;
  // Whether the camera the frames render through is a perspective one (shadePerspectiveFlag).
  bool perspective() const;
  // The ISA Embree runs (recorded in the render log for reproducibility).
  std::string isa() const;
  // Non-fatal problems found while setting up (unreadable textures, ...), one line each.
  const std::vector<std::string>& warnings() const;

  // The PSD file the current frame goes to: the shaders' shaderFullPSDName (made absolute).
  void setOutputPath(const std::string& psdPath);

  // Renders pixel rows [y0, y1) of the current frame. REQUIRES y0 < y1 <= height.
  Result<SlabResult> renderSlab(uint32_t y0, uint32_t y1);

  // The Proc phase of the current frame (spec §6): one EIShaderProcLayers render per
  // LFLAG_PROCESS layer, anti-aliased and encoded like the other layers; by registry index,
  // empty for the other layers. `cancelled` is polled at every line the shader writes;
  // `status` gets the shader's status string and its progress.
  Result<std::vector<EncodedLayerChannels>> renderProcessedLayers(
      const std::function<bool()>& cancelled = {},
      const std::function<void(const std::string& status, uint32_t lines, uint32_t total)>& status = {});

  // Calls every shader's EIShaderCleanup (the end of the job); the first non-zero return.
  Status finishShaders();

  // While set, every ray cast is appended to `sink` (benchmark use; single-threaded renders
  // append in a fixed order, multi-threaded ones in any order). nullptr stops recording.
  void recordRays(std::vector<RecordedRay>* sink);

 private:
  struct Impl;
  explicit FrameRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace slabfarm
