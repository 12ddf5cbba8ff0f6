// ShaderSet: the layer shaders of one render job in one process, and the layers they create —
// what every process that renders or assembles a frame holds (docs/shader-api.md). load() loads the
// bundled `standard` shader for settings.layers, then settings.shaders in order, runs their
// InitLayers into one LayerRegistry and checks that the host can render every layer
// (docs/shader-api.md, "Layers the host refuses"). processFrame() is a frame's Proc phase;
// finish() calls every shader's Cleanup. FrameRenderer renders slabs with a ShaderSet; a farm
// master that only assembles frames uses one on its own.
//
// Ownership: owns the shader instances and the registry.
// Thread contract: one caller at a time (the API's serial calls); FrameRenderer's render
// threads call FillLayers through shaders() concurrently, which the API allows.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/layer_shader.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

// What the Proc phase needs to know of the frame besides the settings.
struct ProcFrame {
  std::string psdPath;     // shaderFullPSDName: the frame's output PSD
  bool perspective = true; // the camera's projection (shadePerspectiveFlag)
  std::function<bool()> cancelled;  // polled at every line a shader writes
  // The shader's status string and its lines written of the total.
  std::function<void(const std::string& status, uint32_t lines, uint32_t total)> status;
};

class ShaderSet {
 public:
  // Errors name the shader (and the layer).
  static Result<std::unique_ptr<ShaderSet>> load(const RenderSettings& settings);
  ~ShaderSet();
  ShaderSet(const ShaderSet&) = delete;
  ShaderSet& operator=(const ShaderSet&) = delete;

  const LayerRegistry& registry() const { return registry_; }
  const std::vector<std::unique_ptr<LayerShader>>& shaders() const { return shaders_; }
  // The shader that created layer `id` (nullptr for none).
  LayerShader* creatorOf(uint32_t id) const;

  // One EIShaderProcLayers render per LFLAG_PROCESS layer, anti-aliased and encoded like the
  // other layers at the settings' depth; by registry index, empty for the other layers.
  Result<std::vector<EncodedLayerChannels>> processFrame(const ProcFrame& frame);

  // Calls every shader's EIShaderCleanup; the first non-zero return.
  Status finish();

 private:
  ShaderSet() = default;
  Status checkLayers() const;

  RenderSettings settings_;
  std::vector<std::unique_ptr<LayerShader>> shaders_;
  LayerRegistry registry_;
};

}  // namespace slabfarm
