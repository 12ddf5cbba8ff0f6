// A job's render settings on the wire: RenderSettings <-> v1::JobSettings, the one encoding of
// settings between client, master and worker (docs/protocol.md, "Job settings"). Every setting
// of renderSettingNames() travels as KeyValue{name, renderSettingText}; the receiver applies
// each over RenderSettings{} with applyRenderSetting. Both ends are the settings table's rows
// (render_setting_table.h), so a new setting needs no new field. Shaders travel as
// ShaderUse{name, params}; sha256 is the master's to fill (the hashes of its copies). The
// shader path never travels: every host uses its own folders.
//
// Errors are one line naming the entry: "setting 'subpixels' = '9': must be 1..8",
// "setting 'sparkle' = '1': unknown setting 'sparkle'", "shader: no name",
// "shader 'glow': parameter 'radius' given twice". Checks across settings are
// validateRenderSettings'.
// Thread contract: pure functions.
#pragma once

#include "slabfarm/render_settings.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm {

v1::JobSettings jobSettingsToWire(const RenderSettings& settings);
Result<RenderSettings> jobSettingsFromWire(const v1::JobSettings& wire);

// The settings of a JobSubmit, both ways. A submit carries them in `settings`; `job_toml`, the
// job-file text of clients before it (deprecated), is read when `settings` is absent, so an
// old client still submits. The writer fills `job_toml` with a line an old master refuses
// ("unknown key ...") instead of leaving it empty, which an old master would read as a job of
// defaults. Errors: jobSettingsFromWire's after "submit: ", or the job-file reader's
// ("submitted job:3: render.subpixels = 9: must be 1..8").
void setJobSubmitSettings(v1::JobSubmit& submit, const RenderSettings& settings);
Result<RenderSettings> jobSubmitSettings(const v1::JobSubmit& submit);

}  // namespace slabfarm
