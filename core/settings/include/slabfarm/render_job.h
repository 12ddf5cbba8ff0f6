// RenderJob: what `slabfarm render` is asked to do — the scene (a file or the built-in demo),
// the output pattern, the render settings and the worker count — as read from a TOML job file
// (layout in docs/render-settings.md). The [render] keys are the settings table's rows
// (render_setting_table.h): each value's TOML type is checked against its row, then the value
// goes through the row's parser as text, the same parser the flags and the wire use. The writer
// of job files is job_toml.h.
//
// Errors: parseRenderJob and loadRenderJob return one line naming the file, the line, the key
// and the value ("job.toml:7: render.subpixels = 9: must be 1..8").
// Values are checked one by one; validateRenderSettings (render_settings.h) checks across
// settings once the flags have been applied over the job file.
// Thread contract: pure functions (loadRenderJob reads one file); results are plain values.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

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
