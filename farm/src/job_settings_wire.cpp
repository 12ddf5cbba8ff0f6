// Render settings <-> v1::JobSettings (slabfarm/job_settings_wire.h).
#include "slabfarm/job_settings_wire.h"

#include "slabfarm/relative_name.h"
#include "slabfarm/render_job.h"

namespace slabfarm {
namespace {

// What an old master (one that reads only job_toml) finds: a key it refuses by name, so the
// submitter reads "submitted job:2: unknown key requires_a_master_that_reads_JobSubmit_settings".
constexpr const char* kJobTomlForOldMasters =
    "# this job's settings are in JobSubmit.settings (docs/protocol.md, \"Job settings\")\n"
    "requires_a_master_that_reads_JobSubmit_settings = true\n";

void addKeyValue(google::protobuf::RepeatedPtrField<v1::KeyValue>& list, const std::string& key,
                 const std::string& value) {
  v1::KeyValue* kv = list.Add();
  kv->set_key(key);
  kv->set_value(value);
}

}  // namespace

v1::JobSettings jobSettingsToWire(const RenderSettings& settings) {
  v1::JobSettings wire;
  for (const std::string& name : renderSettingNames())
    addKeyValue(*wire.mutable_settings(), name, renderSettingText(settings, name));
  for (const ShaderSpec& spec : settings.shaders) {
    v1::ShaderUse* use = wire.add_shaders();
    use->set_name(spec.nameOrPath);
    for (const auto& [key, value] : spec.params) addKeyValue(*use->mutable_params(), key, value);
  }
  return wire;
}

Result<RenderSettings> jobSettingsFromWire(const v1::JobSettings& wire) {
  RenderSettings settings;
  // The job's settings over the defaults, one by one, as a job file's [render] table is read.
  for (const v1::KeyValue& kv : wire.settings()) {
    if (Status s = applyRenderSetting(settings, kv.key(), kv.value()); !s.isOk())
      return s.withContext("setting " + quotedName(kv.key()) + " = " + quotedName(kv.value()));
  }
  for (const v1::ShaderUse& use : wire.shaders()) {
    ShaderSpec spec;
    spec.nameOrPath = use.name();
    for (const v1::KeyValue& kv : use.params()) spec.params.emplace_back(kv.key(), kv.value());
    if (Status s = checkShaderSpec(spec); !s.isOk()) return s;
    settings.shaders.push_back(std::move(spec));
  }
  return settings;
}

// The one place that touches the deprecated field.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"

void setJobSubmitSettings(v1::JobSubmit& submit, const RenderSettings& settings) {
  *submit.mutable_settings() = jobSettingsToWire(settings);
  submit.set_job_toml(kJobTomlForOldMasters);
}

Result<RenderSettings> jobSubmitSettings(const v1::JobSubmit& submit) {
  if (submit.has_settings()) {
    Result<RenderSettings> settings = jobSettingsFromWire(submit.settings());
    if (!settings.ok()) return settings.status().withContext("submit");
    return settings;
  }
  // A client from before JobSubmit.settings: its job text, read as a job file.
  Result<RenderJob> job = parseRenderJob(submit.job_toml(), "submitted job");
  if (!job.ok()) return job.status();
  return std::move(job).value().settings;
}

#pragma GCC diagnostic pop

}  // namespace slabfarm
