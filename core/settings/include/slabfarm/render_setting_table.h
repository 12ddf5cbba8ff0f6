// The render settings table: every setting of RenderSettings declared once, as one row — its
// name, how a job file types it, its flag, its accepted values, a one-line doc, and the three
// functions that read, write and check it. Everything else derives from the rows:
// renderSettingNames/Text, checkRenderSetting, applyRenderSetting and validateRenderSettings
// (render_settings.h), the job-file reader and writer (render_job.h, job_toml.h), the
// `slabfarm render` flags (cli/render_setting_flags.h), the farm's wire form
// (farm/job_settings_wire.h) and the table in docs/render-settings.md (render_settings_doc.h,
// held by tests/unit/render_settings_doc_test.cpp). Adding a setting is adding a field to
// RenderSettings and a row here (docs/render-settings.md, "Adding a setting").
//
// The text a row's functions read and write is the one text form of the setting: what the flag
// takes, what the wire carries, what a TOML value is turned into after its type is checked.
// apply returns the reason only ("must be 1..8"); the caller names the key or flag and value.
// Thread contract: the table is a constant; its functions are pure.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

// What a job file's `[render]` value must be; the reader turns it into the setting's text.
enum class TomlType {
  kInteger,          // 4
  kNumber,           // 24 or 23.976
  kString,           // "1920x1080"
  kStringOrInteger,  // "1-24" or 7
  kStringOrStrings,  // "diffuse,uv" or ["diffuse", "uv"] ([] is "none")
};
const char* tomlTypeName(TomlType type);  // "integer", "string or integer", ...

struct RenderSettingDescriptor {
  const char* name;            // the job key in [render], the wire key: "slab_rows"
  TomlType toml;
  const char* flag = nullptr;  // "--slab-rows"; nullptr: a job key only (width, height)
  const char* flagValue = nullptr;  // the flag's value in --help and the docs: "H"
  // The accepted values, for --help and the docs ("box, triangle, ..."); nullptr for an
  // integer row, whose values are its range "min..max".
  const char* values = nullptr;
  const char* doc = nullptr;   // one line: what the setting does
  // What the docs and --help show as the default when the default's text says too little
  // (camera: empty); nullptr: the text of RenderSettings{}.
  const char* defaultShown = nullptr;
  // A key that sets part of another setting ("width" of "size"): not in renderSettingNames(),
  // no flag, not written by the writers; listed with that setting in the docs.
  const char* partOf = nullptr;
  int64_t min = 0, max = 0;    // an integer row's range
  Status (*apply)(RenderSettings& settings, std::string_view text) = nullptr;
  std::string (*text)(const RenderSettings& settings) = nullptr;
  Status (*check)(const RenderSettings& settings) = nullptr;
};

// Every row, in documentation order (size, width, height, subpixels, ..., camera).
std::span<const RenderSettingDescriptor> renderSettingTable();
// The row of a job key ("width" included), or nullptr.
const RenderSettingDescriptor* findRenderSetting(std::string_view name);

// The accepted values as docs and --help show them: `values`, or "min..max".
std::string renderSettingValues(const RenderSettingDescriptor& setting);
// The default as docs and --help show it: `defaultShown`, or the text of RenderSettings{}.
std::string renderSettingDefault(const RenderSettingDescriptor& setting);

}  // namespace slabfarm
