// The slab process without a master (slab_sandbox.h, slab_process.h; docs/sandbox.md): this test
// binary is the child (worker_tests_main.cpp serves `__slab-process`). A slab rendered there
// gives the same rows as in process, and the process (with its loaded scene) is kept between
// slabs; a shader that crashes fails its slab naming the shader and the signal, one that hangs
// is killed at slab_timeout, a cancel kills the process at once; the next slab is served by a
// fresh process; the memory limit is the process's RLIMIT_AS and a shader that allocates past it
// fails with its name.
#include "slab_sandbox.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "bundle_cache.h"
#include "slab_render_task.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/proto/wire_codec.h"
#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr uint64_t kMemoryLimit = uint64_t{1536} << 20;

class SlabSandboxTest : public testing_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ::unsetenv("SLABFARM_SHADER_PATH");
    Result<SceneBundle> bundle = makeSceneBundle(testing_support::writeTwoQuadGltf(dir_ / "src"));
    ASSERT_TRUE(bundle.ok()) << bundle.status().message();
    Result<std::unique_ptr<BundleCache>> cache = BundleCache::open(dir_ / "cache");
    ASSERT_TRUE(cache.ok());
    ASSERT_TRUE(cache.value()->put(bundle.value().sha256, bundle.value().bytes).isOk());
    Result<fs::path> scene = cache.value()->scenePath(bundle.value().sha256);
    ASSERT_TRUE(scene.ok());
    scene_ = scene.value();
    SlabRunnerOptions ro;
    ro.shaderDirectories = {SLABFARM_SANDBOX_SHADER_DIR};
    ro.threads = 2;
    Result<std::unique_ptr<SlabRunner>> runner = SlabRunner::create(ro);
    ASSERT_TRUE(runner.ok()) << runner.status().message();
    runner_ = std::move(runner).value();
    SlabSandboxOptions so;
    so.shaderDirectories = ro.shaderDirectories;
    so.threads = 2;
    so.memoryBytes = kMemoryLimit;
    Result<std::unique_ptr<SlabSandbox>> sandbox = SlabSandbox::create(so);
    ASSERT_TRUE(sandbox.ok()) << sandbox.status().message();
    sandbox_ = std::move(sandbox).value();
  }

  // Rows [y0, y1) of a 32x24 frame with `shader` after the standard layers.
  std::pair<v1::SlabAssignment, SlabTask> slab(const std::string& shader, uint32_t y0, uint32_t y1,
                                               uint32_t timeout = 60,
                                               std::vector<std::pair<std::string, std::string>> params = {}) const {
    RenderSettings s;
    s.width = 32;
    s.height = 24;
    s.subpixels = 2;
    s.slabRows = 8;
    s.slabTimeout = timeout;
    s.shaders = {{shader, params}};
    v1::SlabAssignment a;
    a.set_job_id("job-" + shader);
    a.set_frame(0);
    a.set_slab_index(y0 / 8);
    a.set_y0(y0);
    a.set_y1(y1);
    a.set_attempt(1);
    a.mutable_bundle()->set_sha256(std::string(32, '\1'));
    a.set_output_name("shot_0000.psd");
    *a.mutable_settings() = jobSettingsToWire(s);
    for (const ShaderIdentity& id : runner_->shaders())
      if (id.name == requiredShaderName(shader))
        a.mutable_settings()->mutable_shaders(0)->set_sha256(std::string(id.sha256.begin(), id.sha256.end()));
    Result<AssignedSlab> assigned = readAssignment(a);
    EXPECT_TRUE(assigned.ok()) << assigned.status().message();
    SlabTask task = assigned.ok() ? assigned.value().task : SlabTask{};
    task.scenePath = scene_;
    task.stagingRoot = dir_ / "staging";
    return {a, task};
  }

  TaskOutcome inSandbox(const std::pair<v1::SlabAssignment, SlabTask>& s) {
    return sandbox_->render(s.first, s.second, "slab", notCancelled_);
  }

  static std::string failureOf(const TaskOutcome& out) {
    if (!out.message) return "(no message)";
    const v1::SlabResultHeader& h = out.message->envelope.result();
    return h.ok() ? "(ok)" : h.error();
  }

  static std::string limitLine(pid_t pid, const std::string& name) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/limits");
    for (std::string line; std::getline(in, line);)
      if (line.rfind(name, 0) == 0) return line;
    return "";
  }

  fs::path scene_;
  std::unique_ptr<SlabRunner> runner_;
  std::unique_ptr<SlabSandbox> sandbox_;
  std::atomic<bool> notCancelled_{false};
};

TEST_F(SlabSandboxTest, RowsAreTheInProcessBytesAndTheProcessIsKept) {
  const auto first = slab("sandbox_hog", 0, 8, 60, {{"mib", "1"}});  // allocates 1 MiB: well behaved
  TaskOutcome sandboxed = inSandbox(first);
  ASSERT_TRUE(sandboxed.message) << failureOf(sandboxed);
  ASSERT_TRUE(sandboxed.message->envelope.result().ok()) << failureOf(sandboxed);
  const pid_t pid = sandbox_->pid();
  EXPECT_GT(pid, 0);
  TaskOutcome direct = renderTaskOutcome(*runner_, first.first, first.second, "slab", {});
  ASSERT_TRUE(direct.message && direct.message->envelope.result().ok()) << failureOf(direct);
  // Same header (timings aside) and the same payload frames, byte for byte.
  v1::SlabResultHeader a = sandboxed.message->envelope.result(), b = direct.message->envelope.result();
  a.clear_statistics();
  b.clear_statistics();
  EXPECT_EQ(a.SerializeAsString(), b.SerializeAsString());
  ASSERT_EQ(sandboxed.message->payload.size(), direct.message->payload.size());
  ASSERT_GT(sandboxed.message->payload.size(), 4u);
  for (size_t i = 0; i < direct.message->payload.size(); ++i)
    EXPECT_EQ(sandboxed.message->payload[i].to_string_view(), direct.message->payload[i].to_string_view()) << "frame " << i;
  // The next slab of the job goes to the same process (its renderer kept: the scene stays loaded).
  TaskOutcome second = inSandbox(slab("sandbox_hog", 8, 16, 60, {{"mib", "1"}}));
  ASSERT_TRUE(second.message && second.message->envelope.result().ok()) << failureOf(second);
  EXPECT_EQ(sandbox_->pid(), pid);
  EXPECT_TRUE(sandbox_->finishJob("job-sandbox_hog").isOk());
  EXPECT_EQ(sandbox_->pid(), pid);
}

TEST_F(SlabSandboxTest, ACrashingShaderFailsItsSlabByNameAndTheNextSlabIsServed) {
  TaskOutcome out = inSandbox(slab("sandbox_crash", 0, 8));
  const std::string error = failureOf(out);
  EXPECT_EQ(error.rfind("job job-sandbox_crash, frame 0, rows 0..8: shader \"sandbox_crash\" crashed: SIGSEGV", 0), 0u)
      << error;
  EXPECT_EQ(sandbox_->pid(), -1);
  TaskOutcome next = inSandbox(slab("sandbox_hog", 0, 8, 60, {{"mib", "1"}}));
  ASSERT_TRUE(next.message && next.message->envelope.result().ok()) << failureOf(next);
  EXPECT_GT(sandbox_->pid(), 0);
}

TEST_F(SlabSandboxTest, AHangingShaderIsKilledAtSlabTimeout) {
  const Clock::time_point t0 = Clock::now();
  TaskOutcome out = inSandbox(slab("sandbox_hang", 0, 8, 1));
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(failureOf(out), "job job-sandbox_hang, frame 0, rows 0..8: slab exceeded slab_timeout 1s");
  EXPECT_GE(seconds, 1.0);
  EXPECT_LT(seconds, 5.0);
  EXPECT_EQ(sandbox_->pid(), -1);
}

TEST_F(SlabSandboxTest, ACancelKillsTheProcessAtOnce) {
  std::atomic<bool> cancelled{false};
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    cancelled = true;
  });
  const auto s = slab("sandbox_hang", 0, 8, 60);
  const Clock::time_point t0 = Clock::now();
  TaskOutcome out = sandbox_->render(s.first, s.second, "slab", cancelled);
  canceller.join();
  EXPECT_FALSE(out.message) << failureOf(out);
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 3.0);
  EXPECT_EQ(sandbox_->pid(), -1);
}

TEST_F(SlabSandboxTest, TheMemoryLimitIsInPlaceAndAShaderPastItFailsByName) {
  TaskOutcome ok = inSandbox(slab("sandbox_hog", 0, 8, 60, {{"mib", "1"}}));
  ASSERT_TRUE(ok.message && ok.message->envelope.result().ok()) << failureOf(ok);
  std::istringstream line(limitLine(sandbox_->pid(), "Max address space"));
  std::string w1, w2, w3, soft, hard;
  line >> w1 >> w2 >> w3 >> soft >> hard;
  EXPECT_EQ(soft, std::to_string(kMemoryLimit));
  EXPECT_EQ(hard, std::to_string(kMemoryLimit));
  EXPECT_NE(limitLine(sandbox_->pid(), "Max core file size").find(" 0 "), std::string::npos);
  // 3 GiB would be fine without the limit (the test machine has it; the hog touches every page).
  TaskOutcome out = inSandbox(slab("sandbox_hog", 0, 8, 60, {{"mib", "3072"}}));
  const std::string error = failureOf(out);
  EXPECT_EQ(error, "job job-sandbox_hog, frame 0, rows 0..8: shader \"sandbox_hog\" crashed: SIGABRT (the slab "
                   "process may use 1536 MiB)");
}

}  // namespace
}  // namespace slabfarm::worker
