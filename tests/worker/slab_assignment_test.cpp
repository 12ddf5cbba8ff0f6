// readAssignment: the settings applied over the defaults by name, shaders with their
// parameters and required identities (a shader named by file is the worker's own by stem),
// and one-line errors for a bad hash, a bad setting, an unknown setting, a nameless shader.
#include "slab_assignment.h"

#include <gtest/gtest.h>

#include "slabfarm/render_settings.h"

namespace slabfarm::worker {
namespace {

v1::SlabAssignment sample() {
  v1::SlabAssignment a;
  a.set_job_id("j7");
  a.set_frame(3);
  a.set_slab_index(2);
  a.set_y0(16);
  a.set_y1(24);
  a.set_attempt(5);
  a.set_output_name("shot_0003.psd");
  a.mutable_bundle()->set_sha256(std::string(32, '\x11'));
  a.mutable_bundle()->set_size(1234);
  for (auto [k, v] : {std::pair{"size", "64x48"}, {"subpixels", "3"}, {"filter", "mitchell:2"}, {"frames", "0-9"}}) {
    v1::KeyValue* kv = a.mutable_settings()->add_settings();
    kv->set_key(k);
    kv->set_value(v);
  }
  v1::ShaderUse* glow = a.mutable_settings()->add_shaders();
  glow->set_name("/studio/glow_v2.so");
  glow->set_sha256(std::string(32, '\x22'));
  v1::KeyValue* p = glow->add_params();
  p->set_key("threshold");
  p->set_value("0.5");
  return a;
}

TEST(SlabAssignment, ReadsTheTaskSettingsAndShaders) {
  Result<AssignedSlab> r = readAssignment(sample());
  ASSERT_TRUE(r.ok()) << r.status().message();
  const AssignedSlab& s = r.value();
  EXPECT_EQ(s.bundle, *sha256FromBytes(std::string(32, '\x11')));
  EXPECT_EQ(s.bundleSize, 1234u);
  EXPECT_EQ(s.slabIndex, 2u);
  EXPECT_EQ(s.attempt, 5u);
  EXPECT_EQ(s.task.jobId, "j7");
  EXPECT_EQ(s.task.frame, 3);
  EXPECT_EQ(s.task.y0, 16u);
  EXPECT_EQ(s.task.y1, 24u);
  EXPECT_EQ(s.task.outputFileName, "shot_0003.psd");
  EXPECT_EQ(renderSettingText(s.task.settings, "size"), "64x48");
  EXPECT_EQ(s.task.settings.subpixels, 3);
  EXPECT_EQ(renderSettingText(s.task.settings, "filter"), "mitchell:2");
  EXPECT_EQ(s.task.settings.frameLast, 9);
  // What the message does not set keeps its default.
  EXPECT_EQ(s.task.settings.passes, RenderSettings{}.passes);
  ASSERT_EQ(s.task.settings.shaders.size(), 1u);
  EXPECT_EQ(s.task.settings.shaders[0].nameOrPath, "/studio/glow_v2.so");
  EXPECT_EQ(s.task.settings.shaders[0].params, (std::vector<std::pair<std::string, std::string>>{{"threshold", "0.5"}}));
  ASSERT_EQ(s.task.requiredShaders.size(), 1u);
  EXPECT_EQ(s.task.requiredShaders[0].name, "glow_v2");
  EXPECT_EQ(s.task.requiredShaders[0].sha256, *sha256FromBytes(std::string(32, '\x22')));
}

TEST(SlabAssignment, ErrorsNameTheField) {
  v1::SlabAssignment a = sample();
  a.mutable_bundle()->set_sha256("abc");
  EXPECT_EQ(readAssignment(a).status().message(), "bundle sha256: 3 bytes, expected 32");

  a = sample();
  a.mutable_settings()->mutable_settings(1)->set_value("9");
  EXPECT_EQ(readAssignment(a).status().message(), "setting 'subpixels' = '9': must be 1..8");

  a = sample();
  a.mutable_settings()->mutable_settings(0)->set_key("sparkle");
  EXPECT_EQ(readAssignment(a).status().message(), "setting 'sparkle' = '64x48': unknown setting 'sparkle'");

  a = sample();
  a.mutable_settings()->mutable_shaders(0)->set_sha256("");
  EXPECT_EQ(readAssignment(a).status().message(), "shader '/studio/glow_v2.so': sha256 of 0 bytes, expected 32");

  a = sample();
  a.mutable_settings()->mutable_shaders(0)->set_name("");
  EXPECT_EQ(readAssignment(a).status().message(), "shader: no name");
}

}  // namespace
}  // namespace slabfarm::worker
