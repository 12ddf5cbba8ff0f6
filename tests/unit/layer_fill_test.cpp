// The shader host's render phase through FrameRenderer (core/render/src/layer_fill.h, frame_renderer.cpp,
// slab_layer_access.h, frame_assembly.cpp): pass ranges of custom layers, GET_LAYER/GET_PREV on
// custom and standard layers, SET_PROPERTY of the shade colour and of diffuse (and the refused
// coverage), the SlabLayers call sequence and records with and without guard rows, Read/Write
// round trips and a bad rect, determinism over threads and slab splits (and the shade
// record's fields), a second FillLayers shader's record, every entry point's error return,
// HostLayerShade refusals and cancellation. The probe plug-in is
// tests/abi/fill_test_shader.c: its "mode" parameter picks what it does, and it writes what it
// saw as text lines to the file named by "out" (the plug-in's header lists the lines).
//
// The scene (orthographic, 16 x 8 pixels, S = 2): an opaque quad, a half-transparent quad in
// front of it and a second half-transparent quad in front of both over the bottom rows only, so
// sub-pixels have 1, 2 or 3 passes and slabs of the top rows have 2 passes at most.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "test_support.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/in_process_render.h"
#include "slabfarm/mesh_primitives.h"
#include "slabfarm/psd_reader.h"
#include "slabfarm/slab_resolve.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kDir = testing_support::testShaderDir();
const std::string kProbeFile = kDir + "/fill_test_shader.so";
const std::string kLabel = "shader 'fill_test_shader' (" + kProbeFile + ")";

constexpr uint32_t kW = 16, kH = 8;
constexpr int kS = 2;
constexpr int kSubW = int(kW) * kS, kSubH = int(kH) * kS;

// A lit quad facing +Z, centred at (cx, cy, z), sx by sy.
void addQuad(Scene& scene, Vec3 diffuse, float opacity, float cx, float cy, float z, float sx, float sy) {
  Mesh m = makePlane(sx, sy);
  m.material = uint32_t(scene.materials.size());
  Material mat;
  mat.name = "quad" + std::to_string(scene.materials.size());
  mat.diffuse = diffuse;
  mat.luminance = diffuse * 0.1f;
  mat.opacity = opacity;
  mat.alphaMode = opacity < 1 ? AlphaMode::kBlend : AlphaMode::kOpaque;
  mat.twoSided = true;
  scene.materials.push_back(mat);
  scene.meshes.push_back(m);
  Node n;
  n.name = mat.name;
  n.translation = {cx, cy, z};
  n.rotation = quatFromAxisAngle({1, 0, 0}, 1.5707963f);  // +Y up -> +Z towards the camera
  n.meshes = {uint32_t(scene.meshes.size() - 1)};
  n.objectId = uint32_t(scene.nodes.size()) + 1;
  scene.roots.push_back(uint32_t(scene.nodes.size()));
  scene.nodes.push_back(n);
}

// See the file comment. The view is x in [-2, 2], y in [-1, 1]; pixel row y shows world
// y = 1 - (y + 0.5) / 4, so the front quad (world y < 0.1) starts inside row 3.
Scene probeScene(bool orthographic = true) {
  Scene scene;
  scene.ambient = {0.1f, 0.1f, 0.1f};
  scene.environment.color = {0.2f, 0.3f, 0.4f};
  addQuad(scene, {0.8f, 0.2f, 0.2f}, 1.0f, -0.5f, 0.0f, 0.0f, 2.0f, 2.4f);    // opaque, x -1.5..0.5
  addQuad(scene, {0.2f, 0.8f, 0.2f}, 0.5f, 0.0f, 0.0f, 1.0f, 2.0f, 2.4f);     // x -1..1
  addQuad(scene, {0.2f, 0.2f, 0.8f}, 0.5f, 0.625f, -0.55f, 2.0f, 1.75f, 1.3f);  // x -0.25..1.5
  if (orthographic) {
    Node cn;
    cn.name = "camera";
    cn.translation = {0, 0, 10};
    scene.roots.push_back(uint32_t(scene.nodes.size()));
    scene.nodes.push_back(cn);
    Camera c;
    c.name = "ortho";
    c.projection = Projection::kOrthographic;
    c.xmag = 2;
    c.ymag = 1;
    c.node = uint32_t(scene.nodes.size() - 1);
    scene.cameras.push_back(c);
  }
  Node ln;
  ln.name = "sun";  // directional along -Z: the quads face it fully
  ln.translation = {0, 0, 20};
  scene.roots.push_back(uint32_t(scene.nodes.size()));
  scene.nodes.push_back(ln);
  Light l;
  l.type = LightType::kDirectional;
  l.intensity = 1;
  l.node = uint32_t(scene.nodes.size() - 1);
  scene.lights.push_back(l);
  return scene;
}

// One SlabLayers call as the probe logged it.
struct SlabCall {
  int start = 0;
  uint32_t nomer = 0;
  std::array<int, 16> rects{};  // shadeRect, shadeSlabRect, shadeImageRect, shadeSlabImageRect
  float pixelWidth = 0, scale = 0, ratio = 0, offX = 0, offY = 0;
  unsigned perspective = 0;
  std::string psd, set, file;
  uint32_t pass() const { return nomer & EI_PASS_NUMBER_MASK; }
  bool last() const { return (nomer & EI_PASS_LAST) != 0; }
  int slabTop() const { return rects[5]; }
  int slabRows() const { return rects[7]; }
  int y0() const { return rects[13]; }
  int y1() const { return rects[13] + rects[15]; }
};

struct FillCall {
  int sx = 0, sy = 0, px = 0, py = 0;
  uint32_t pass = 0;
  int hit = 0;
  unsigned thread = 0;
  float depth = 0;
  Vec3 position{0, 0, 0}, view{0, 0, 0}, normal{0, 0, 0};
  uint32_t group = 0, material = 0, facet = 0;
  float time = 0;
};

SlabCall parseSlab(const std::string& line) {
  SlabCall c;
  std::vector<std::string> parts;
  std::stringstream split(line);
  for (std::string part; std::getline(split, part, '\t');) parts.push_back(part);
  EXPECT_EQ(parts.size(), 4u) << line;
  std::istringstream in(parts.empty() ? "" : parts[0]);
  std::string word;
  in >> word >> c.start >> c.nomer;
  for (int& v : c.rects) in >> v;
  in >> c.pixelWidth >> c.scale >> c.ratio >> c.offX >> c.offY >> c.perspective;
  EXPECT_FALSE(in.fail()) << line;
  if (parts.size() == 4) {
    c.psd = parts[1];
    c.set = parts[2];
    c.file = parts[3];
  }
  return c;
}

FillCall parseFill(const std::string& line) {
  FillCall f;
  std::istringstream in(line);
  std::string word;
  in >> word >> f.sx >> f.sy >> f.px >> f.py >> f.pass >> f.hit >> f.thread >> f.depth;
  for (Vec3* v : {&f.position, &f.view, &f.normal}) in >> v->x >> v->y >> v->z;
  in >> f.group >> f.material >> f.facet >> f.time;
  EXPECT_FALSE(in.fail()) << line;
  return f;
}

// One slab as the probe saw it: its SlabLayers calls and the FillLayers calls between them,
// each fill with the index of the SlabLayers call before it.
struct SlabLog {
  std::vector<SlabCall> calls;
  std::vector<std::pair<size_t, FillCall>> fills;
};

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

class LayerFillTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("slabfarm_layer_fill_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  // 16 x 8, S = 2, box, 32-bit, no standard layers, the probe in `mode` writing to `out`.
  RenderSettings settings(const std::string& mode, const std::string& out, unsigned threads = 1,
                          uint32_t slabRows = 8) const {
    RenderSettings s;
    s.width = kW;
    s.height = kH;
    s.subpixels = kS;
    s.depth = 32;
    s.threads = threads;
    s.slabRows = slabRows;
    s.layers.clear();
    s.shaderPath = {kDir};
    ShaderSpec probe;
    probe.nameOrPath = "fill_test_shader";
    probe.params = {{"mode", mode}, {"out", out}};
    s.shaders = {probe};
    return s;
  }

  static std::vector<std::string> lines(const std::string& file) {
    std::vector<std::string> out;
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);) out.push_back(line);
    return out;
  }
  static std::vector<std::string> linesStarting(const std::string& file, const char* prefix) {
    std::vector<std::string> out;
    for (const std::string& l : lines(file))
      if (startsWith(l, prefix)) out.push_back(l);
    return out;
  }

  // The log's SlabLayers and FillLayers calls, slab by slab (a slab starts at "start of pass 1").
  static std::vector<SlabLog> slabLogs(const std::string& file) {
    std::vector<SlabLog> slabs;
    for (const std::string& l : lines(file)) {
      if (startsWith(l, "slab ")) {
        SlabCall c = parseSlab(l);
        if (c.start == 1 && c.nomer == 1) slabs.emplace_back();
        if (slabs.empty()) {
          ADD_FAILURE() << "the first SlabLayers call is not the start of pass 1: " << l;
          slabs.emplace_back();
        }
        slabs.back().calls.push_back(c);
      } else if (startsWith(l, "fill ")) {
        if (slabs.empty() || slabs.back().calls.empty()) {
          ADD_FAILURE() << "FillLayers before any SlabLayers call: " << l;
          continue;
        }
        slabs.back().fills.emplace_back(slabs.back().calls.size() - 1, parseFill(l));
      }
    }
    return slabs;
  }

  // "sub" lines: the probe's read-back by sub-pixel.
  static std::map<std::pair<int, int>, std::vector<float>> subData(const std::string& file) {
    std::map<std::pair<int, int>, std::vector<float>> out;
    for (const std::string& l : linesStarting(file, "sub ")) {
      std::istringstream in(l);
      std::string word;
      int x = 0, y = 0;
      in >> word >> x >> y;
      std::vector<float> v;
      for (float f; in >> f;) v.push_back(f);
      EXPECT_TRUE(out.emplace(std::make_pair(x, y), v).second) << "sub-pixel read back twice: " << l;
    }
    return out;
  }

  fs::path dir_;
};

// Per layer and channel: the bytes of every slab, top to bottom (the composite last).
using SlabBytes = std::vector<std::vector<uint8_t>>;

void appendSlab(const SlabResult& r, SlabBytes& bytes) {
  bytes.resize((r.layers.size() + 1) * 4);
  for (size_t li = 0; li <= r.layers.size(); ++li) {
    const EncodedLayerChannels& c = li < r.layers.size() ? r.layers[li] : r.composite;
    size_t k = li * 4;
    for (const EncodedRows* e : {&c.alpha, &c.red, &c.green, &c.blue}) {
      bytes[k].insert(bytes[k].end(), e->bytes.begin(), e->bytes.end());
      ++k;
    }
  }
}

// Renders every slab of frame 0 through FrameRenderer (rows per slab from the settings); the
// renderer, and so the probe's Cleanup, is gone on return. The first error, or the bytes.
Result<SlabBytes> renderSlabs(const Scene& scene, const RenderSettings& s, const std::string& psd = "") {
  Result<std::unique_ptr<FrameRenderer>> created = FrameRenderer::create(scene, s);
  if (!created.ok()) return created.status();
  FrameRenderer& fr = *created.value();
  if (!psd.empty()) fr.setOutputPath(psd);
  SlabBytes bytes;
  for (uint32_t y = 0; y < s.height; y += fr.slabRows()) {
    Result<SlabResult> r = fr.renderSlab(y, std::min(s.height, y + fr.slabRows()));
    if (!r.ok()) return r.status();
    appendSlab(r.value(), bytes);
  }
  return bytes;
}

// The pass count of each sub-pixel from the ranges mode's read-back (layer {0,0}'s r).
std::map<std::pair<int, int>, int> passCounts(const std::map<std::pair<int, int>, std::vector<float>>& sub) {
  std::map<std::pair<int, int>, int> n;
  for (const auto& [xy, v] : sub) n[xy] = v.size() >= 2 ? int(v[1]) : -1;
  return n;
}

// ---- 1. Pass ranges -------------------------------------------------------------------------

// Each FillLayers call sets every layer to GET_PREV + {0, 1, pass, 0}; the host ignores the
// sets outside a layer's range, so a sub-pixel with n passes reads back: {0,0}: n passes
// summing to n(n+1)/2; {2,0}: passes 2..n; {1,1}: pass 1 only; {2,2}: pass 2 when n >= 2.
TEST_F(LayerFillTest, PassRangesTakeExactlyTheirPasses) {
  for (const unsigned threads : {1u, 4u}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    const std::string out = path("ranges_" + std::to_string(threads) + ".txt");
    Result<SlabBytes> r = renderSlabs(probeScene(), settings("ranges", out, threads, threads == 1 ? 8 : 3));
    ASSERT_TRUE(r.ok()) << r.status().message();
    const auto sub = subData(out);
    ASSERT_EQ(sub.size(), size_t(kSubW * kSubH));  // every own sub-pixel exactly once
    std::map<int, int> histogram;
    for (const auto& [xy, v] : sub) {
      ASSERT_EQ(v.size(), 16u);
      const float n = v[1];
      ++histogram[int(n)];
      const float tri = n * (n + 1) / 2;
      const bool two = n >= 2;
      const std::vector<float> want = {0, n,              tri,                0,   // {0,0}
                                       0, two ? n - 1 : 0, two ? tri - 1 : 0, 0,   // {2,0}
                                       0, 1,              1,                  0,   // {1,1}
                                       0, two ? 1.f : 0.f, two ? 2.f : 0.f,   0};  // {2,2}
      EXPECT_EQ(v, want) << "sub-pixel " << xy.first << "," << xy.second;
    }
    // The scene gives every pass count 1..3, and nothing more (4 is the pass limit).
    EXPECT_GT(histogram[1], 0);
    EXPECT_GT(histogram[2], 0);
    EXPECT_GT(histogram[3], 0);
    EXPECT_EQ(histogram.size(), 3u);
    if (threads != 1) continue;
    // A shader whose one layer has range {2,2} is called in pass 2 only, once per sub-pixel
    // with two passes or more; SlabLayers still sees every pass.
    const std::string only2 = path("pass2.txt");
    Result<SlabBytes> r2 = renderSlabs(probeScene(), settings("pass2", only2, 1, 8));
    ASSERT_TRUE(r2.ok()) << r2.status().message();
    const auto slabs = slabLogs(only2);
    ASSERT_EQ(slabs.size(), 1u);
    EXPECT_EQ(slabs[0].calls.size(), 6u);  // start/end of passes 1..3
    std::set<std::pair<int, int>> called;
    for (const auto& [call, f] : slabs[0].fills) {
      EXPECT_EQ(f.pass, 2u);
      EXPECT_EQ(call, 2u);  // after the start of pass 2
      EXPECT_TRUE(called.emplace(f.sx, f.sy).second);
    }
    EXPECT_EQ(called.size(), size_t(histogram[2] + histogram[3]));
    for (const auto& [xy, v] : sub)
      EXPECT_EQ(called.count(xy), v[1] >= 2 ? 1u : 0u) << xy.first << "," << xy.second;
  }
}

// ---- 2. GET_LAYER / GET_PREV ------------------------------------------------------------------

// The probe checks in every call: a custom layer's GET_PREV is GET_LAYER before a SET, and after
// two SETs GET_LAYER is the last value while GET_PREV is unchanged; a standard SHADE_COLOR layer
// grows by a * rgb of GET_PROPERTY(SHADE_COLOR) in the pass; the pass weights sum to 1.
TEST_F(LayerFillTest, GetPrevIsTheContentBeforeThePass) {
  for (const char* filter : {"box", "gaussian:2"}) {
    SCOPED_TRACE(filter);
    const std::string out = path(std::string("prev_") + filter + ".txt");
    RenderSettings s = settings("prev", out, 2, 3);
    s.filter = parsePixelFilter(filter).value();
    Result<SlabBytes> r = renderSlabs(probeScene(), s);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const auto checks = linesStarting(out, "checks ");
    ASSERT_EQ(checks.size(), 3u);  // one per slab
    std::istringstream in(checks.back());
    std::string word;
    unsigned long n = 0, bad = 0;
    in >> word >> n >> bad;
    const size_t fills = linesStarting(out, "fill ").size();
    EXPECT_GE(n, fills * 5 + size_t(kSubW * kSubH));  // five per call, one per own sub-pixel
    EXPECT_EQ(bad, 0u);
    for (const std::string& l : linesStarting(out, "mismatch ")) ADD_FAILURE() << l;
    // HostLayerShade outside FillLayers (the probe's Cleanup): refused as out of phase.
    EXPECT_EQ(linesStarting(out, "late_shade "), std::vector<std::string>{"late_shade -2"});
  }
}

// ---- 3. SET_PROPERTY ---------------------------------------------------------------------------

TEST_F(LayerFillTest, SetShadeColourMakesTheCompositeThatColour) {
  RenderSettings s = settings("setshade", path("setshade.txt"), 2, 3);
  s.layers = defaultLayers();  // the standard shader first: its Shade Color layer follows too
  s.filter = parsePixelFilter("gaussian:2").value();
  const std::string psd = path("setshade.psd");
  Result<std::vector<RenderedFrame>> r = renderFramesInProcess(probeScene(), s, psd);
  ASSERT_TRUE(r.ok()) << r.status().message();
  auto L = testing_support::readPsdLayers(psd, kW * kH);
  ASSERT_EQ(L.count("Shade Color"), 1u);
  for (size_t i = 0; i < kW * kH; ++i) {
    for (const char* layer : {"composite", "Shade Color"}) {
      EXPECT_NEAR(L[layer][i * 4 + 0], 0.25f, 1e-5f) << layer << " pixel " << i;
      EXPECT_NEAR(L[layer][i * 4 + 1], 0.5f, 1e-5f) << layer << " pixel " << i;
      EXPECT_NEAR(L[layer][i * 4 + 2], 0.75f, 1e-5f) << layer << " pixel " << i;
    }
  }
}

// Sum of the colour layers, the way a 32-bit Photoshop document composites them.
float layerSum(std::map<std::string, std::vector<float>>& L, size_t i, int c) {
  float v = L["Diffuse"][i * 4 + size_t(c)] * L["Lights"][i * 4 + size_t(c)];
  for (const char* n : {"Luminance", "Specular", "Ambient", "Reflection", "Reflection Bitmap", "Refraction",
                        "Transparency", "Fog"})
    v += L[n][i * 4 + size_t(c)];
  return v;
}

TEST_F(LayerFillTest, SetDiffuseZeroRemovesItFromTheImage) {
  RenderSettings s = settings("nodiffuse", path("nodiffuse.txt"), 2, 3);
  s.layers = defaultLayers();
  RenderSettings plain = s;
  plain.shaders.clear();
  const std::string psd = path("nodiffuse.psd"), plainPsd = path("plain.psd");
  Result<std::vector<RenderedFrame>> r = renderFramesInProcess(probeScene(), s, psd);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(renderFramesInProcess(probeScene(), plain, plainPsd).ok());
  auto L = testing_support::readPsdLayers(psd, kW * kH);
  auto P = testing_support::readPsdLayers(plainPsd, kW * kH);
  double darker = 0;  // how much diffuse * lights gave the plain render
  for (size_t i = 0; i < kW * kH; ++i) {
    for (int c = 0; c < 3; ++c) {
      const size_t k = i * 4 + size_t(c);
      EXPECT_EQ(L["Diffuse"][k], 0.0f) << "pixel " << i;
      EXPECT_NEAR(L["composite"][k], L["Shade Color"][k], 1e-5f) << "pixel " << i;
      EXPECT_NEAR(layerSum(L, i, c), L["composite"][k], 1e-5f) << "pixel " << i;
      darker = std::max(darker, double(P["composite"][k]) - double(L["composite"][k]));
    }
  }
  EXPECT_GT(darker, 0.1);  // the diffuse part was there without the shader
}

TEST_F(LayerFillTest, SetCoverageIsRefused) {
  Result<SlabBytes> r = renderSlabs(probeScene(), settings("setcoverage", path("cov.txt")));
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.status().message(),
              HasSubstr(kLabel + ": HostLayerShade: LSHADE_CMD_SET_PROPERTY: coverage is derived"));
}

// ---- 4. SlabLayers -----------------------------------------------------------------------------

// The calls of every slab: start 1, end 1, start 2, ... end P | LAST, P the most passes of the
// slab's sub-pixels; FillLayers of pass p only between start p and end p; the records' fields;
// the custom layer holds its default at pass 1 start and, written there, reads back at the end.
void expectSlabCalls(const std::vector<SlabLog>& slabs, const std::vector<std::pair<int, int>>& rows,
                     const PixelFilter& filter, const std::string& psd, bool orthographic) {
  ASSERT_EQ(slabs.size(), rows.size());
  const SlabResolver resolver = SlabResolver::create(filter, kS, int(kW), int(kH)).value();
  for (size_t k = 0; k < slabs.size(); ++k) {
    SCOPED_TRACE("slab " + std::to_string(k));
    const SlabLog& slab = slabs[k];
    const auto [y0, y1] = rows[k];
    uint32_t mostPasses = 0;
    for (const auto& [call, f] : slab.fills) mostPasses = std::max(mostPasses, f.pass);
    ASSERT_EQ(slab.calls.size(), size_t(mostPasses) * 2);
    // The sub-pixel rows the filter reads, in whole pixel rows.
    const SubpixelRowRange need = resolver.slabSubpixelRows(y0, y1);
    const int top = need.begin / kS * kS, bottom = (need.end + kS - 1) / kS * kS;
    for (size_t i = 0; i < slab.calls.size(); ++i) {
      const SlabCall& c = slab.calls[i];
      EXPECT_EQ(c.start, i % 2 == 0 ? 1 : 0) << i;
      EXPECT_EQ(c.pass(), uint32_t(i / 2 + 1)) << i;
      EXPECT_EQ(c.last(), i + 1 == slab.calls.size()) << i;  // exactly one LAST, on the last end
      const std::array<int, 16> rects = {0, 0, kSubW, kSubH,         0, top,  kSubW, bottom - top,
                                         0, 0, int(kW), int(kH),      0, y0,   int(kW), y1 - y0};
      EXPECT_EQ(c.rects, rects) << i;
      EXPECT_EQ(c.pixelWidth, filter.width());
      EXPECT_EQ(c.scale, float(kS));
      EXPECT_EQ(c.ratio, 1.0f);
      EXPECT_EQ(c.offX, 0.0f);
      EXPECT_EQ(c.offY, 0.0f);
      EXPECT_EQ(c.perspective, orthographic ? 0u : 1u);
      EXPECT_EQ(c.psd, psd);
      EXPECT_EQ(c.set, "fill_test_shader");
      EXPECT_EQ(c.file, kProbeFile);
    }
    for (const auto& [call, f] : slab.fills) {
      EXPECT_EQ(call, size_t(f.pass) * 2 - 2) << "fill of pass " << f.pass << " after call " << call;
      EXPECT_GE(f.sy, top);
      EXPECT_LT(f.sy, bottom);
    }
  }
}

TEST_F(LayerFillTest, SlabLayersCallsAndRectsPerSlab) {
  struct Case {
    const char* filter;
    uint32_t slabRows;
    std::vector<std::pair<int, int>> rows;
  };
  const std::vector<Case> cases = {{"box", 3, {{0, 3}, {3, 6}, {6, 8}}},
                                   {"box", 8, {{0, 8}}},
                                   {"gaussian:2", 3, {{0, 3}, {3, 6}, {6, 8}}}};
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.filter) + " rows " + std::to_string(c.slabRows));
    const std::string out = path("slabs.txt"), psd = path("slabs.psd");
    RenderSettings s = settings("slabs", out, 2, c.slabRows);
    s.filter = parsePixelFilter(c.filter).value();
    Result<std::vector<RenderedFrame>> r = renderFramesInProcess(probeScene(), s, psd);
    ASSERT_TRUE(r.ok()) << r.status().message();
    const auto slabs = slabLogs(out);
    expectSlabCalls(slabs, c.rows, s.filter, fs::absolute(psd).lexically_normal().string(), true);
    // The top rows lie behind two quads at most, the bottom ones behind three.
    ASSERT_FALSE(slabs.empty());
    if (std::string(c.filter) == "box") {
      EXPECT_EQ(slabs.front().calls.size(), c.slabRows == 3 ? 4u : 6u);
    }
    EXPECT_EQ(slabs.back().calls.size(), 6u);
    if (std::string(c.filter) != "box") {  // a wide filter: the middle slab has guard rows
      const SlabCall& mid = slabs[1].calls[0];
      EXPECT_LT(mid.slabTop(), mid.y0() * kS);
      EXPECT_GT(mid.slabTop() + mid.slabRows(), mid.y1() * kS);
    }
    // Per slab: the default everywhere at pass 1 start, the pattern back at the last end.
    const auto defaults = linesStarting(out, "default "), trips = linesStarting(out, "roundtrip ");
    ASSERT_EQ(defaults.size(), slabs.size());
    ASSERT_EQ(trips.size(), slabs.size());
    for (size_t k = 0; k < slabs.size(); ++k) {
      const std::string n = std::to_string(kSubW * slabs[k].calls[0].slabRows());
      EXPECT_EQ(defaults[k], "default " + n + " 0");
      EXPECT_EQ(trips[k], "roundtrip " + n + " 0");
    }
  }
}

TEST_F(LayerFillTest, SlabLayersRecordOfAPerspectiveCamera) {
  const std::string out = path("persp.txt"), psd = path("persp.psd");
  Result<SlabBytes> r = renderSlabs(probeScene(false), settings("slabs", out, 1, 8), psd);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const auto slabs = slabLogs(out);
  ASSERT_EQ(slabs.size(), 1u);
  ASSERT_FALSE(slabs[0].calls.empty());
  EXPECT_EQ(slabs[0].calls[0].perspective, 1u);
  EXPECT_EQ(slabs[0].calls[0].psd, fs::absolute(psd).lexically_normal().string());
}

TEST_F(LayerFillTest, ReadOutsideTheSlabRectFailsTheRender) {
  const std::string out = path("badread.txt");
  Result<SlabBytes> r = renderSlabs(probeScene(), settings("badread", out, 1, 3));
  ASSERT_FALSE(r.ok());
  // Slab [0, 3): sub-pixel rows 0..5; the probe reads row 6 and ignores the code.
  EXPECT_THAT(r.status().message(),
              HasSubstr(kLabel + ": HostLayersReadProc: rect 0,6 32x1 is not inside shadeSlabRect 0,0 32x6"));
  EXPECT_EQ(linesStarting(out, "rc read "), std::vector<std::string>{"rc read -1"});
}

// ---- 5. Determinism ----------------------------------------------------------------------------

TEST_F(LayerFillTest, SameResultForAnyThreadsAndSlabRows) {
  struct Run {
    std::vector<std::string> sub;  // the read-back, sorted
    std::map<std::pair<int, int>, int> passes;  // by sub-pixel, from the read-back
    SlabBytes bytes;
    std::vector<FillCall> fills;
  };
  ShadingRate shading = ShadingRate::kSubpixel;  // each record is its own sub-pixel's (checked below)
  auto run = [&](const std::string& filter, unsigned threads, uint32_t rows) {
    const std::string out = path("det.txt");
    RenderSettings s = settings("ranges", out, threads, rows);
    s.layers = defaultLayers();
    s.shading = shading;
    s.filter = parsePixelFilter(filter).value();
    if (threads > 1) s.shaders[0].params.emplace_back("sleep_us", "100");  // spread the calls
    Run result;
    Result<SlabBytes> r = renderSlabs(probeScene(), s);
    EXPECT_TRUE(r.ok()) << r.status().message();
    if (r.ok()) result.bytes = std::move(r).value();
    result.sub = linesStarting(out, "sub ");
    std::sort(result.sub.begin(), result.sub.end());
    result.passes = passCounts(subData(out));
    for (const std::string& l : linesStarting(out, "fill ")) result.fills.push_back(parseFill(l));
    return result;
  };
  for (const char* filter : {"box", "gaussian:2"}) {
    SCOPED_TRACE(filter);
    const Run one = run(filter, 1, 8);
    ASSERT_EQ(one.sub.size(), size_t(kSubW * kSubH));
    for (const auto& [threads, rows] : std::vector<std::pair<unsigned, uint32_t>>{{4, 8}, {4, 2}, {1, 2}}) {
      SCOPED_TRACE("threads " + std::to_string(threads) + " rows " + std::to_string(rows));
      const Run other = run(filter, threads, rows);
      EXPECT_EQ(other.sub, one.sub);
      EXPECT_TRUE(other.bytes == one.bytes) << "the slab results differ";
      if (threads > 1) {
        std::set<unsigned> seen;
        for (const FillCall& f : other.fills) seen.insert(f.thread);
        EXPECT_GE(seen.size(), 2u) << "FillLayers ran on one thread only";
      }
    }
    if (std::string(filter) != "box") continue;
    // Box filter, one slab: no guard rows, so FillLayers ran exactly once per sub-pixel and pass
    // 1..n, n the sub-pixel's pass count, with the right pixel.
    size_t expected = 0;
    for (const auto& [xy, count] : one.passes) expected += size_t(count);
    EXPECT_EQ(one.fills.size(), expected);
    std::set<std::tuple<int, int, uint32_t>> calls;
    std::map<std::pair<int, int>, std::map<uint32_t, float>> hitDepths;  // by sub-pixel, by pass
    for (const FillCall& f : one.fills) {
      EXPECT_TRUE(calls.emplace(f.sx, f.sy, f.pass).second) << "twice: " << f.sx << "," << f.sy << " pass " << f.pass;
      EXPECT_EQ(f.px, f.sx / kS);
      EXPECT_EQ(f.py, f.sy / kS);
      const auto it = one.passes.find({f.sx, f.sy});
      ASSERT_NE(it, one.passes.end());
      EXPECT_GE(f.pass, 1u);
      EXPECT_LE(int(f.pass), it->second);
      // The record: orthographic along -Z from z = 10, quads facing +Z at z = material index.
      EXPECT_EQ(f.time, 0.0f);
      if (f.hit) {
        const float wx0 = -2.0f + 4.0f * float(f.sx) / float(kSubW), wy1 = 1.0f - 2.0f * float(f.sy) / float(kSubH);
        EXPECT_GE(f.position.x, wx0 - 1e-5f);
        EXPECT_LE(f.position.x, wx0 + 4.0f / kSubW + 1e-5f);
        EXPECT_LE(f.position.y, wy1 + 1e-5f);
        EXPECT_GE(f.position.y, wy1 - 2.0f / kSubH - 1e-5f);
        EXPECT_NEAR(f.position.z, float(f.material), 1e-5f);
        EXPECT_NEAR(f.depth, 10.0f - float(f.material), 1e-4f);
        EXPECT_NEAR(f.view.x, 0.0f, 1e-6f);
        EXPECT_NEAR(f.view.y, 0.0f, 1e-6f);
        EXPECT_NEAR(f.view.z, 1.0f, 1e-6f);
        EXPECT_NEAR(f.normal.z, 1.0f, 1e-6f);
        EXPECT_LE(f.material, 2u);
        EXPECT_EQ(f.group, f.material + 1);  // node index + 1
        EXPECT_LE(f.facet, 1u);              // a quad: two triangles
        hitDepths[{f.sx, f.sy}][f.pass] = f.depth;
      }
      if (f.pass == 1 && it->second == 1) {
        // One pass: the opaque quad (x -1.5..0.5) or the background, which x tells apart.
        const float wx = -2.0f + 4.0f * (float(f.sx) + 0.5f) / float(kSubW);
        if (wx < -1.6f || wx > 1.6f) {
          EXPECT_EQ(f.hit, 0) << f.sx;
        } else if (wx > -1.4f && wx < -1.1f) {
          EXPECT_EQ(f.hit, 1) << f.sx;
        }
      }
    }
    // Passes go front to back: each surface farther than the one before.
    for (const auto& [xy, depths] : hitDepths) {
      float before = 0;
      for (const auto& [pass, depth] : depths) {
        EXPECT_GT(depth, before) << xy.first << "," << xy.second << " pass " << pass;
        before = depth;
      }
    }
  }
  // Shading once per facet per pixel (the default): FillLayers is still called once per
  // sub-pixel and pass, and the bytes still do not depend on threads or slab rows.
  shading = ShadingRate::kFacet;
  const Run facet = run("box", 1, 8);
  size_t expected = 0;
  for (const auto& [xy, count] : facet.passes) expected += size_t(count);
  EXPECT_EQ(facet.fills.size(), expected);
  EXPECT_EQ(facet.sub.size(), size_t(kSubW * kSubH));
  for (const auto& [threads, rows] : std::vector<std::pair<unsigned, uint32_t>>{{4, 8}, {4, 2}}) {
    SCOPED_TRACE("facet, threads " + std::to_string(threads) + " rows " + std::to_string(rows));
    const Run other = run("box", threads, rows);
    EXPECT_EQ(other.sub, facet.sub);
    EXPECT_TRUE(other.bytes == facet.bytes) << "the slab results differ";
  }
}

// The "fill" lines of a log without the thread numbers, sorted: what FillLayers was told.
std::vector<std::string> fillRecords(const std::vector<std::string>& lines) {
  std::vector<std::string> out;
  for (const std::string& l : lines) {
    if (!startsWith(l, "fill ")) continue;
    std::istringstream in(l);
    std::string word, joined;
    for (int k = 0; in >> word; ++k)
      if (k != 7) joined += word + " ";
    out.push_back(joined);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A shader that writes into its record (which it must not do) cannot change what the next
// shader on the same sub-pixel sees: the host fills the record again for every shader.
TEST_F(LayerFillTest, ASecondFillShaderSeesTheTrueRecord) {
  const std::string alone = path("alone.txt"), after = path("after.txt");
  Result<SlabBytes> plain = renderSlabs(probeScene(), settings("ranges", alone, 2, 3));
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  RenderSettings s = settings("scribble", path("scribble.txt"), 2, 3);
  s.shaders.push_back(settings("ranges", after).shaders[0]);
  Result<SlabBytes> r = renderSlabs(probeScene(), s);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const auto seen = fillRecords(lines(after)), truth = fillRecords(lines(alone));
  ASSERT_EQ(seen.size(), truth.size());
  size_t differ = 0;
  for (size_t i = 0; i < seen.size(); ++i) {
    if (seen[i] == truth[i]) continue;
    if (differ++ == 0) ADD_FAILURE() << "FillLayers after the scribbler saw '" << seen[i] << "', alone '" << truth[i] << "'";
  }
  EXPECT_EQ(differ, 0u) << "of " << seen.size() << " calls";
  EXPECT_TRUE(subData(after) == subData(alone)) << "the second shader's layers differ";
}

// ---- 6. Error returns --------------------------------------------------------------------------

TEST_F(LayerFillTest, EveryEntryPointsErrorFailsTheRender) {
  struct Case {
    const char* mode;
    std::string message;
    bool psdWritten;
    std::vector<std::string> codes;  // the probe's "rc" lines: what the host returned it
  };
  const std::vector<Case> cases = {
      {"fail_fill", kLabel + ": EIShaderFillLayers returned 5", false, {}},
      {"fail_slab", kLabel + ": EIShaderSlabLayers returned 6", false, {}},
      {"fail_proc", kLabel + ": EIShaderProcLayers returned 7", false, {}},
      {"fail_cleanup", kLabel + ": EIShaderCleanup returned 8", true, {}},  // after the frame
      {"badcmd", kLabel + ": HostLayerShade: unknown command 9", false, {"rc cmd -1"}},
      {"badid", kLabel + ": HostLayerShade: LSHADE_CMD_GET_LAYER: no layer has id 999", false, {"rc id -1"}},
      {"noprocdata", kLabel + ": HostLayerShade: LSHADE_CMD_GET_LAYER: layer 'Probe process' (id 1) has no sub-pixel data",
       false, {"rc proc -1"}},
      {"nullcolor", kLabel + ": HostLayerShade: LSHADE_CMD_GET_PROPERTY: color is NULL", false, {"rc null -1"}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.mode);
    const std::string out = path(std::string(c.mode) + ".txt"), psd = path(std::string(c.mode) + ".psd");
    Result<std::vector<RenderedFrame>> r = renderFramesInProcess(probeScene(), settings(c.mode, out, 2, 3), psd);
    ASSERT_FALSE(r.ok());
    EXPECT_THAT(r.status().message(), HasSubstr(c.message));
    EXPECT_EQ(fs::exists(psd), c.psdWritten);
    if (std::string(c.mode) == "fail_proc") {
      EXPECT_EQ(linesStarting(out, "proc ").size(), 1u);
      EXPECT_EQ(slabLogs(out).size(), 3u);  // after every slab of the frame
    }
    EXPECT_EQ(linesStarting(out, "rc "), c.codes);  // the probes ignore them: the host fails anyway
  }
  // Nothing but the PSD of the one frame that was written (no temporary files left).
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_)) files += e.path().extension() != ".txt";
  EXPECT_EQ(files, 1u);
}

// ---- 7. Cancellation ---------------------------------------------------------------------------

TEST_F(LayerFillTest, CancelAfterTheFirstSlabWritesNoPsd) {
  const std::string out = path("cancel.txt"), psd = path("cancel.psd");
  bool stop = false;
  uint32_t polls = 0;
  Result<std::vector<RenderedFrame>> r = renderFramesInProcess(
      probeScene(), settings("slabs", out, 2, 3), psd, [&](int32_t, uint32_t done, uint32_t) { stop = done >= 1; },
      {}, [&] {
        ++polls;
        return stop;
      });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled) << r.status().message();
  EXPECT_FALSE(fs::exists(psd));
  EXPECT_EQ(polls, 2u);  // before slab 1, then before slab 2
  EXPECT_EQ(slabLogs(out).size(), 1u);
  const auto all = lines(out);
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all.back(), "cleanup");  // the shader was still cleaned up
}

}  // namespace
}  // namespace slabfarm
