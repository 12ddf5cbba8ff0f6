// Proc layer render: the host side of the Proc phase (spec §6, EIShaderProcLayers). One call
// renders one LFLAG_PROCESS layer: the shader gets the whole frame as its one slab, passes
// sub-pixel lines to HostLayersWriteSlabLineProc, and the host anti-aliases them with the job's
// filter (SlabResolver) into the layer's pixels. docs/shader-api.md, "The host: ProcLayers",
// has the rules and the messages.
//
// Ownership: the shader is the caller's; the returned pixels are the caller's. The sub-pixel
// lines live only during the call, stored as 4 bytes per sub-pixel (r, g, b, alpha).
// Thread contract: one call at a time per shader (the API's serial calls). The callback finds
// its call through a thread_local set around the shader call, so renders of different shaders
// on different threads do not interfere; `control`'s functions run on the calling thread, from
// inside the shader's call.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "slabfarm/layer_shader.h"
#include "slabfarm/pixel_filter.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct ProcGeometry {
  uint32_t width = 0, height = 0;  // pixels
  int subpixels = 1;               // S, sub-pixels per pixel along each axis
  PixelFilter filter;              // the job's anti-aliasing filter
  bool perspective = true;
  bool transparency = false;  // shaderTransparency: the job allows Phong passes > 1
  std::string psdPath;        // shaderFullPSDName (API 1.1): the frame's output PSD
};

struct ProcControl {
  // Polled at every line (empty: never); once true the callback returns EI_ERR_CANCELLED to
  // that line and every later one, and the render fails as cancelled.
  std::function<bool()> cancelled;
  // After every accepted line: the shader's status string (UTF-8; invalid UTF-8 as ASCII with
  // '_'), the distinct lines written so far and the total (H·S). Empty: not called.
  std::function<void(const std::string& status, uint32_t lines, uint32_t total)> progress;
};

// One post-processing render (spec §6.1): calls EIShaderProcLayers for layer `layerId` (one of
// the shader's own layers; the caller picks the LFLAG_PROCESS ones from the registry) with
// the whole frame as its one slab, collects the sub-pixel lines the shader writes, and
// anti-aliases them with geometry.filter into W·H pixels of float r, g, b, a (linear: byte/255),
// row-major, straight alpha (colour is filtered premultiplied by its alpha and divided by the
// filtered alpha, so edges against unwritten lines keep their colour). Lines never written are transparent black; a
// line written twice keeps the later one. Errors: the shader lacks shaderProcLayersFlag or the
// layer, a bad geometry, the first bad line (even when the shader returns 0), cancellation
// (StatusCode::kCancelled, whatever the shader returns), the shader's non-zero return.
Result<std::vector<float>> renderProcLayer(LayerShader& shader, uint32_t layerId,
                                           const ProcGeometry& geometry,
                                           const ProcControl& control);

}  // namespace slabfarm
