// jobToml: render settings written as job-file TOML — the writer beside the reader
// (render_job.h). A [render] table holds every row of the settings table
// (render_setting_table.h) that is not part of another, as the row's text, typed as the row's
// TomlType says (integers and numbers bare, everything else a string), then one [[shader]]
// table per shader in order, parameters as strings. parseRenderJob of the text gives back the
// same settings (every renderSettingText equal, the same shaders).
//
// Left out on purpose: `scene`, `output` and `workers` (not render settings) and `shader_path`
// (folders of the machine that wrote the file; the farm's hosts use their own).
// Errors: an integer TOML cannot hold (a seed above 2^63-1; TOML's integers are signed 64-bit):
// "seed N: a job file holds at most 9223372036854775807". Thread contract: pure functions.
#pragma once

#include <string>
#include <string_view>

#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm {

Result<std::string> jobToml(const RenderSettings& settings);

// A TOML basic string ("...") holding `text` exactly: quotes, backslashes and control
// characters escaped; other UTF-8 as it is. With `shortEscapes`, newline, tab and carriage
// return are written \n, \t, \r; without, every control character is \uXXXX.
std::string tomlString(std::string_view text, bool shortEscapes = true);

}  // namespace slabfarm
