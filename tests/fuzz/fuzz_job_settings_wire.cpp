// Fuzz target: a JobSubmit's settings as the master reads them (farm/job_settings_wire.h:
// jobSubmitSettings — the wire settings, or an old client's job_toml), the input being the
// serialized JobSubmit. Checked beyond "no crash": settings that are accepted travel again
// (jobSettingsToWire, jobSettingsFromWire) as the master forwards them to workers.
#include <cstdlib>

#include "fuzz_quiet_protobuf.h"
#include "slabfarm/job_settings_wire.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slabfarm;
  v1::JobSubmit submit;
  if (!submit.ParseFromArray(data, int(size))) return 0;
  Result<RenderSettings> settings = jobSubmitSettings(submit);
  if (!settings.ok()) return 0;
  (void)validateRenderSettings(settings.value());
  if (!jobSettingsFromWire(jobSettingsToWire(settings.value())).ok()) std::abort();
  return 0;
}
