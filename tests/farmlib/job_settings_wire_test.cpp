// job_settings_wire: RenderSettings <-> v1::JobSettings both ways with every setting changed and
// shaders with parameters, the keys being renderSettingNames(), one-line errors naming the
// entry, and JobSubmit: the settings field for new clients, an old client's job_toml still read,
// and the job_toml a new client writes refused by the job-file reader an old master uses.
#include "slabfarm/job_settings_wire.h"

#include <gtest/gtest.h>

#include "slabfarm/render_job.h"

namespace slabfarm {
namespace {

// Every setting away from its default, and shaders with and without parameters.
RenderSettings changed() {
  Result<RenderJob> job = parseRenderJob(R"([render]
size = "1920x1080"
subpixels = 6
filter = "mitchell:4"
slab_rows = 32
frames = "3-24"
fps = 23.976
shutter = 0.3
passes = 8
ray_depth = 2
shading = "subpixel"
depth = 16
format = "psb"
transfer = "linear"
layers = ["diffuse", "coverage", "group_id"]
groups = "kind"
threads = 3
slab_timeout = 90
camera = "Main \"cam\", 1"

[[shader]]
name = "glow"
params = { radius = 6, threshold = 0.7 }

[[shader]]
name = "/studio/shaders/depth_v2.so"
)", "changed.toml");
  EXPECT_TRUE(job.ok()) << job.status().message();
  RenderSettings s = job.ok() ? job.value().settings : RenderSettings{};
  s.seed = UINT64_MAX;  // past what a job file holds: the wire carries all of uint64
  s.shaderPath = {"/home/artist/shaders"};
  return s;
}

// Every setting's text and every shader the same: what the wire carries of them.
void expectSame(const RenderSettings& a, const RenderSettings& b) {
  EXPECT_EQ(jobSettingsToWire(a).DebugString(), jobSettingsToWire(b).DebugString());
}

TEST(JobSettingsWire, EverySettingAndShaderTravels) {
  const RenderSettings s = changed();
  const v1::JobSettings wire = jobSettingsToWire(s);
  ASSERT_EQ(size_t(wire.settings_size()), renderSettingNames().size());
  for (int i = 0; i < wire.settings_size(); ++i) {
    EXPECT_EQ(wire.settings(i).key(), renderSettingNames()[size_t(i)]);
    EXPECT_NE(wire.settings(i).value(), renderSettingText(RenderSettings{}, wire.settings(i).key()))
        << wire.settings(i).key() << " should differ from its default here";
  }
  ASSERT_EQ(wire.shaders_size(), 2);
  EXPECT_EQ(wire.shaders(0).sha256(), "") << "the master's to fill";
  Result<RenderSettings> back = jobSettingsFromWire(wire);
  ASSERT_TRUE(back.ok()) << back.status().message();
  expectSame(s, back.value());
  EXPECT_TRUE(back.value().shaderPath.empty()) << "the sender's folders never travel";
}

TEST(JobSettingsWire, MissingSettingsKeepTheirDefaults) {
  v1::JobSettings wire;
  v1::KeyValue* kv = wire.add_settings();
  kv->set_key("width");
  kv->set_value("800");
  Result<RenderSettings> back = jobSettingsFromWire(wire);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(renderSettingText(back.value(), "size"), "800x360");
  expectSame(back.value(), [] {
    RenderSettings d;
    d.width = 800;
    return d;
  }());
}

TEST(JobSettingsWire, ErrorsNameTheEntry) {
  v1::JobSettings wire = jobSettingsToWire(RenderSettings{});
  wire.mutable_settings(1)->set_value("9");
  EXPECT_EQ(jobSettingsFromWire(wire).status().message(), "setting 'subpixels' = '9': must be 1..8");
  wire = jobSettingsToWire(RenderSettings{});
  wire.mutable_settings(0)->set_key("sparkle");
  EXPECT_EQ(jobSettingsFromWire(wire).status().message(),
            "setting 'sparkle' = '640x360': unknown setting 'sparkle'");

  RenderSettings s;
  s.shaders.push_back(ShaderSpec{"glow", {{"radius", "6"}}});
  wire = jobSettingsToWire(s);
  wire.mutable_shaders(0)->set_name("");
  EXPECT_EQ(jobSettingsFromWire(wire).status().message(), "shader: no name");
  wire = jobSettingsToWire(s);
  wire.mutable_shaders(0)->mutable_params(0)->set_value("6,7");
  EXPECT_EQ(jobSettingsFromWire(wire).status().message(),
            "shader 'glow': parameter 'radius': keys and values must not contain ',' (nor keys '=')");
  wire = jobSettingsToWire(s);
  *wire.mutable_shaders(0)->add_params() = wire.shaders(0).params(0);
  EXPECT_EQ(jobSettingsFromWire(wire).status().message(), "shader 'glow': parameter 'radius' given twice");
  wire.mutable_shaders(0)->mutable_params(1)->set_key("");
  EXPECT_EQ(jobSettingsFromWire(wire).status().message(), "shader 'glow': a parameter without a key");
}

TEST(JobSubmitSettings, ANewClientsSubmitReadsBack) {
  const RenderSettings s = changed();
  v1::JobSubmit submit;
  setJobSubmitSettings(submit, s);
  ASSERT_TRUE(submit.has_settings());
  Result<RenderSettings> back = jobSubmitSettings(submit);
  ASSERT_TRUE(back.ok()) << back.status().message();
  expectSame(s, back.value());
  submit.mutable_settings()->mutable_settings(1)->set_value("9");
  EXPECT_EQ(jobSubmitSettings(submit).status().message(),
            "submit: setting 'subpixels' = '9': must be 1..8");
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"  // job_toml: what old peers use

TEST(JobSubmitSettings, AnOldMasterRefusesANewClientsSubmitByName) {
  v1::JobSubmit submit;
  setJobSubmitSettings(submit, RenderSettings{});
  // What a master from before JobSubmit.settings did with every submit.
  Result<RenderJob> old = parseRenderJob(submit.job_toml(), "submitted job");
  ASSERT_FALSE(old.ok()) << "an old master would render a job of defaults";
  EXPECT_EQ(old.status().message(),
            "submitted job:2: unknown key requires_a_master_that_reads_JobSubmit_settings");
}

TEST(JobSubmitSettings, AnOldClientsJobTomlIsStillRead) {
  v1::JobSubmit submit;
  submit.set_job_toml("[render]\nsize = \"32x16\"\nsubpixels = 2\n\n[[shader]]\nname = \"glow\"\n");
  Result<RenderSettings> back = jobSubmitSettings(submit);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(renderSettingText(back.value(), "size"), "32x16");
  EXPECT_EQ(back.value().subpixels, 2);
  ASSERT_EQ(back.value().shaders.size(), 1u);
  EXPECT_EQ(back.value().shaders[0].nameOrPath, "glow");
  submit.set_job_toml("[render]\nsubpixels = 9\n");
  EXPECT_EQ(jobSubmitSettings(submit).status().message(),
            "submitted job:2: render.subpixels = 9: must be 1..8");
}

#pragma GCC diagnostic pop

}  // namespace
}  // namespace slabfarm
