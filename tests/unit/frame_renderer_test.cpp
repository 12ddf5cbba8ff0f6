// FrameRenderer end to end in-process: render -> PSD -> our reader. The layer identity, the
// pass combination of docs/rendering.md, slab-split invariance of the slab results, the
// standard layers' names and modes, and slabs sharing the process's thread pool.
#include "slabfarm/frame_renderer.h"
#include "slabfarm/in_process_render.h"
#include "test_support.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "slabfarm/demo_scene.h"
#include "slabfarm/mesh_primitives.h"
#include "slabfarm/psd_reader.h"
#include "slabfarm/thread_pool.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

fs::path tempPath(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / "frame_renderer_test";
  fs::create_directories(dir);
  return dir / name;
}

RenderSettings linearSettings(uint32_t w, uint32_t h) {
  RenderSettings s;
  s.width = w;
  s.height = h;
  s.subpixels = 1;
  s.depth = 32;
  s.threads = 2;
  s.layers = allStandardLayers();
  return s;
}

// An emissive square facing +Z at depth z (a camera on +Z looking down -Z sees it).
uint32_t addSquare(Scene& scene, Vec3 colour, float opacity, float z, float size) {
  Mesh m = makePlane(size, size);
  m.material = uint32_t(scene.materials.size());
  Material mat;
  mat.name = "square";
  mat.diffuse = mat.ambient = mat.specular = {0, 0, 0};
  mat.luminance = colour;
  mat.opacity = opacity;
  mat.alphaMode = opacity < 1 ? AlphaMode::kBlend : AlphaMode::kOpaque;
  mat.twoSided = true;
  scene.materials.push_back(mat);
  scene.meshes.push_back(m);
  Node n;
  n.name = "square" + std::to_string(scene.nodes.size());
  n.translation = {0, 0, z};
  n.rotation = quatFromAxisAngle({1, 0, 0}, 1.5707963f);  // +Y up -> +Z towards the camera
  n.meshes = {uint32_t(scene.meshes.size() - 1)};
  n.objectId = uint32_t(scene.nodes.size()) + 1;
  scene.roots.push_back(uint32_t(scene.nodes.size()));
  scene.nodes.push_back(n);
  return n.objectId;
}

void addOrthoCamera(Scene& scene, float halfHeight) {
  Node n;
  n.name = "camera";
  n.translation = {0, 0, 10};
  scene.roots.push_back(uint32_t(scene.nodes.size()));
  scene.nodes.push_back(n);
  Camera c;
  c.name = "ortho";
  c.projection = Projection::kOrthographic;
  c.xmag = c.ymag = halfHeight;
  c.node = uint32_t(scene.nodes.size() - 1);
  scene.cameras.push_back(c);
  Node ln;
  ln.name = "light";  // present so no default light is added; emissive materials ignore it
  ln.translation = {0, 0, 20};
  scene.roots.push_back(uint32_t(scene.nodes.size()));
  scene.nodes.push_back(ln);
  Light l;
  l.intensity = 0;
  l.node = uint32_t(scene.nodes.size() - 1);
  scene.lights.push_back(l);
}

TEST(FrameRenderer, HalfRedOverOpaqueBlueGivesHalfAndHalf) {
  Scene scene;
  addOrthoCamera(scene, 1);
  addSquare(scene, {0, 0, 1}, 1.0f, 0, 10);    // opaque blue, fills the view
  const uint32_t front = addSquare(scene, {1, 0, 0}, 0.5f, 1, 10);  // 50 % red in front
  const RenderSettings s = linearSettings(8, 8);
  const fs::path out = tempPath("red_over_blue.psd");
  Result<std::vector<RenderedFrame>> r = renderFramesInProcess(scene, s, out.string());
  ASSERT_TRUE(r.ok()) << r.status().message();
  auto layers = testing_support::readPsdLayers(out, 64);
  for (size_t i = 0; i < 64; ++i) {
    EXPECT_NEAR(layers["composite"][i * 4 + 0], 0.5f, 1e-6f);
    EXPECT_NEAR(layers["composite"][i * 4 + 1], 0.0f, 1e-6f);
    EXPECT_NEAR(layers["composite"][i * 4 + 2], 0.5f, 1e-6f);
    EXPECT_NEAR(layers["Luminance"][i * 4 + 0], 0.5f, 1e-6f);     // pass 1: w1 = 0.5
    EXPECT_NEAR(layers["Transparency"][i * 4 + 2], 0.5f, 1e-6f);  // pass 2: w2 = 0.5
    EXPECT_NEAR(layers["Coverage"][i * 4 + 0], 1.0f, 0);
    EXPECT_EQ(layers["Group ID"][i * 4 + 0], float(front));
  }
}

TEST(FrameRenderer, PassLimitOneMakesTheFirstSurfaceOpaque) {
  Scene scene;
  addOrthoCamera(scene, 1);
  addSquare(scene, {0, 0, 1}, 1.0f, 0, 10);
  addSquare(scene, {1, 0, 0}, 0.5f, 1, 10);
  RenderSettings s = linearSettings(4, 4);
  s.passes = 1;
  const fs::path out = tempPath("one_pass.psd");
  ASSERT_TRUE(renderFramesInProcess(scene, s, out.string()).ok());
  auto layers = testing_support::readPsdLayers(out, 16);
  EXPECT_NEAR(layers["composite"][0], 1.0f, 1e-6f);
  EXPECT_NEAR(layers["composite"][2], 0.0f, 1e-6f);
  EXPECT_EQ(layers["Transparency"][2], 0.0f);
}

// Sum of the colour layers, the way a 32-bit Photoshop document composites them.
Vec3 layerSum(std::map<std::string, std::vector<float>>& L, size_t i) {
  Vec3 sum{0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    float v = L["Diffuse"][i * 4 + size_t(c)] * L["Lights"][i * 4 + size_t(c)];
    for (const char* n : {"Luminance", "Specular", "Ambient", "Reflection", "Reflection Bitmap", "Refraction",
                          "Transparency", "Fog"})
      v += L[n][i * 4 + size_t(c)];
    sum[c] = v;
  }
  return sum;
}

TEST(FrameRenderer, ColourLayersAddUpToTheFinalImageOnTheDemo) {
  RenderSettings s = linearSettings(64, 36);
  const fs::path out = tempPath("identity.psd");
  Result<std::vector<RenderedFrame>> r = renderFramesInProcess(makeDemoScene(), s, out.string());
  ASSERT_TRUE(r.ok()) << r.status().message();
  auto L = testing_support::readPsdLayers(out, 64 * 36);
  double worst = 0;
  for (size_t i = 0; i < 64 * 36; ++i) {
    const Vec3 sum = layerSum(L, i);
    for (int c = 0; c < 3; ++c) {
      const double fin = L["composite"][i * 4 + size_t(c)];
      const double err = std::fabs(double(sum[c]) - fin) / std::max(1e-3, std::fabs(fin));
      worst = std::max(worst, err);
      EXPECT_NEAR(L["Shade Color"][i * 4 + size_t(c)], fin, 0) << "pixel " << i;
    }
  }
  EXPECT_LT(worst, 1e-5);
}

TEST(FrameRenderer, SlabResultsDoNotDependOnTheSplitOrThreads) {
  RenderSettings s = linearSettings(40, 23);
  s.subpixels = 3;
  s.filter = parsePixelFilter("gaussian").value();
  s.shutter = 0.5f;
  s.depth = 16;
  auto renderAll = [&](uint32_t rows, unsigned threads) {
    RenderSettings t = s;
    t.threads = threads;
    Result<std::unique_ptr<FrameRenderer>> fr = FrameRenderer::create(makeDemoScene(), t);
    EXPECT_TRUE(fr.ok()) << fr.status().message();
    // Per layer and channel: the rows of every slab, top to bottom.
    std::vector<std::vector<uint8_t>> bytes((fr.value()->layers().layers().size() + 1) * 4);
    for (uint32_t y = 0; y < t.height; y += rows) {
      Result<SlabResult> r = fr.value()->renderSlab(y, std::min(t.height, y + rows));
      EXPECT_TRUE(r.ok()) << r.status().message();
      for (size_t li = 0; li <= r.value().layers.size(); ++li) {
        const EncodedLayerChannels& c = li < r.value().layers.size() ? r.value().layers[li] : r.value().composite;
        size_t k = li * 4;
        for (const EncodedRows* e : {&c.alpha, &c.red, &c.green, &c.blue}) {
          bytes[k].insert(bytes[k].end(), e->bytes.begin(), e->bytes.end());
          ++k;
        }
      }
    }
    return bytes;
  };
  const auto whole = renderAll(23, 2);
  EXPECT_EQ(renderAll(1, 2), whole);
  EXPECT_EQ(renderAll(7, 1), whole);
}

TEST(FrameRenderer, SlabsShareThePersistentPool) {
  RenderSettings s = linearSettings(24, 12);
  s.threads = 3;
  Result<std::unique_ptr<FrameRenderer>> fr = FrameRenderer::create(makeDemoScene(), s);
  ASSERT_TRUE(fr.ok()) << fr.status().message();
  ASSERT_TRUE(fr.value()->renderSlab(0, 4).ok());
  const size_t helpers = ThreadPool::shared().helperCount();
  EXPECT_GE(helpers, 2u);  // threads - 1 helpers beside the caller
  for (uint32_t y = 4; y < 12; y += 4) ASSERT_TRUE(fr.value()->renderSlab(y, y + 4).ok());
  EXPECT_EQ(ThreadPool::shared().helperCount(), helpers);  // no thread started per slab
}

TEST(FrameRenderer, BadSettingsAndUnknownCameraAreErrors) {
  RenderSettings s = linearSettings(8, 8);
  s.subpixels = 9;
  EXPECT_FALSE(FrameRenderer::create(makeDemoScene(), s).ok());
  s.subpixels = 2;
  s.camera = "nope";
  Result<std::unique_ptr<FrameRenderer>> r = FrameRenderer::create(makeDemoScene(), s);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("camera 'nope'"), std::string::npos) << r.status().message();
}

}  // namespace
}  // namespace slabfarm
