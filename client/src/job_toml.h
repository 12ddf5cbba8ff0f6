// jobToml: the job file text a client sends in JobSubmit.job_toml (docs/farm.md) — a [render]
// table holding every setting of renderSettingNames() as renderSettingText writes it, typed as
// the job-file parser reads it (integers, numbers, strings), then one [[shader]] table per
// shader in order, parameters as strings. parseRenderJob of the text gives back the same
// settings (every renderSettingText equal, the same shaders).
//
// Left out on purpose: `scene` and `output` (they travel as the bundle reference and the output
// pattern), `workers`, and `shader_path` (the submitter's folders mean nothing on the farm: the
// master and every worker use their own shader path, checked by SHA-256).
// Errors: a seed above 2^63-1 (TOML's integers are signed 64-bit): "seed N: a job file holds
// at most 9223372036854775807". Pure function.
#pragma once

#include <string>
#include <string_view>

#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"

namespace slabfarm::client {

Result<std::string> jobToml(const RenderSettings& settings);

// A TOML basic string ("...") holding `text` exactly: quotes, backslashes and control
// characters escaped; other UTF-8 as it is.
std::string tomlString(std::string_view text);

}  // namespace slabfarm::client
