// ShaderSlab: trace the whole slab, then fill it pass by pass around the shaders' SlabLayers
// calls (see shader_slab.h).
#include "shader_slab.h"

#include <algorithm>
#include <cstring>
#include <span>

#include "parallel_for.h"
#include "slabfarm/first_failure.h"
#include "slabfarm/slab_layer_access.h"

namespace slabfarm {

ShaderSlab::ShaderSlab(const SlabContext& context, const SlabPlan& plan, const ShaderSet& shaders,
                       const LayerFill& fill, const std::string& psdPath)
    : c_(context), plan_(plan), shaders_(shaders), fill_(fill), psdPath_(psdPath) {}

void ShaderSlab::trace(TraceWorkers& workers) {
  const uint32_t n = plan_.n;
  runs_.assign(plan_.traceItems(), TracedRun{});
  const SubpixelTracer tracer(c_.frame);
  parallelFor(runs_.size(), plan_.threads, [&](size_t item, unsigned worker) {
    TraceScratch& s = workers.scratch(worker);
    TracedRun& run = runs_[item];
    const uint32_t py = plan_.itemRow(item);
    for (uint32_t px = plan_.itemFirstPixel(item), px1 = plan_.itemEndPixel(item); px < px1; ++px) {
      tracer.tracePixel(px, py, s);
      for (uint32_t i = 0; i < n; ++i) {
        // Each sub-pixel gets its own copy: a shader's SET_PROPERTY changes only its sub-pixel.
        const std::span<const PassShade> passes = s.lanePasses(i);
        const uint64_t facet = !passes.empty() && passes[0].hit ? passes[0].facet : 0;
        run.start.push_back(uint32_t(run.passes.size()));
        run.count.push_back(s.passCount[i]);
        run.facetMask.push_back(facetMaskOf(s, n, facet));
        run.passes.insert(run.passes.end(), passes.begin(), passes.end());
        run.maxPasses = std::max(run.maxPasses, s.passCount[i]);
      }
    }
  });
}

Status ShaderSlab::runPasses(SlabBuffers& buffers) {
  uint32_t lastPass = 1;
  for (const TracedRun& run : runs_) lastPass = std::max(lastPass, run.maxPasses);
  std::vector<FillScratch> scratch(plan_.threads);  // by worker, kept from pass to pass
  for (uint32_t pass = 1; pass <= lastPass; ++pass) {
    if (Status st = callSlabShaders(pass, true, buffers.storage); !st.isOk()) return st;
    if (Status st = fillPass(pass, buffers, scratch); !st.isOk()) return st;
    const uint32_t number = pass | (pass == lastPass ? EI_PASS_LAST : 0u);
    if (Status st = callSlabShaders(number, false, buffers.storage); !st.isOk()) return st;
  }
  return Status::ok();
}

Status ShaderSlab::fillPass(uint32_t pass, SlabBuffers& buffers, std::vector<FillScratch>& scratch) {
  FirstFailure failures;
  parallelFor(runs_.size(), plan_.threads, [&](size_t item, unsigned worker) {
    if (failures.skip(item)) return;
    if (Status st = fillRun(item, pass, buffers, scratch[worker]); !st.isOk()) failures.fail(item, std::move(st));
  });
  return failures.status();
}

Status ShaderSlab::fillRun(size_t item, uint32_t pass, SlabBuffers& buffers, FillScratch& scratch) {
  const uint32_t S = plan_.S, n = plan_.n;
  TracedRun& run = runs_[item];
  const uint32_t py = plan_.itemRow(item);
  const uint32_t px0 = plan_.itemFirstPixel(item);
  for (size_t k = 0; k < run.count.size(); ++k) {
    if (run.count[k] < pass) continue;
    const uint32_t px = px0 + uint32_t(k / n), i = uint32_t(k % n);
    SubpixelPasses sub;
    sub.sx = px * S + i % S;
    sub.sy = int64_t(py) * S + i / S;
    sub.px = px;
    sub.py = py;
    sub.passes = std::span<PassShade>(run.passes.data() + run.start[k], run.count[k]);
    sub.facetMask = run.facetMask[k];
    if (Status st = fill_.runPass(buffers.storage, sub, pass, scratch); !st.isOk()) return st;
    // The composite takes the pass as the shaders left it (SET_PROPERTY of the shade colour).
    const PassShade& p = sub.passes[pass - 1];
    float* fc = &buffers.finalColour[(size_t(sub.sy - plan_.firstRow) * plan_.subW + sub.sx) * 4];
    if (pass == 1) fc[0] = 1;
    fc[1] += p.shade.x * p.weight;
    fc[2] += p.shade.y * p.weight;
    fc[3] += p.shade.z * p.weight;
  }
  return Status::ok();
}

Status ShaderSlab::callSlabShaders(uint32_t pass, bool start, SlabLayerStorage& storage) const {
  const RenderSettings& rs = c_.settings;
  const int32_t S = rs.subpixels;
  const L_Rect slabRect{0, int32_t(plan_.firstRow), int32_t(rs.width) * S, int32_t(plan_.rows)};
  for (const std::unique_ptr<LayerShader>& shader : shaders_.shaders()) {
    if (!shader->slabs()) continue;
    EIShaderSlabLayersRec rec;
    std::memset(&rec, 0, sizeof rec);
    rec.shadeRect = {0, 0, int32_t(rs.width) * S, int32_t(rs.height) * S};
    rec.shadeSlabRect = slabRect;
    rec.shadeImageRect = {0, 0, int32_t(rs.width), int32_t(rs.height)};
    rec.shadeSlabImageRect = {0, int32_t(plan_.y0), int32_t(rs.width), int32_t(plan_.outRows)};
    rec.shadePixelWidth = rs.filter.width();
    rec.shadePixelScale = float(S);
    rec.shadePixelRatio = 1;  // square pixels
    rec.shadePerspectiveFlag = c_.frame.orthographic ? 0 : 1;
    rec.shaderPassStartFlag = start ? 1 : 0;
    rec.shaderPassNomer = pass;
    // The API's strings are not const (so the document's shaders compile); the copies keep the
    // host's own strings safe from a shader that writes anyway.
    std::string psd = psdPath_, set = shader->name(), file = shader->fileName();
    rec.shaderFullPSDName = psd.data();
    rec.shaderSetName = set.data();
    rec.shaderFileName = file.data();
    rec.HostLayersReadProc = &hostLayersRead;
    rec.HostLayersWriteProc = &hostLayersWrite;
    SlabLayerAccess access(c_.registry, storage, slabRect, shader->label());
    Status st;
    {
      auto scope = access.bind();
      st = shader->slabLayers(rec);
    }
    if (!access.error().empty()) return Status::invalidArgument(access.error());
    if (!st.isOk()) return st;
  }
  return Status::ok();
}

}  // namespace slabfarm
