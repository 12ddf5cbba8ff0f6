// The render settings table (slabfarm/render_setting_table.h): each row's read, write and check
// functions, then the rows. Integer settings share one template, so their range is written once,
// in the row, and reaches the parser, the check, --help and the docs from there.
#include "slabfarm/render_setting_table.h"

#include <cmath>
#include <limits>
#include <type_traits>

#include "setting_text.h"
#include "slabfarm/render_setting_values.h"

namespace slabfarm {
namespace {

using settings_text::parseWholeNumber;
using settings_text::shortestText;

Status bad(std::string reason) { return Status::invalidArgument(std::move(reason)); }

std::string rangeText(int64_t lo, int64_t hi) {
  return "must be " + std::to_string(lo) + ".." + std::to_string(hi);
}

// An integer field with the range Lo..Hi. A value outside it (or outside int64) gets the range
// message, whatever the field's type could hold.
template <auto Field, int64_t Lo, int64_t Hi>
struct IntegerSetting {
  static bool inRange(int64_t v) { return v >= Lo && v <= Hi; }
  static Status check(const RenderSettings& s) {
    return inRange(int64_t(s.*Field)) ? Status::ok() : bad(rangeText(Lo, Hi));
  }
  static Status apply(RenderSettings& s, std::string_view text) {
    int64_t v = 0;
    bool overflow = false;
    if (!parseWholeNumber(text, v, overflow)) return bad("must be a whole number");
    if (overflow || !inRange(v)) return bad(rangeText(Lo, Hi));
    s.*Field = static_cast<std::remove_reference_t<decltype(s.*Field)>>(v);
    return Status::ok();
  }
  static std::string text(const RenderSettings& s) { return std::to_string(s.*Field); }
};

template <auto Field, int64_t Lo, int64_t Hi>
constexpr RenderSettingDescriptor integerRow(RenderSettingDescriptor row) {
  using S = IntegerSetting<Field, Lo, Hi>;
  row.min = Lo;
  row.max = Hi;
  row.apply = &S::apply;
  row.text = &S::text;
  row.check = &S::check;
  return row;
}

// A float field; Check holds its range. Values past float's range keep their sign (so the range
// check names the limit); text that is not a number is refused here.
template <float RenderSettings::*Field, Status (*Check)(const RenderSettings&)>
struct FloatSetting {
  static Status apply(RenderSettings& s, std::string_view text) {
    float v = 0;
    const char* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (text.empty() || r.ptr != end ||
        (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
      return bad("must be a number");
    }
    if (r.ec == std::errc::result_out_of_range) v = text.front() == '-' ? -INFINITY : INFINITY;
    RenderSettings next = s;
    next.*Field = v;
    if (Status st = Check(next); !st.isOk()) return st;
    s.*Field = v;
    return Status::ok();
  }
  static std::string text(const RenderSettings& s) { return shortestText(s.*Field); }
};

template <float RenderSettings::*Field, Status (*Check)(const RenderSettings&)>
constexpr RenderSettingDescriptor floatRow(RenderSettingDescriptor row) {
  using S = FloatSetting<Field, Check>;
  row.apply = &S::apply;
  row.text = &S::text;
  row.check = Check;
  return row;
}

// A field with a parser of its own (depth, format, transfer, groups): check reads the field's
// text back, so a value outside the parser's list (whose text is "unknown") gets the parser's
// reason ("must be psd, psb, auto or exr").
template <auto Field, auto Parse, auto Text>
struct ParsedSetting {
  static Status apply(RenderSettings& s, std::string_view text) {
    auto parsed = Parse(text);
    if (!parsed.ok()) return parsed.status();
    s.*Field = std::move(parsed).value();
    return Status::ok();
  }
  static std::string text(const RenderSettings& s) { return Text(s.*Field); }
  static Status check(const RenderSettings& s) { return Parse(text(s)).status(); }
};

template <auto Field, auto Parse, auto Text>
constexpr RenderSettingDescriptor parsedRow(RenderSettingDescriptor row) {
  using S = ParsedSetting<Field, Parse, Text>;
  row.apply = &S::apply;
  row.text = &S::text;
  row.check = &S::check;
  return row;
}

using Width = IntegerSetting<&RenderSettings::width, 1, kMaxImageSide>;
using Height = IntegerSetting<&RenderSettings::height, 1, kMaxImageSide>;

Status applySize(RenderSettings& s, std::string_view text) {
  Result<ImageSize> size = parseImageSize(text);
  if (!size.ok()) return size.status();
  s.width = size.value().width;
  s.height = size.value().height;
  return Status::ok();
}
std::string sizeText(const RenderSettings& s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height);
}
Status checkSize(const RenderSettings& s) {
  if (Status st = Width::check(s); !st.isOk()) return bad("width " + st.message());
  if (Status st = Height::check(s); !st.isOk()) return bad("height " + st.message());
  return Status::ok();
}

// The reason of parsePixelFilter's message, without its "filter '<text>': " prefix (our caller
// names the key and the value already).
Status applyFilter(RenderSettings& s, std::string_view text) {
  Result<PixelFilter> f = parsePixelFilter(text);
  if (f.ok()) {
    s.filter = f.value();
    return Status::ok();
  }
  const std::string prefix = "filter '" + std::string(text) + "': ";
  const std::string m = f.status().message();
  return bad(m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
}
std::string filterText(const RenderSettings& s) { return s.filter.toString(); }
Status checkFilter(const RenderSettings& s) {
  // PixelFilter::create already holds this; a check here keeps the rule in one list.
  const float w = s.filter.width();
  return std::isfinite(w) && w >= kMinPixelFilterWidth && w <= kMaxPixelFilterWidth
             ? Status::ok()
             : bad("width must be " + shortestText(kMinPixelFilterWidth) + ".." +
                   shortestText(kMaxPixelFilterWidth) + " pixels");
}

Status applyFrames(RenderSettings& s, std::string_view text) {
  Result<FrameRange> r = parseFrameRange(text);
  if (!r.ok()) return r.status();
  s.frameFirst = r.value().first;
  s.frameLast = r.value().last;
  return Status::ok();
}
std::string framesText(const RenderSettings& s) {
  return s.frameFirst == s.frameLast
             ? std::to_string(s.frameFirst)
             : std::to_string(s.frameFirst) + "-" + std::to_string(s.frameLast);
}
Status checkFrames(const RenderSettings& s) {
  if (s.frameFirst < 0 || s.frameLast < 0) return bad("frame numbers must be 0 or more");
  if (s.frameFirst > s.frameLast) return bad("the first frame is after the last");
  return Status::ok();
}

Status checkFps(const RenderSettings& s) {
  return s.fps > 0 && s.fps <= kMaxFps
             ? Status::ok()
             : bad("must be more than 0 and at most " + shortestText(kMaxFps));
}
Status checkShutter(const RenderSettings& s) {
  return s.shutter >= 0 && s.shutter <= 1 ? Status::ok() : bad("must be 0..1");
}

std::string depthText(int depth) { return std::to_string(depth); }

Result<LayerGrouping> parseGroups(std::string_view text) {
  if (text == "none") return LayerGrouping::kNone;
  if (text == "kind") return LayerGrouping::kByKind;
  return bad("must be none or kind");
}
const char* groupsText(LayerGrouping groups) {
  return groups == LayerGrouping::kByKind ? "kind" : "none";
}

Status applyLayers(RenderSettings& s, std::string_view text) {
  Result<std::vector<LayerContent>> l = parseLayerList(text);
  if (!l.ok()) return l.status();
  s.layers = std::move(l).value();
  return Status::ok();
}
std::string layersText(const RenderSettings& s) {
  if (s.layers.empty()) return "none";
  std::string text;
  for (LayerContent c : s.layers) text += (text.empty() ? "" : ",") + std::string(layerContentName(c));
  return text;
}
Status checkLayers(const RenderSettings& s) {
  bool seen[kLayerContentCount] = {};
  for (LayerContent c : s.layers) {
    const std::string name = "'" + std::string(layerContentName(c)) + "'";
    if (int(c) < int(LayerContent::kDiffuse) || int(c) > int(LayerContent::kMotionBlur))
      return bad(name + " is not a standard content");
    if (seen[int(c)]) return bad(name + " is listed twice");
    seen[int(c)] = true;
  }
  return Status::ok();
}

// The seed takes all of uint64 (the integer rows stop at int64).
Status applySeed(RenderSettings& s, std::string_view text) {
  uint64_t v = 0;
  bool overflow = false;
  if (!text.empty() && text.front() == '-') return bad("must be 0 or more");
  if (!parseWholeNumber(text, v, overflow)) return bad("must be a whole number");
  if (overflow)
    return bad("must be at most " + std::to_string(std::numeric_limits<uint64_t>::max()));
  s.seed = v;
  return Status::ok();
}
std::string seedText(const RenderSettings& s) { return std::to_string(s.seed); }

Status applyCamera(RenderSettings& s, std::string_view text) {
  s.camera = std::string(text);
  return Status::ok();
}
std::string cameraText(const RenderSettings& s) { return s.camera; }

Status anyValue(const RenderSettings&) { return Status::ok(); }

using T = TomlType;

const RenderSettingDescriptor kTable[] = {
    {.name = "size", .toml = T::kString, .flag = "--size", .flagValue = "WxH",
     .values = "each side 1..300000", .doc = "image size in pixels",
     .apply = applySize, .text = sizeText, .check = checkSize},
    integerRow<&RenderSettings::width, 1, kMaxImageSide>(
        {.name = "width", .toml = T::kInteger, .partOf = "size"}),
    integerRow<&RenderSettings::height, 1, kMaxImageSide>(
        {.name = "height", .toml = T::kInteger, .partOf = "size"}),
    integerRow<&RenderSettings::subpixels, kMinSubpixels, kMaxSubpixels>(
        {.name = "subpixels", .toml = T::kInteger, .flag = "--subpixels", .flagValue = "S",
         .doc = "S x S sub-pixels per pixel"}),
    {.name = "filter", .toml = T::kString, .flag = "--filter", .flagValue = "NAME[:WIDTH]",
     .values = "NAME box, triangle, gaussian, mitchell or blackman-harris; WIDTH 1..16 pixels, "
               "the filter's own if not given (docs/anti-aliasing.md)",
     .doc = "anti-aliasing filter", .apply = applyFilter, .text = filterText,
     .check = checkFilter},
    integerRow<&RenderSettings::slabRows, 0, kMaxSlabRows>(
        {.name = "slab_rows", .toml = T::kInteger, .flag = "--slab-rows", .flagValue = "H",
         .doc = "pixel rows per slab; 0: chosen from a memory budget"}),
    {.name = "frames", .toml = T::kStringOrInteger, .flag = "--frames", .flagValue = "A-B",
     .values = "A-B or A, frame numbers 0..2147483647, A <= B",
     .doc = "frames to render; frame f shows scene time f / fps", .apply = applyFrames,
     .text = framesText, .check = checkFrames},
    floatRow<&RenderSettings::fps, checkFps>(
        {.name = "fps", .toml = T::kNumber, .flag = "--fps", .flagValue = "FPS",
         .values = "more than 0 and at most 1000", .doc = "frames per second"}),
    floatRow<&RenderSettings::shutter, checkShutter>(
        {.name = "shutter", .toml = T::kNumber, .flag = "--shutter", .flagValue = "F",
         .values = "0..1", .doc = "open fraction of a frame; 0: no motion blur"}),
    integerRow<&RenderSettings::passes, kMinPasses, kMaxPasses>(
        {.name = "passes", .toml = T::kInteger, .flag = "--passes", .flagValue = "N",
         .doc = "Phong transparency pass limit"}),
    integerRow<&RenderSettings::rayDepth, 0, kMaxRayDepth>(
        {.name = "ray_depth", .toml = T::kInteger, .flag = "--ray-depth", .flagValue = "N",
         .doc = "reflection/refraction bounces"}),
    parsedRow<&RenderSettings::shading, parseShadingRate, shadingRateText>(
        {.name = "shading", .toml = T::kString, .flag = "--shading", .flagValue = "facet|subpixel",
         .values = "facet or subpixel",
         .doc = "shading rate: once per facet per pixel (its covered sub-pixels share one shading "
                "at their centroid), or exactly at every sub-pixel (docs/rendering.md)"}),
    parsedRow<&RenderSettings::depth, parseDepth, depthText>(
        {.name = "depth", .toml = T::kInteger, .flag = "--depth", .flagValue = "8|16|32",
         .values = "8, 16 or 32", .doc = "bits per channel"}),
    parsedRow<&RenderSettings::format, parseOutputFormat, outputFormatText>(
        {.name = "format", .toml = T::kString, .flag = "--format",
         .flagValue = "psd|psb|auto|exr", .values = "psd, psb, auto or exr",
         .doc = "file format; auto: PSB when a side exceeds 30000 px (psd with a larger side "
                "is an error); exr: one multi-layer OpenEXR, needs depth 32 "
                "(docs/exr-output.md)"}),
    parsedRow<&RenderSettings::transfer, parseTransfer, transferText>(
        {.name = "transfer", .toml = T::kString, .flag = "--transfer",
         .flagValue = "srgb|linear", .values = "srgb or linear",
         .doc = "how 8/16-bit colour layers store values (data layers and 32 bits are always "
                "linear)"}),
    {.name = "layers", .toml = T::kStringOrStrings, .flag = "--layers", .flagValue = "LIST",
     .values = "names (diffuse, lights, ..., motion_blur), default, all or none",
     .doc = "standard layers written; they stack in spec order whatever the order given",
     .defaultShown = "diffuse..shade_color and coverage", .apply = applyLayers,
     .text = layersText, .check = checkLayers},
    parsedRow<&RenderSettings::groups, parseGroups, groupsText>(
        {.name = "groups", .toml = T::kString, .flag = "--groups", .flagValue = "none|kind",
         .values = "none or kind",
         .doc = "PSD groups; kind: colour layers in a \"Shading\" group, data layers in "
                "\"Data\""}),
    integerRow<&RenderSettings::threads, 0, kMaxRenderThreads>(
        {.name = "threads", .toml = T::kInteger, .flag = "--threads", .flagValue = "N",
         .doc = "render threads; 0: one per core"}),
    integerRow<&RenderSettings::slabTimeout, 0, kMaxSlabTimeoutSeconds>(
        {.name = "slab_timeout", .toml = T::kInteger, .flag = "--slab-timeout", .flagValue = "S",
         .doc = "farm: seconds a slab may render before its worker kills it and the slab fails (docs/sandbox.md); 0: no limit"}),
    {.name = "seed", .toml = T::kInteger, .flag = "--seed", .flagValue = "N",
     .values = "0..2^64-1, in job files 0..2^63-1 (TOML's integers are signed)",
     .doc = "seed of the sample sequence", .apply = applySeed, .text = seedText,
     .check = anyValue},
    {.name = "camera", .toml = T::kString, .flag = "--camera", .flagValue = "NAME",
     .values = "a camera name of the scene", .doc = "camera to render through",
     .defaultShown = "the scene's first camera", .apply = applyCamera, .text = cameraText,
     .check = anyValue},
};

}  // namespace

const char* tomlTypeName(TomlType type) {
  switch (type) {
    case TomlType::kInteger: return "integer";
    case TomlType::kNumber: return "number";
    case TomlType::kString: return "string";
    case TomlType::kStringOrInteger: return "string or integer";
    case TomlType::kStringOrStrings: return "string or array of strings";
  }
  return "unknown";
}

std::span<const RenderSettingDescriptor> renderSettingTable() { return kTable; }

const RenderSettingDescriptor* findRenderSetting(std::string_view name) {
  for (const RenderSettingDescriptor& row : kTable) {
    if (name == row.name) return &row;
  }
  return nullptr;
}

std::string renderSettingValues(const RenderSettingDescriptor& setting) {
  return setting.values != nullptr
             ? std::string(setting.values)
             : std::to_string(setting.min) + ".." + std::to_string(setting.max);
}

std::string renderSettingDefault(const RenderSettingDescriptor& setting) {
  return setting.defaultShown != nullptr ? std::string(setting.defaultShown)
                                         : setting.text(RenderSettings{});
}

}  // namespace slabfarm
