// The slab runner: a scene from the bundle cache rendered with the bundled idfile shader gives
// the slab's PGM beside the rows and leaves no staging folder; its rows (and the PGM) are the
// bytes a direct FrameRenderer::renderSlab gives; one renderer per job across slabs and frames;
// cancellation, shader mismatches and bad task fields fail with one line.
#include "slab_runner.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <set>

#include "bundle_cache.h"
#include "slabfarm/scene.h"
#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using testing_support::readFile;

void expectSameRows(const EncodedRows& a, const EncodedRows& b, const std::string& what) {
  EXPECT_EQ(a.compression, b.compression) << what;
  EXPECT_EQ(a.rowLengths, b.rowLengths) << what;
  EXPECT_EQ(a.bytes, b.bytes) << what;
}
void expectSameChannels(const EncodedLayerChannels& a, const EncodedLayerChannels& b, const std::string& what) {
  expectSameRows(a.alpha, b.alpha, what + " alpha");
  expectSameRows(a.red, b.red, what + " red");
  expectSameRows(a.green, b.green, what + " green");
  expectSameRows(a.blue, b.blue, what + " blue");
}

class SlabRunnerTest : public testing_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ::unsetenv("SLABFARM_SHADER_PATH");
    // The scene arrives as a worker gets it: bundled, put in the cache, unpacked there.
    Result<SceneBundle> bundle = makeSceneBundle(testing_support::writeTwoQuadGltf(dir_ / "src"));
    ASSERT_TRUE(bundle.ok()) << bundle.status().message();
    Result<std::unique_ptr<BundleCache>> cache = BundleCache::open(dir_ / "cache");
    ASSERT_TRUE(cache.ok());
    ASSERT_TRUE(cache.value()->put(bundle.value().sha256, bundle.value().bytes).isOk());
    Result<fs::path> scene = cache.value()->scenePath(bundle.value().sha256);
    ASSERT_TRUE(scene.ok());
    task_.jobId = "job-1";
    task_.scenePath = scene.value();
    task_.settings.width = 32;
    task_.settings.height = 24;
    task_.settings.subpixels = 2;
    task_.settings.threads = 2;
    task_.settings.slabRows = 8;
    task_.settings.shaders = {{"idfile", {}}};
    task_.outputFileName = "shot_0000.psd";
    task_.frame = 0;
    task_.y0 = 8;
    task_.y1 = 16;
    task_.stagingRoot = dir_ / "staging";
    Result<std::unique_ptr<SlabRunner>> runner = SlabRunner::create({});
    ASSERT_TRUE(runner.ok()) << runner.status().message();
    runner_ = std::move(runner).value();
  }
  SlabTask task_;
  std::unique_ptr<SlabRunner> runner_;
};

TEST_F(SlabRunnerTest, IdfileSlabReturnsItsPgmAndTheSameBytesAsADirectRender) {
  Result<SlabOutput> out = runner_->run(task_);
  ASSERT_TRUE(out.ok()) << out.status().message();
  const SlabOutput& o = out.value();
  EXPECT_EQ(o.slab.frame, 0);
  EXPECT_EQ(o.slab.y0, 8u);
  EXPECT_EQ(o.slab.y1, 16u);
  ASSERT_EQ(o.files.size(), 1u);
  EXPECT_EQ(o.files[0].relativeName, "shot_0000.ids.00008.pgm");
  const std::string pgm(o.files[0].bytes.begin(), o.files[0].bytes.end());
  const std::string header = "P5\n# slabfarm idfile: group ids, rows 8..15 of 32x24\n32 8\n65535\n";
  ASSERT_EQ(pgm.size(), header.size() + 32 * 8 * 2);
  EXPECT_EQ(pgm.substr(0, header.size()), header);
  // Both quads cross the middle rows: ids 1 (left) and 2 (right) and background 0 appear.
  std::set<int> ids;
  for (size_t i = header.size(); i < pgm.size(); i += 2) ids.insert((uint8_t(pgm[i]) << 8) | uint8_t(pgm[i + 1]));
  EXPECT_EQ(ids, (std::set<int>{0, 1, 2}));
  // No staging folder is left, not even the job's.
  EXPECT_TRUE(fs::is_empty(task_.stagingRoot));

  // The same slab straight through core, writing beside a real output path.
  Result<Scene> scene = loadScene(task_.scenePath);
  ASSERT_TRUE(scene.ok());
  Result<std::unique_ptr<FrameRenderer>> direct = FrameRenderer::create(scene.value(), task_.settings);
  ASSERT_TRUE(direct.ok()) << direct.status().message();
  fs::create_directories(dir_ / "direct");
  direct.value()->setOutputPath((dir_ / "direct/shot_0000.psd").string());
  Result<SlabResult> slab = direct.value()->renderSlab(8, 16);
  ASSERT_TRUE(slab.ok()) << slab.status().message();
  ASSERT_EQ(o.slab.layers.size(), slab.value().layers.size());
  for (size_t i = 0; i < o.slab.layers.size(); ++i)
    expectSameChannels(o.slab.layers[i], slab.value().layers[i], "layer " + std::to_string(i));
  expectSameChannels(o.slab.composite, slab.value().composite, "composite");
  EXPECT_EQ(readFile(dir_ / "direct/shot_0000.ids.00008.pgm"), pgm);
  EXPECT_TRUE(direct.value()->finishShaders().isOk());
}

TEST_F(SlabRunnerTest, OneRendererPerJobAcrossSlabsAndFrames) {
  task_.settings.frameLast = 1;
  ASSERT_TRUE(runner_->run(task_).ok());
  task_.frame = 1;
  task_.y0 = 0;
  task_.y1 = 8;
  Result<SlabOutput> second = runner_->run(task_);
  ASSERT_TRUE(second.ok()) << second.status().message();
  EXPECT_EQ(second.value().slab.frame, 1);
  EXPECT_EQ(second.value().files[0].relativeName, "shot_0000.ids.00000.pgm");
  EXPECT_TRUE(second.value().warnings.empty());
  EXPECT_EQ(runner_->jobsHeld(), 1u);

  // Other jobs: at most maxJobs (2) renderers are kept.
  for (const char* id : {"job-2", "job-3"}) {
    task_.jobId = id;
    ASSERT_TRUE(runner_->run(task_).ok());
  }
  EXPECT_EQ(runner_->jobsHeld(), 2u);
  EXPECT_TRUE(runner_->finishJob("job-3").isOk());
  EXPECT_TRUE(runner_->finishJob("job-1").isOk());  // already dropped: nothing to do
  EXPECT_EQ(runner_->jobsHeld(), 1u);
  EXPECT_TRUE(fs::is_empty(task_.stagingRoot));
}

TEST_F(SlabRunnerTest, AShaderNamedByFileIsTheWorkersOwn) {
  task_.settings.shaders = {{"/submitter/only/idfile.so", {}}};
  Result<SlabOutput> out = runner_->run(task_);
  ASSERT_TRUE(out.ok()) << out.status().message();
  ASSERT_EQ(out.value().files.size(), 1u);
}

TEST_F(SlabRunnerTest, GlowTempFileTravelsForTheMastersProcPhase) {
  // glow writes its slab's source rows beside the PSD at SlabLayers' end; the master's Proc
  // phase reads them, so they come back with the slab (first sub-pixel row 8 * S = 16).
  task_.settings.shaders = {{"glow", {{"threshold", "0"}}}};
  Result<SlabOutput> out = runner_->run(task_);
  ASSERT_TRUE(out.ok()) << out.status().message();
  ASSERT_EQ(out.value().files.size(), 1u);
  // `<PSD name>.glow<source layer id>.<first sub-pixel row, 8 digits>.tmp` (shaders/glow.c).
  const std::string& name = out.value().files[0].relativeName;
  EXPECT_EQ(name.rfind("shot_0000.psd.glow", 0), 0u) << name;
  EXPECT_NE(name.find(".00000016.tmp"), std::string::npos) << name;
  const std::vector<uint8_t>& bytes = out.value().files[0].bytes;
  ASSERT_EQ(bytes.size(), 20u + 64 * 16 * 3 * 4);  // header + 16 sub-pixel rows of 64 RGB floats
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 8), "SFGLOW01");
  EXPECT_TRUE(fs::is_empty(task_.stagingRoot));
  EXPECT_TRUE(runner_->finishJob("job-1").isOk());  // glow's Cleanup finds its file gone: fine
}

TEST_F(SlabRunnerTest, CancelledBeforeTheSlab) {
  Result<SlabOutput> out = runner_->run(task_, [] { return true; });
  ASSERT_FALSE(out.ok());
  EXPECT_EQ(out.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(out.status().message(), "job job-1, frame 0, rows 8..16: cancelled before the slab");
  EXPECT_FALSE(fs::exists(task_.stagingRoot) && !fs::is_empty(task_.stagingRoot));
  EXPECT_EQ(runner_->jobsHeld(), 0u);  // the renderer is not even built
}

TEST_F(SlabRunnerTest, RequiredShadersAreChecked) {
  Sha256 idfile{};
  for (const ShaderIdentity& s : runner_->shaders())
    if (s.name == "idfile") idfile = s.sha256;
  task_.requiredShaders = {{"idfile", idfile, ""}};
  EXPECT_TRUE(runner_->run(task_).ok());

  task_.jobId = "job-2";
  Sha256 other = idfile;
  other[0] ^= 1;
  task_.requiredShaders = {{"idfile", other, ""}};
  Result<SlabOutput> differs = runner_->run(task_);
  ASSERT_FALSE(differs.ok());
  EXPECT_EQ(differs.status().message(), "job job-2, frame 0, rows 8..16: shader 'idfile': this worker's idfile.so "
                                        "differs (sha256 " + shortHex(other) + ".. vs " + shortHex(idfile) + "..)");
  task_.requiredShaders = {{"sparkle", other, ""}};
  Result<SlabOutput> missing = runner_->run(task_);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("shader 'sparkle': this worker has no sparkle.so"), std::string::npos);
}

TEST_F(SlabRunnerTest, BadTaskFieldsAreRefused) {
  SlabTask t = task_;
  t.jobId = "../x";
  Result<SlabOutput> id = runner_->run(t);
  ASSERT_FALSE(id.ok());
  EXPECT_NE(id.status().message().find("job id '../x': must be"), std::string::npos) << id.status().message();
  t = task_;
  t.outputFileName = "../shot.psd";
  EXPECT_NE(runner_->run(t).status().message().find("output file name: name '../shot.psd': a '..' component"),
            std::string::npos);
  t.outputFileName = "sub/shot.psd";
  EXPECT_NE(runner_->run(t).status().message().find("a file name, without folders"), std::string::npos);
  t = task_;
  t.y1 = 25;
  EXPECT_NE(runner_->run(t).status().message().find("rows must satisfy y0 < y1 <= height 24"), std::string::npos);
  // A slab over half of the worker's memory, refused before its renderer is made (worker_limits.h).
  t = task_;
  t.settings.width = t.settings.height = 300000;
  t.settings.subpixels = 8;
  t.y0 = 0;
  t.y1 = 300000;
  EXPECT_NE(runner_->run(t).status().message().find("over half of this worker's memory"), std::string::npos);
  t = task_;
  t.scenePath = dir_ / "nothing.gltf";
  Result<SlabOutput> scene = runner_->run(t);
  ASSERT_FALSE(scene.ok());
  EXPECT_NE(scene.status().message().find("nothing.gltf"), std::string::npos) << scene.status().message();
  EXPECT_EQ(runner_->jobsHeld(), 0u);
}

}  // namespace
}  // namespace slabfarm::worker
