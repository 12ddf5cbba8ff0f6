// ShaderSlab: a slab in shader mode, when layer shaders fill layers (FillLayers) or watch slabs
// (SlabLayers) — docs/shader-api.md, "The host: the render phase". The API fills pass by pass,
// so every sub-pixel of the slab is traced first and its passes kept (trace()); then for each
// pass p up to the deepest (runPasses()):
//   1. every SlabLayers shader is called for the start of pass p;
//   2. every sub-pixel with a pass p runs it through LayerFill (the standard layers, the
//      FillLayers shaders) and adds w_p * shade_p, as the shaders left it, to its final colour;
//   3. every SlabLayers shader is called for the end of pass p (EI_PASS_LAST on the last).
// Every stored layer is then resolved from storage (slab_layer_resolve.h).
// The first failure stops the slab: a shader's non-zero return, a refused callback, or the
// FillLayers failure of the lowest work item (so the message does not depend on the threads).
// Ownership: borrows everything it is given for one renderSlab call.
// Thread contract: trace() and runPasses() on the renderSlab thread; they run their items on
// the thread pool (worker w uses its own scratch), SlabLayers calls on the calling thread.
#pragma once

#include <string>
#include <vector>

#include "layer_fill.h"
#include "slab_plan.h"
#include "slab_state.h"
#include "slabfarm/shader_set.h"
#include "slabfarm/status.h"
#include "trace_workers.h"

namespace slabfarm {

class ShaderSlab {
 public:
  ShaderSlab(const SlabContext& context, const SlabPlan& plan, const ShaderSet& shaders, const LayerFill& fill,
             const std::string& psdPath);

  // Traces every pixel of the slab's rows and keeps each sub-pixel's passes.
  void trace(TraceWorkers& workers);
  // The passes around the shaders' calls (see above), into buffers.storage and finalColour.
  Status runPasses(SlabBuffers& buffers);

 private:
  // One work item's run of pixels: its sub-pixels' passes, kept for the whole slab.
  struct TracedRun {
    std::vector<PassShade> passes;
    std::vector<uint32_t> start, count;  // by sub-pixel (pixel by pixel, row-major inside)
    std::vector<uint64_t> facetMask;
    uint32_t maxPasses = 0;
  };

  // Pass `pass` of every sub-pixel that has one (step 2 above).
  Status fillPass(uint32_t pass, SlabBuffers& buffers, std::vector<FillScratch>& scratch);
  Status fillRun(size_t item, uint32_t pass, SlabBuffers& buffers, FillScratch& scratch);
  // Every SlabLayers shader's call for the start or end of pass `pass` (EI_PASS_LAST included).
  Status callSlabShaders(uint32_t pass, bool start, SlabLayerStorage& storage) const;

  const SlabContext& c_;
  const SlabPlan& plan_;
  const ShaderSet& shaders_;
  const LayerFill& fill_;
  const std::string& psdPath_;
  std::vector<TracedRun> runs_;  // by work item
};

}  // namespace slabfarm
