// status_json.h: the one definition of the JOB and WORKER objects (docs/api.md) — their keys in
// order, the detail's frames and slabs with their nulls, a worker's current slab.
#include "slabfarm/status_json.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace slabfarm {
namespace {

std::vector<std::string> keys(const nlohmann::ordered_json& o) {
  std::vector<std::string> out;
  for (auto it = o.begin(); it != o.end(); ++it) out.push_back(it.key());
  return out;
}

TEST(StatusJson, AJobHasTheDocumentedKeysInOrder) {
  v1::JobStatus s;
  s.set_job_id("j3");
  s.set_state(v1::JobStatus::FAILED);
  s.set_error("frame 1: boom");
  s.add_outputs("/out/a.psd");
  const nlohmann::ordered_json j = jobJson(s);
  EXPECT_EQ(keys(j), (std::vector<std::string>{"id", "state", "frames_done", "frames_total", "slabs_done",
                                               "slabs_total", "error", "outputs", "owner"}));
  EXPECT_EQ(j["state"], "failed");
  EXPECT_EQ(j["outputs"], nlohmann::ordered_json::array({"/out/a.psd"}));
  EXPECT_FALSE(j.contains("frames"));
  EXPECT_STREQ(jobStateText(v1::JobStatus::STATE_UNSPECIFIED), "unknown");
}

TEST(StatusJson, TheDetailAddsFramesWithNullsWhereNothingIsKnownYet) {
  v1::JobStatus s;
  s.set_job_id("j1");
  v1::FrameProgress* f = s.add_frames();
  f->set_frame(7);
  f->set_state(v1::FrameProgress::RENDERING);
  f->set_assembly_seconds(3);  // not written: not shown
  v1::SlabProgress* waiting = f->add_slabs();
  waiting->set_state(v1::SlabProgress::WAITING);
  waiting->set_render_seconds(9);  // not done: not shown
  v1::SlabProgress* done = f->add_slabs();
  done->set_index(1);
  done->set_state(v1::SlabProgress::DONE);
  done->set_worker("w1");
  done->set_render_seconds(0.125);
  const nlohmann::ordered_json j = jobDetailJson(s);
  EXPECT_EQ(keys(j).back(), "frames");
  const auto& frame = j["frames"][0];
  EXPECT_EQ(keys(frame), (std::vector<std::string>{"frame", "state", "assembly_seconds", "slabs"}));
  EXPECT_EQ(frame["state"], "rendering");
  EXPECT_TRUE(frame["assembly_seconds"].is_null());
  EXPECT_EQ(keys(frame["slabs"][0]), (std::vector<std::string>{"index", "row0", "rows", "state", "worker", "render_seconds"}));
  EXPECT_EQ(frame["slabs"][0]["state"], "waiting");
  EXPECT_TRUE(frame["slabs"][0]["worker"].is_null());
  EXPECT_TRUE(frame["slabs"][0]["render_seconds"].is_null());
  EXPECT_EQ(frame["slabs"][1]["worker"], "w1");
  EXPECT_EQ(frame["slabs"][1]["render_seconds"], 0.125);
  f->set_state(v1::FrameProgress::WRITTEN);
  EXPECT_EQ(jobDetailJson(s)["frames"][0]["assembly_seconds"], 3);
}

TEST(StatusJson, AWorkersSlabIsItsFirstInFlightOrNull) {
  v1::WorkerStatus w;
  w.mutable_hello()->set_worker_id("w1");
  w.mutable_hello()->set_build_id("slabfarm 0.1.0+abc");
  v1::ShaderIdentity* shader = w.mutable_hello()->add_shaders();
  shader->set_name("glow");
  shader->set_sha256(std::string(32, '\x01'));
  nlohmann::ordered_json j = workerJson(w);
  EXPECT_TRUE(j["slab"].is_null());
  EXPECT_EQ(j["slabs"], nlohmann::ordered_json::array());
  EXPECT_EQ(j["version"], "slabfarm 0.1.0+abc");
  std::string hex;
  for (int i = 0; i < 32; ++i) hex += "01";
  EXPECT_EQ(j["shaders"][0]["sha256"], hex);
  w.add_slabs("j1/3/2");
  w.add_slabs("j2/0/0");
  j = workerJson(w);
  EXPECT_EQ(j["slab"], "j1/3/2");
  EXPECT_EQ(j["slabs"].size(), 2u);
}

}  // namespace
}  // namespace slabfarm
