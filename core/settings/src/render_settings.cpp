// RenderSettings: the settings by name (through the settings table), default layer lists,
// validation and output paths of frames (docs/render-settings.md).
#include "slabfarm/render_settings.h"

#include <cstdlib>

#include "slabfarm/render_setting_table.h"

namespace slabfarm {
namespace {

Status unknownSetting(std::string_view name) {
  return Status::invalidArgument("unknown setting '" + std::string(name) + "'");
}

}  // namespace

const std::vector<std::string>& renderSettingNames() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const RenderSettingDescriptor& row : renderSettingTable())
      if (row.partOf == nullptr) names.push_back(row.name);
    return names;
  }();
  return kNames;
}

std::string renderSettingText(const RenderSettings& s, std::string_view name) {
  const RenderSettingDescriptor* row = findRenderSetting(name);
  return row != nullptr ? row->text(s) : std::string();
}

Status applyRenderSetting(RenderSettings& s, std::string_view name, std::string_view text) {
  const RenderSettingDescriptor* row = findRenderSetting(name);
  return row != nullptr ? row->apply(s, text) : unknownSetting(name);
}

Status checkRenderSetting(const RenderSettings& s, std::string_view name) {
  const RenderSettingDescriptor* row = findRenderSetting(name);
  return row != nullptr ? row->check(s) : unknownSetting(name);
}

LayerTransfer documentTransfer(const RenderSettings& s) {
  return s.depth == 32 ? LayerTransfer::kLinear : s.transfer;
}

PsdFormat psdFormatOf(OutputFormat format) {
  switch (format) {
    case OutputFormat::kPsd: return PsdFormat::kPsd;
    case OutputFormat::kPsb: return PsdFormat::kPsb;
    case OutputFormat::kAutomatic:
    case OutputFormat::kExr: break;
  }
  return PsdFormat::kAutomatic;
}

ShaderSpec standardShaderSpec(const RenderSettings& settings) {
  ShaderSpec spec;
  spec.nameOrPath = "standard";
  std::string contents;
  for (LayerContent c : settings.layers) contents += (contents.empty() ? "" : "+") + std::string(layerContentName(c));
  spec.params.emplace_back("contents", contents);
  if (settings.groups == LayerGrouping::kByKind) spec.params.emplace_back("groups", "kind");
  // In an sRGB document the passes cannot add up to the final image (sums of sRGB values are
  // not sums of light), so the final image itself is the visible picture (docs/psd-profile.md).
  if (documentTransfer(settings) == LayerTransfer::kSrgb) spec.params.emplace_back("shade", "visible");
  return spec;
}

std::vector<LayerContent> defaultLayers() {
  std::vector<LayerContent> layers;
  for (int c = int(LayerContent::kDiffuse); c <= int(LayerContent::kShadeColor); ++c)
    layers.push_back(LayerContent(c));
  layers.push_back(LayerContent::kCoverage);
  return layers;
}

std::vector<LayerContent> allStandardLayers() {
  std::vector<LayerContent> layers;
  for (int c = int(LayerContent::kDiffuse); c <= int(LayerContent::kMotionBlur); ++c)
    layers.push_back(LayerContent(c));
  return layers;
}

Status validateRenderSettings(const RenderSettings& s) {
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    if (row.partOf != nullptr) continue;  // checked with the setting it is part of
    Status st = row.check(s);
    if (!st.isOk()) return st.withContext(std::string(row.name) + " " + row.text(s));
  }
  // Across settings: an EXR's layers travel as 32-bit rows (docs/exr-output.md, "Depth"); a
  // PSD has sides of at most 30000 px.
  if (s.format == OutputFormat::kExr && s.depth != 32)
    return Status::invalidArgument("format exr needs depth 32 (its layers are kept as 32-bit floats), not " +
                                   std::to_string(s.depth));
  Result<bool> psb = psdUsesPsb(s.width, s.height, psdFormatOf(s.format));
  if (!psb.ok()) return psb.status().withContext("format " + renderSettingText(s, "format"));
  return Status::ok();
}

std::string frameOutputPath(const std::string& pattern, int32_t frame, bool severalFrames) {
  // Only the file name is looked at: a '#' or '.' in a folder name is not a frame field.
  const size_t slash = pattern.find_last_of('/');
  const size_t nameStart = slash == std::string::npos ? 0 : slash + 1;
  auto padded = [frame](size_t digits) {
    const int64_t magnitude = std::llabs(int64_t(frame));
    std::string number = std::to_string(magnitude);
    if (number.size() < digits) number.insert(0, digits - number.size(), '0');
    return (frame < 0 ? "-" : "") + number;
  };
  const size_t runEnd = pattern.find_last_of('#');
  if (runEnd != std::string::npos && runEnd >= nameStart) {
    size_t runStart = runEnd;
    while (runStart > nameStart && pattern[runStart - 1] == '#') --runStart;
    return pattern.substr(0, runStart) + padded(runEnd + 1 - runStart) +
           pattern.substr(runEnd + 1);
  }
  if (!severalFrames) return pattern;
  // "out.psd" -> "out_0007.psd"; a leading dot ("dir/.psd") starts a name, not an extension.
  size_t dot = pattern.find_last_of('.');
  if (dot == std::string::npos || dot <= nameStart) dot = pattern.size();
  return pattern.substr(0, dot) + "_" + padded(4) + pattern.substr(dot);
}

}  // namespace slabfarm
