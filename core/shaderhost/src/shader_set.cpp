// ShaderSet (see shader_set.h): loading the job's shaders, the layers they create, the Proc
// phase and Cleanup.
#include "slabfarm/shader_set.h"

#include "proc_layer_render.h"
#include "slabfarm/psd_writer.h"

namespace slabfarm {

Result<std::unique_ptr<ShaderSet>> ShaderSet::load(const RenderSettings& settings) {
  std::unique_ptr<ShaderSet> set(new ShaderSet());
  set->settings_ = settings;
  std::vector<ShaderSpec> specs;
  if (!settings.layers.empty()) specs.push_back(standardShaderSpec(settings));
  specs.insert(specs.end(), settings.shaders.begin(), settings.shaders.end());
  ShaderSearchPath path;
  path.directories = settings.shaderPath;
  for (const ShaderSpec& spec : specs) {
    Result<std::unique_ptr<LayerShader>> loaded = LayerShader::load(spec, path);
    if (!loaded.ok()) return loaded.status();
    set->shaders_.push_back(std::move(loaded).value());
    if (Status st = set->shaders_.back()->initLayers(set->registry_); !st.isOk()) return st;
  }
  if (Status st = set->checkLayers(); !st.isOk()) return st;
  return set;
}

ShaderSet::~ShaderSet() = default;

LayerShader* ShaderSet::creatorOf(uint32_t id) const {
  for (const auto& shader : shaders_)
    for (uint32_t own : shader->layerIds())
      if (own == id) return shader.get();
  return nullptr;
}

// What the host can render of the layers the shaders created (docs/shader-api.md, "Layers in a
// render"): one line naming the shader and the layer when it cannot.
Status ShaderSet::checkLayers() const {
  for (const RegisteredLayer& l : registry_.layers()) {
    const LayerDescription& d = l.description;
    const LayerShader* shader = creatorOf(l.id);
    const std::string where = (shader ? shader->label() + ": " : std::string()) + "layer '" + d.name + "' (id " +
                              std::to_string(l.id) + "): ";
    if ((d.flags & kLayerFlagProcess) && !(shader && shader->processes()))
      return Status::invalidArgument(where + "LFLAG_PROCESS needs a shader exporting EIShaderProcLayers (shaderProcLayersFlag)");
    if (l.elementBytes == 0) continue;
    if (d.content == LayerContent::kPixelMask) {
      if (d.dataType != LayerDataType::kCustom || l.elementBytes != 8)
        return Status::invalidArgument(where + "the pixel mask is LDATA_CUSTOM of 8 bytes (64 bits)");
    } else if (d.content != LayerContent::kCustom && d.dataType == LayerDataType::kCustom) {
      return Status::invalidArgument(where + "standard content " + layerContentName(d.content) +
                                     " needs LDATA_ARGBS8, LDATA_RGB8 or LDATA_ARGB_REAL");
    } else if (d.dataType == LayerDataType::kCustom && (d.flags & kLayerFlagLayer) &&
               !(d.flags & kLayerFlagProcess) && !l.isParent) {
      return Status::invalidArgument(where + "LDATA_CUSTOM data cannot be written to the PSD: clear LFLAG_LAYER "
                                     "or use LDATA_ARGBS8, LDATA_RGB8 or LDATA_ARGB_REAL");
    }
  }
  return Status::ok();
}

Result<std::vector<EncodedLayerChannels>> ShaderSet::processFrame(const ProcFrame& frame) {
  const RenderSettings& rs = settings_;
  const auto& layers = registry_.layers();
  std::vector<EncodedLayerChannels> out(layers.size());
  bool any = false;
  for (const RegisteredLayer& l : layers) any = any || (l.description.flags & kLayerFlagProcess);
  if (!any) return out;
  Result<bool> psb = psdUsesPsb(rs.width, rs.height, psdFormatOf(rs.format));
  if (!psb.ok()) return psb.status();
  const PsdCompression compression = psdChannelCompression(rs.width, rs.depth, psb.value(), PsdWriteOptions{});
  for (size_t li = 0; li < layers.size(); ++li) {
    if (!(layers[li].description.flags & kLayerFlagProcess)) continue;
    // checkLayers made sure a process layer's creator has the Proc feature.
    LayerShader* shader = creatorOf(layers[li].id);
    ProcGeometry geometry;
    geometry.width = rs.width;
    geometry.height = rs.height;
    geometry.subpixels = rs.subpixels;
    geometry.filter = rs.filter;
    geometry.perspective = frame.perspective;
    geometry.transparency = rs.passes > 1;
    geometry.psdPath = frame.psdPath;
    ProcControl control;
    control.cancelled = frame.cancelled;
    control.progress = frame.status;
    Result<std::vector<float>> pixels = renderProcLayer(*shader, layers[li].id, geometry, control);
    if (!pixels.ok()) return pixels.status();
    if (!(layers[li].description.flags & kLayerFlagLayer)) continue;  // rendered, not written
    LayerEncodeFormat format;
    format.depth = rs.depth;
    format.transfer = contentTransfer(layers[li].description.content, rs.transfer);
    format.compression = compression;
    Result<EncodedLayerChannels> enc = encodeLayerRows(pixels.value().data(), int(rs.width), 0, int(rs.height), format);
    if (!enc.ok()) return enc.status();
    out[li] = std::move(enc).value();
  }
  return out;
}

Status ShaderSet::finish() {
  Status first;
  for (auto& shader : shaders_)
    if (Status st = shader->cleanup(); !st.isOk() && first.isOk()) first = st;
  return first;
}

}  // namespace slabfarm
