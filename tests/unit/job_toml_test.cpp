// jobToml: the TOML it writes reads back, through the job-file parser, as the same settings
// and shaders.
#include "slabfarm/job_toml.h"

#include <gtest/gtest.h>

#include "slabfarm/render_job.h"

namespace slabfarm {
namespace {

RenderJob parsed(const RenderSettings& settings) {
  Result<std::string> toml = jobToml(settings);
  EXPECT_TRUE(toml.ok()) << toml.status().message();
  Result<RenderJob> job = parseRenderJob(toml.ok() ? toml.value() : "", "submitted.toml");
  EXPECT_TRUE(job.ok()) << job.status().message() << "\n" << (toml.ok() ? toml.value() : "");
  return job.ok() ? job.value() : RenderJob{};
}

void expectSame(const RenderSettings& a, const RenderSettings& b) {
  for (const std::string& name : renderSettingNames())
    EXPECT_EQ(renderSettingText(a, name), renderSettingText(b, name)) << name;
  ASSERT_EQ(a.shaders.size(), b.shaders.size());
  for (size_t i = 0; i < a.shaders.size(); ++i) {
    EXPECT_EQ(a.shaders[i].nameOrPath, b.shaders[i].nameOrPath);
    EXPECT_EQ(a.shaders[i].params, b.shaders[i].params);
  }
}

TEST(JobToml, DefaultsReadBack) {
  const RenderSettings defaults;
  const RenderJob job = parsed(defaults);
  expectSame(defaults, job.settings);
  EXPECT_TRUE(job.scene.empty());
  EXPECT_TRUE(job.output.empty());
}

TEST(JobToml, EverySettingReadsBack) {
  RenderSettings s;
  for (auto [name, text] : std::initializer_list<std::pair<const char*, const char*>>{
           {"size", "1920x1080"}, {"subpixels", "6"}, {"filter", "mitchell:4"},
           {"slab_rows", "32"}, {"frames", "3-24"}, {"fps", "23.976"}, {"shutter", "0.3"},
           {"passes", "8"}, {"ray_depth", "2"}, {"shading", "subpixel"}, {"depth", "16"}, {"format", "psb"},
           {"transfer", "linear"}, {"layers", "diffuse,coverage,group_id"}, {"groups", "kind"},
           {"threads", "3"}, {"slab_timeout", "45"}, {"seed", "9223372036854775807"},
           {"camera", "Main \"cam\" \\ caméra\t1"}}) {
    Status st = applyRenderSetting(s, name, text);
    ASSERT_TRUE(st.isOk()) << name << ": " << st.message();
  }
  s.shaders.push_back(ShaderSpec{"glow", {{"radius", "6"}, {"threshold", "0.7"}}});
  s.shaders.push_back(ShaderSpec{"idfile", {}});
  s.shaders.push_back(ShaderSpec{"/studio/shaders/depth_v2.so", {{"far", "100"}}});
  const RenderJob job = parsed(s);
  expectSame(s, job.settings);
  // Everything differs from the defaults, so a setting dropped on the way would show.
  const RenderSettings defaults;
  for (const std::string& name : renderSettingNames())
    EXPECT_NE(renderSettingText(defaults, name), renderSettingText(job.settings, name)) << name;
}

TEST(JobToml, NoLayersAndTinyShutterReadBack) {
  RenderSettings s;
  ASSERT_TRUE(applyRenderSetting(s, "layers", "none").isOk());
  ASSERT_TRUE(applyRenderSetting(s, "shutter", "1e-05").isOk());
  ASSERT_TRUE(applyRenderSetting(s, "frames", "7").isOk());
  expectSame(s, parsed(s).settings);
}

TEST(JobToml, LeavesOutTheSubmittersShaderPath) {
  RenderSettings s;
  s.shaderPath = {"/home/artist/shaders"};
  Result<std::string> toml = jobToml(s);
  ASSERT_TRUE(toml.ok());
  EXPECT_EQ(toml.value().find("shader_path"), std::string::npos) << toml.value();
  EXPECT_EQ(toml.value().find("/home/artist"), std::string::npos) << toml.value();
}

TEST(JobToml, RefusesASeedTomlCannotHold) {
  RenderSettings s;
  s.seed = uint64_t(1) << 63;
  Result<std::string> toml = jobToml(s);
  ASSERT_FALSE(toml.ok());
  EXPECT_EQ(toml.status().message(),
            "seed 9223372036854775808: a job file holds at most 9223372036854775807");
}

TEST(JobToml, EscapesStrings) {
  EXPECT_EQ(tomlString("a\"b\\c"), "\"a\\\"b\\\\c\"");
  EXPECT_EQ(tomlString(std::string("\x01\x7f\n", 3)), "\"\\u0001\\u007F\\n\"");
  EXPECT_EQ(tomlString("é"), "\"é\"");
}

}  // namespace
}  // namespace slabfarm
