// RenderJob: what `slabfarm render` is asked to do — the scene (a file or the built-in demo),
// the output pattern, the render settings and the worker count — as read from a TOML job file
// (layout in docs/render-settings.md), plus the value parsers the job file and the command-line
// flags share, so that a value means the same, and fails the same way, in both.
//
// Errors: parseRenderJob and loadRenderJob return one line naming the file, the line, the key
// and the value ("job.toml:7: render.subpixels = 9: must be 1..8"). The value parsers and
// applyRenderSetting return only the reason ("must be 1..8"): their caller puts the key or the
// flag and the value in front ("--subpixels 9: must be 1..8").
// Values are checked one by one; validateRenderSettings (render_settings.h) checks across
// settings once the flags have been applied over the job file.
// Thread contract: pure functions (loadRenderJob reads one file); results are plain values.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "slabfarm/layer_registry.h"
#include "slabfarm/layer_encoding.h"
#include "slabfarm/psd_writer.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct ImageSize {
  uint32_t width = 0, height = 0;
};
struct FrameRange {
  int32_t first = 0, last = 0;  // inclusive
};

// "1920x1080": each side 1..kMaxImageSide.
Result<ImageSize> parseImageSize(std::string_view text);
// "1-24" or "7": frame numbers 0..2^31-1, first <= last.
Result<FrameRange> parseFrameRange(std::string_view text);
// "diffuse,lights,coverage" (layerContentName spellings, '-' for '_' also accepted, spaces
// around commas ignored), "default" (defaultLayers()), "all" (allStandardLayers()) or "none".
// "default" and "all" may be combined with names ("default,group_id"). The result is in spec
// order whatever the order given, without repeats: the layers stack as the standard modes need.
Result<std::vector<LayerContent>> parseLayerList(std::string_view text);
Result<int> parseDepth(std::string_view text);               // "8", "16", "32"
Result<PsdFormat> parsePsdFormat(std::string_view text);     // "psd", "psb", "auto"
Result<LayerTransfer> parseTransfer(std::string_view text);  // "srgb", "linear"

// Sets one setting from its text form. `name` is one of renderSettingNames() or "width" /
// "height"; the text is what the flag takes ("1920x1080", "mitchell:4", "0.5"). The setting is
// range-checked on its own (checkRenderSetting); on error `settings` is unchanged and the
// status is the reason only. An unknown name is an error.
Status applyRenderSetting(RenderSettings& settings, std::string_view name, std::string_view text);

struct RenderJob {
  std::filesystem::path scene;  // empty: none given (demo, or the command line names it)
  bool demo = false;            // render the built-in demo scene
  std::string output;           // output pattern ("shot_####.psd"); empty: none given
  RenderSettings settings;      // defaults where the job file is silent
  int workers = 0;              // 0: render in this process
};

// Reads a job file's text. `name` is used in messages ("job.toml:7: ..."); relative scene and
// output paths are resolved against `baseDir` (kept relative when it is empty). Unknown keys or
// tables, wrong types and out-of-range values are errors naming the key and the line.
Result<RenderJob> parseRenderJob(std::string_view text, const std::string& name,
                                 const std::filesystem::path& baseDir = {});
// Reads the file at `path`; relative paths inside resolve against the file's folder.
Result<RenderJob> loadRenderJob(const std::filesystem::path& path);

}  // namespace slabfarm
