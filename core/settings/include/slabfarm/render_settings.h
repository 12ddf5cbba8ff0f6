// RenderSettings: everything a render needs besides the scene — image size, sampling, filter,
// slabs, frames, shutter, transparency passes, ray depth, output depth/format and the standard
// layers. Filled from a TOML job file and/or command-line flags (render_job.h) or the farm's
// wire (farm/job_settings_wire.h); the in-process renderer and the farm's workers read it.
//
// Each setting is one row of the settings table (render_setting_table.h); the functions below
// look the name up there. Plain copyable data; the functions are pure. Defaults are what
// `slabfarm render` uses when neither the job file nor a flag sets a value
// (docs/render-settings.md).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "slabfarm/layer_encoding.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/pixel_filter.h"
#include "slabfarm/psd_writer.h"
#include "slabfarm/shader_spec.h"
#include "slabfarm/status.h"

namespace slabfarm {

// The standard layers of a render that does not ask for others: every colour content (diffuse
// through shade colour, in spec order) plus coverage.
std::vector<LayerContent> defaultLayers();
// Every standard content (diffuse .. motion blur): what `--layers all` means.
std::vector<LayerContent> allStandardLayers();

// How the standard layers are grouped in the PSD: not at all, or by kind — the colour layers
// (diffuse .. shade colour) in a "Shading" group and the data layers in a "Data" group.
enum class LayerGrouping { kNone, kByKind };

// The file each frame is written as: a layered PSD or PSB (automatic: PSB when a side exceeds
// 30000 px), or one multi-layer OpenEXR (docs/exr-output.md), whose layers are encoded as a
// 32-bit document's rows on the way (so it needs depth 32).
enum class OutputFormat { kAutomatic, kPsd, kPsb, kExr };

// The PSD format the frame's layer rows are encoded for: the PSD/PSB choice as asked; for EXR
// automatic (the rows only travel, and PSB's side limit is the larger).
PsdFormat psdFormatOf(OutputFormat format);

// How often a pixel's surfaces are shaded (docs/rendering.md "Shading rate"): once per facet per
// pixel (the facet's covered sub-pixels share one shading at their centroid; the default), or at
// every sub-pixel (exact; the reference the default is held against).
enum class ShadingRate { kFacet, kSubpixel };

// slab_timeout's default: generous beside a farm slab's seconds (docs/sandbox.md), and its cap.
inline constexpr uint32_t kDefaultSlabTimeoutSeconds = 600, kMaxSlabTimeoutSeconds = 7 * 24 * 3600;

struct RenderSettings {
  uint32_t width = 640, height = 360;  // pixels, 1..300000 each
  int subpixels = 4;                   // S: S x S sub-pixels per pixel, 1..8
  PixelFilter filter;                  // box, width 1
  uint32_t slabRows = 0;               // pixel rows per slab; 0 = chosen from a memory budget
  int32_t frameFirst = 0, frameLast = 0;  // inclusive; frame f shows scene time f / fps
  float fps = 24;                      // > 0
  float shutter = 0;                   // open fraction of a frame, 0..1 (0: no motion blur)
  uint32_t passes = 4;                 // Phong transparency pass limit, 1..64
  uint32_t rayDepth = 4;               // reflection/refraction bounces, 0..32
  ShadingRate shading = ShadingRate::kFacet;
  int depth = 8;                       // 8, 16 or 32 bits per channel
  OutputFormat format = OutputFormat::kAutomatic;
  LayerTransfer transfer = LayerTransfer::kSrgb;  // 8/16-bit colour samples
  std::vector<LayerContent> layers = defaultLayers();  // standard contents written as layers
  LayerGrouping groups = LayerGrouping::kNone;
  uint32_t threads = 0;                // render threads; 0 = one per core
  // Farm only: a slab rendering longer is killed on its worker and fails (docs/sandbox.md);
  // seconds, 0 = no limit. The bytes never depend on it.
  uint32_t slabTimeout = kDefaultSlabTimeoutSeconds;
  uint64_t seed = 0;                   // of the sample sequence
  std::string camera;                  // camera name; empty = the scene's first camera
  // Layer shaders applied after the standard layers (which are the bundled `standard` shader
  // made from `layers` and `groups`), in order; names are looked up in shaderPath first.
  std::vector<ShaderSpec> shaders;
  std::vector<std::string> shaderPath;
};

// How the document's colour samples are encoded: linear floats at 32 bits, the transfer asked
// for at 8 and 16 (docs/psd-profile.md).
LayerTransfer documentTransfer(const RenderSettings& settings);

// The bundled `standard` shader's spec that creates settings.layers grouped as settings.groups
// (`standard:contents=diffuse+lights+...,groups=kind`; docs/bundled-shaders.md).
ShaderSpec standardShaderSpec(const RenderSettings& settings);

// The limits the settings table's rows check (render_setting_table.cpp), by name for code that
// needs one.
inline constexpr uint32_t kMaxImageSide = kPsbMaxSide;  // 300000: PSB's limit
inline constexpr int kMinSubpixels = 1, kMaxSubpixels = 8;
inline constexpr uint32_t kMaxSlabRows = kPsbMaxSide;
inline constexpr float kMaxFps = 1000;
inline constexpr uint32_t kMinPasses = 1, kMaxPasses = 64;
inline constexpr uint32_t kMaxRayDepth = 32;
inline constexpr uint32_t kMaxRenderThreads = 1024;

// The settings by name: the keys of a job file's [render] table, in documentation order
// ("size", "subpixels", ..., "camera"). "width" and "height" are spellings of part of "size"
// (the table's rows with partOf), accepted by the functions below but not listed here.
const std::vector<std::string>& renderSettingNames();

// One setting's value as text the flag parsers read back ("1920x1080", "mitchell:4",
// "diffuse,lights", "0.5"). Empty for an unknown name.
std::string renderSettingText(const RenderSettings& settings, std::string_view name);

// Sets one setting from its text form (what the flag takes and the wire carries: "1920x1080",
// "mitchell:4", "0.5"). The setting is range-checked on its own; on error `settings` is
// unchanged and the status is the reason only ("must be 1..8"). An unknown name is an error.
Status applyRenderSetting(RenderSettings& settings, std::string_view name, std::string_view text);

// Why one setting is out of range, without the name or the value ("must be 1..8"), or OK.
// Only the setting itself is looked at; validateRenderSettings adds the checks across settings.
// An unknown name is an error.
Status checkRenderSetting(const RenderSettings& settings, std::string_view name);

// Checks ranges and consistency; the error names the setting ("subpixels 9: must be 1..8").
Status validateRenderSettings(const RenderSettings& settings);

// The output path of `frame` for a pattern with a run of '#' (zero-padded to the run's length,
// "shot_####.psd" -> "shot_0007.psd"); a pattern without '#' is used as it is for a single
// frame and gets "_####" before its extension when several frames are rendered.
std::string frameOutputPath(const std::string& pattern, int32_t frame, bool severalFrames);

}  // namespace slabfarm
