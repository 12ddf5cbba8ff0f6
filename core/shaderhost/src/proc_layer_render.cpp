// Proc layer render (see proc_layer_render.h): the EIShaderProcLayers record, the
// HostLayersWriteSlabLineProc callback, and the banded resolve of the lines it collected.
#include "proc_layer_render.h"

#include "slabfarm/current_call.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <new>
#include <string_view>

#include "slabfarm/slab_resolve.h"
#include "slabfarm/utf8.h"

namespace slabfarm {
namespace {

constexpr size_t kChannels = 4;       // r, g, b, alpha: as stored and as resolved
constexpr int kMaxBandRows = 16;      // pixel rows resolved per band
constexpr size_t kBandBudget = 64u << 20;  // bytes of floats a band may convert at most

// The ProcLayers call in progress on this thread. HostLayersWriteSlabLineProc takes no context
// argument (spec §6.2), so, as for the InitLayers callbacks (layer_shader.cpp), a thread_local
// set around the one call that hands it out finds the call's state; the API allows the callback
// only on that thread and during that call. Outside it the callback returns EI_ERR_BAD_STATE.
struct ProcCall {
  const LayerShader* shader = nullptr;
  const ProcControl* control = nullptr;
  const EIShaderProcLayersRec* record = nullptr;  // for the status string the shader sets
  int lineWidth = 0;                              // sub-pixels per line: W·S
  int lineCount = 0;                              // lines: H·S
  bool transparency = false;
  // One entry per sub-pixel line, empty until written: lineWidth × (r, g, b, alpha) bytes.
  // Lines a shader never writes cost nothing and resolve as transparent black.
  std::vector<std::vector<uint8_t>> lines;
  uint32_t linesWritten = 0;  // distinct lines
  bool cancelled = false;     // sticky: every later line is refused too
  Status failure;             // the first bad line or the cancellation; fails the render
};
thread_local ProcCall* tCurrentProcCall = nullptr;


const char* const kCallback = "HostLayersWriteSlabLineProc";

void recordFailure(ProcCall& call, Status status) {
  if (call.failure.isOk()) call.failure = std::move(status);
}

Status cancelledStatus(const LayerShader& shader) {
  return Status::cancelled(shader.label() + ": " + EI_SYMBOL_SHADER_PROC_LAYERS + ": cancelled");
}

// The record's PStr255 status string as UTF-8 (job status shows it); bytes that are not UTF-8
// become printable ASCII rather than reaching a status line as garbage.
std::string statusText(const EIShaderProcLayersRec& rec) {
  const std::string_view bytes(reinterpret_cast<const char*>(rec.shaderStatusString + 1),
                               rec.shaderStatusString[0]);
  if (utf8ToUtf16(bytes).has_value()) return std::string(bytes);
  return asciiFallback(bytes);
}

SInt32 hostWriteSlabLine(SInt32 theLine, RGBA* theColor, RGBA* theAlpha) {
  ProcCall* call = tCurrentProcCall;
  if (call == nullptr) return EI_ERR_BAD_STATE;
  // Built only for a message: the callback runs once per line.
  auto where = [call] { return call->shader->label() + ": " + kCallback + ": "; };
  try {  // no exception may cross back into the shader's C code
    if (call->cancelled) return EI_ERR_CANCELLED;
    if (call->control->cancelled && call->control->cancelled()) {
      call->cancelled = true;
      recordFailure(*call, cancelledStatus(*call->shader));
      return EI_ERR_CANCELLED;
    }
    if (theLine < 0 || theLine >= call->lineCount) {
      recordFailure(*call, Status::invalidArgument(
                               where() + "line " + std::to_string(theLine) +
                               " outside the slab's rows 0.." + std::to_string(call->lineCount - 1)));
      return EI_ERR_BAD_PARAM;
    }
    if (theColor == nullptr) {
      recordFailure(*call, Status::invalidArgument(where() + "line " + std::to_string(theLine) +
                                                   ": theColor is NULL"));
      return EI_ERR_BAD_PARAM;
    }
    std::vector<uint8_t>& line = call->lines[size_t(theLine)];
    if (line.empty()) {
      line.resize(size_t(call->lineWidth) * kChannels);
      ++call->linesWritten;
    }
    // theColor's own a is not alpha (spec §6.2 passes alpha separately); theAlpha counts only
    // with Phong transparency, and a NULL one there means opaque.
    const bool perElementAlpha = call->transparency && theAlpha != nullptr;
    uint8_t* out = line.data();
    for (int i = 0; i < call->lineWidth; ++i, out += kChannels) {
      out[0] = theColor[i].r;
      out[1] = theColor[i].g;
      out[2] = theColor[i].b;
      out[3] = perElementAlpha ? theAlpha[i].a : 255;
    }
    if (call->control->progress)
      call->control->progress(statusText(*call->record), call->linesWritten,
                              uint32_t(call->lineCount));
    return EI_ERR_NONE;
  } catch (const std::bad_alloc&) {
    recordFailure(*call, Status::invalidArgument(where() + "out of memory"));
    return EI_ERR_NO_MEMORY;
  } catch (...) {
    recordFailure(*call, Status::invalidArgument(where() + "internal error"));
    return EI_ERR_BAD_PARAM;
  }
}

// Resolves the collected lines band by band: only the sub-pixel rows a band reads are turned
// into floats, so the floats never exceed one band whatever the frame size.
Status resolveLines(const ProcCall& call, const SlabResolver& resolver, std::vector<float>& pixels) {
  std::array<float, 256> toFloat;
  for (int b = 0; b < 256; ++b) toFloat[size_t(b)] = float(b) / 255.0f;
  const int width = resolver.frameWidth(), height = resolver.frameHeight();
  const size_t rowFloats = size_t(call.lineWidth) * kChannels;
  const size_t bandRowBytes =
      rowFloats * sizeof(float) * size_t(resolver.subpixels());  // per pixel row of a band
  const int bandRows =
      int(std::clamp<size_t>(kBandBudget / std::max<size_t>(bandRowBytes, 1), 1, kMaxBandRows));
  std::vector<float> band;
  for (int y0 = 0; y0 < height; y0 += bandRows) {
    const int y1 = std::min(height, y0 + bandRows);
    const SubpixelRowRange need = resolver.neededSubpixelRows(y0, y1);
    band.resize(size_t(need.count()) * rowFloats);
    float* dst = band.data();
    for (int r = need.begin; r < need.end; ++r, dst += rowFloats) {
      const std::vector<uint8_t>& line = call.lines[size_t(r)];
      if (line.empty()) {
        std::fill(dst, dst + rowFloats, 0.0f);
        continue;
      }
      // Colour is straight (not premultiplied) alpha: filtered premultiplied, so that a pixel
      // where written and unwritten (transparent) sub-pixels meet keeps its colour.
      for (size_t k = 0; k < rowFloats; k += kChannels) {
        const float a = toFloat[line[k + 3]];
        dst[k] = toFloat[line[k]] * a;
        dst[k + 1] = toFloat[line[k + 1]] * a;
        dst[k + 2] = toFloat[line[k + 2]] * a;
        dst[k + 3] = a;
      }
    }
    SubpixelSlab slab;
    slab.data = band.data();
    slab.channels = int(kChannels);
    slab.firstRow = need.begin;
    slab.rows = need.count();
    float* out = pixels.data() + size_t(y0) * size_t(width) * kChannels;
    const Status st = resolver.resolve(slab, y0, y1, out);
    if (!st.isOk()) return st;
    for (size_t k = 0; k < size_t(y1 - y0) * size_t(width) * kChannels; k += kChannels) {
      const float a = out[k + 3];
      for (size_t c = 0; c < 3; ++c) out[k + c] = a > 0 ? out[k + c] / a : 0.0f;
    }
  }
  return Status::ok();
}

L_Rect rect(int width, int height) { return L_Rect{0, 0, width, height}; }

}  // namespace

Result<std::vector<float>> renderProcLayer(LayerShader& shader, uint32_t layerId,
                                           const ProcGeometry& geometry,
                                           const ProcControl& control) {
  const std::string where = shader.label() + ": layer " + std::to_string(layerId) + ": ";
  if (!shader.processes())
    return Status::invalidArgument(where + "no Proc render: the shader does not set "
                                           "shaderProcLayersFlag");
  const std::vector<uint32_t>& ids = shader.layerIds();
  if (std::find(ids.begin(), ids.end(), layerId) == ids.end())
    return Status::invalidArgument(where + "not a layer this shader created");
  // SlabResolver checks S (1..8) and the size (1..300000 a side), so W·S and H·S fit SInt32.
  Result<SlabResolver> resolver = SlabResolver::create(
      geometry.filter, geometry.subpixels, int(std::min<uint32_t>(geometry.width, 1u << 30)),
      int(std::min<uint32_t>(geometry.height, 1u << 30)));
  if (!resolver.ok()) return resolver.status().withContext(shader.label() + ": layer " +
                                                           std::to_string(layerId));
  const int s = geometry.subpixels;
  const int width = int(geometry.width), height = int(geometry.height);

  EIShaderProcLayersRec rec;
  std::memset(&rec, 0, sizeof rec);  // the status string starts empty: the shader sets it
  rec.shadeRect = rect(width * s, height * s);
  rec.shadeSlabRect = rec.shadeRect;  // the whole frame is the one slab
  rec.shadeImageRect = rect(width, height);
  rec.shadeSlabImageRect = rec.shadeImageRect;
  rec.shadePixelWidth = geometry.filter.width();
  rec.shadePixelScale = float(s);
  rec.shadePixelRatio = 1.0f;
  rec.shadeOffsetX = rec.shadeOffsetY = 0.0f;
  rec.shadePerspectiveFlag = geometry.perspective ? 1u : 0u;
  rec.shaderLayerID = layerId;
  rec.shaderTransparency = geometry.transparency ? 1 : 0;
  rec.HostLayersWriteSlabLineProc = &hostWriteSlabLine;
  std::string psdName = geometry.psdPath;  // a copy: the API's string is not const
  rec.shaderFullPSDName = psdName.data();

  ProcCall call;
  call.shader = &shader;
  call.control = &control;
  call.record = &rec;
  call.lineWidth = width * s;
  call.lineCount = height * s;
  call.transparency = geometry.transparency;
  std::vector<float> pixels;
  try {
    call.lines.resize(size_t(call.lineCount));
    pixels.resize(size_t(width) * size_t(height) * kChannels);
  } catch (const std::bad_alloc&) {
    return Status::invalidArgument(where + "out of memory for a " + std::to_string(width) + "x" +
                                   std::to_string(height) + " Proc render");
  }

  Status returned;
  {
    CurrentCall<ProcCall> current(tCurrentProcCall, &call);
    returned = shader.procLayers(rec);
  }
  // A bad line or a cancellation fails the render whatever the shader returned: a layer must
  // not be written with lines quietly missing, nor a cancelled job finish.
  if (!call.failure.isOk()) return call.failure;
  if (!returned.isOk()) return returned;

  try {
    const Status st = resolveLines(call, resolver.value(), pixels);
    if (!st.isOk()) return st.withContext(shader.label() + ": layer " + std::to_string(layerId));
  } catch (const std::bad_alloc&) {
    return Status::invalidArgument(where + "out of memory resolving the Proc render");
  }
  return pixels;
}

}  // namespace slabfarm
