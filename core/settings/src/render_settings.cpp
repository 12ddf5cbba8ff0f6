// RenderSettings: default layer lists, the per-setting range checks shared with the job-file
// and flag parsers, and output paths of frames (docs/render-settings.md).
#include "slabfarm/render_settings.h"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace slabfarm {
namespace {

std::string floatText(float value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

std::string rangeText(uint64_t lo, uint64_t hi) {
  return "must be " + std::to_string(lo) + ".." + std::to_string(hi);
}

const char* psdFormatText(PsdFormat format) {
  switch (format) {
    case PsdFormat::kAutomatic: return "auto";
    case PsdFormat::kPsd: return "psd";
    case PsdFormat::kPsb: return "psb";
  }
  return "unknown";
}

const char* transferText(LayerTransfer transfer) {
  switch (transfer) {
    case LayerTransfer::kSrgb: return "srgb";
    case LayerTransfer::kLinear: return "linear";
  }
  return "unknown";
}

bool isStandardContent(LayerContent content) {
  return int(content) >= int(LayerContent::kDiffuse) &&
         int(content) <= int(LayerContent::kMotionBlur);
}

Status outOfRange(std::string reason) { return Status::invalidArgument(std::move(reason)); }

}  // namespace

const std::vector<std::string>& renderSettingNames() {
  static const std::vector<std::string> kNames = {
      "size",    "subpixels", "filter", "slab_rows", "frames",  "fps",
      "shutter", "passes",    "ray_depth", "depth",  "format",  "transfer",
      "layers",  "groups",    "threads", "seed",  "camera"};
  return kNames;
}

std::string renderSettingText(const RenderSettings& s, std::string_view name) {
  if (name == "size") return std::to_string(s.width) + "x" + std::to_string(s.height);
  if (name == "width") return std::to_string(s.width);
  if (name == "height") return std::to_string(s.height);
  if (name == "subpixels") return std::to_string(s.subpixels);
  if (name == "filter") return s.filter.toString();
  if (name == "slab_rows") return std::to_string(s.slabRows);
  if (name == "frames") {
    return s.frameFirst == s.frameLast
               ? std::to_string(s.frameFirst)
               : std::to_string(s.frameFirst) + "-" + std::to_string(s.frameLast);
  }
  if (name == "fps") return floatText(s.fps);
  if (name == "shutter") return floatText(s.shutter);
  if (name == "passes") return std::to_string(s.passes);
  if (name == "ray_depth") return std::to_string(s.rayDepth);
  if (name == "depth") return std::to_string(s.depth);
  if (name == "format") return psdFormatText(s.format);
  if (name == "transfer") return transferText(s.transfer);
  if (name == "layers") {
    if (s.layers.empty()) return "none";
    std::string text;
    for (LayerContent c : s.layers) {
      if (!text.empty()) text += ',';
      text += layerContentName(c);
    }
    return text;
  }
  if (name == "groups") return s.groups == LayerGrouping::kByKind ? "kind" : "none";
  if (name == "threads") return std::to_string(s.threads);
  if (name == "seed") return std::to_string(s.seed);
  if (name == "camera") return s.camera;
  return {};
}

Status checkRenderSetting(const RenderSettings& s, std::string_view name) {
  auto side = [](uint32_t v) { return v >= 1 && v <= kMaxImageSide; };
  if (name == "size") {
    if (!side(s.width)) return outOfRange("width " + rangeText(1, kMaxImageSide));
    if (!side(s.height)) return outOfRange("height " + rangeText(1, kMaxImageSide));
    return Status::ok();
  }
  if (name == "width" || name == "height") {
    const uint32_t v = name == "width" ? s.width : s.height;
    return side(v) ? Status::ok() : outOfRange(rangeText(1, kMaxImageSide));
  }
  if (name == "subpixels") {
    return s.subpixels >= kMinSubpixels && s.subpixels <= kMaxSubpixels
               ? Status::ok()
               : outOfRange(rangeText(kMinSubpixels, kMaxSubpixels));
  }
  if (name == "filter") {
    // PixelFilter::create already holds this; a check here keeps the rule in one list.
    const float w = s.filter.width();
    return std::isfinite(w) && w >= kMinPixelFilterWidth && w <= kMaxPixelFilterWidth
               ? Status::ok()
               : outOfRange("width must be " + floatText(kMinPixelFilterWidth) + ".." +
                            floatText(kMaxPixelFilterWidth) + " pixels");
  }
  if (name == "slab_rows") {
    return s.slabRows <= kMaxSlabRows ? Status::ok() : outOfRange(rangeText(0, kMaxSlabRows));
  }
  if (name == "frames") {
    if (s.frameFirst < 0 || s.frameLast < 0) return outOfRange("frame numbers must be 0 or more");
    if (s.frameFirst > s.frameLast) return outOfRange("the first frame is after the last");
    return Status::ok();
  }
  if (name == "fps") {
    return s.fps > 0 && s.fps <= kMaxFps
               ? Status::ok()
               : outOfRange("must be more than 0 and at most " + floatText(kMaxFps));
  }
  if (name == "shutter") {
    return s.shutter >= 0 && s.shutter <= 1 ? Status::ok() : outOfRange("must be 0..1");
  }
  if (name == "passes") {
    return s.passes >= kMinPasses && s.passes <= kMaxPasses
               ? Status::ok()
               : outOfRange(rangeText(kMinPasses, kMaxPasses));
  }
  if (name == "ray_depth") {
    return s.rayDepth <= kMaxRayDepth ? Status::ok() : outOfRange(rangeText(0, kMaxRayDepth));
  }
  if (name == "depth") {
    return s.depth == 8 || s.depth == 16 || s.depth == 32 ? Status::ok()
                                                          : outOfRange("must be 8, 16 or 32");
  }
  if (name == "format") {
    return std::string_view(psdFormatText(s.format)) != "unknown"
               ? Status::ok()
               : outOfRange("must be psd, psb or auto");
  }
  if (name == "transfer") {
    return std::string_view(transferText(s.transfer)) != "unknown"
               ? Status::ok()
               : outOfRange("must be srgb or linear");
  }
  if (name == "layers") {
    bool seen[kLayerContentCount] = {};
    for (LayerContent c : s.layers) {
      if (!isStandardContent(c)) {
        return outOfRange("'" + std::string(layerContentName(c)) +
                          "' is not a standard content");
      }
      if (seen[int(c)])
        return outOfRange("'" + std::string(layerContentName(c)) + "' is listed twice");
      seen[int(c)] = true;
    }
    return Status::ok();
  }
  if (name == "threads") {
    return s.threads <= kMaxRenderThreads ? Status::ok()
                                          : outOfRange(rangeText(0, kMaxRenderThreads));
  }
  if (name == "seed" || name == "camera" || name == "groups") return Status::ok();
  return Status::invalidArgument("unknown setting '" + std::string(name) + "'");
}

ShaderSpec standardShaderSpec(const RenderSettings& settings) {
  ShaderSpec spec;
  spec.nameOrPath = "standard";
  std::string contents;
  for (LayerContent c : settings.layers) contents += (contents.empty() ? "" : "+") + std::string(layerContentName(c));
  spec.params.emplace_back("contents", contents);
  if (settings.groups == LayerGrouping::kByKind) spec.params.emplace_back("groups", "kind");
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
  for (const std::string& name : renderSettingNames()) {
    Status st = checkRenderSetting(s, name);
    if (!st.isOk()) return st.withContext(name + " " + renderSettingText(s, name));
  }
  // Across settings: a PSD has sides of at most 30000 px.
  Result<bool> psb = psdUsesPsb(s.width, s.height, s.format);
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
