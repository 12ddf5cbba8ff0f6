// Fuzz target: TOML job files (core/settings: parseRenderJob, as `render --job` and
// `submit --job` read them; the master reads an old client's job_toml the same way), then
// validateRenderSettings. Checked beyond "no crash": settings that parse are written back as a
// job file (jobToml) that parses again and writes the same text (the writer's promise).
#include <cstdlib>
#include <string_view>

#include "slabfarm/job_toml.h"
#include "slabfarm/render_job.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slabfarm;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  Result<RenderJob> job = parseRenderJob(text, "fuzz.toml");
  if (!job.ok()) return 0;
  (void)validateRenderSettings(job.value().settings);
  Result<std::string> written = jobToml(job.value().settings);
  if (!written.ok()) return 0;
  Result<RenderJob> again = parseRenderJob(written.value(), "written.toml");
  if (!again.ok()) std::abort();
  Result<std::string> rewritten = jobToml(again.value().settings);
  if (!rewritten.ok() || rewritten.value() != written.value()) std::abort();
  return 0;
}
