// Proc layer render (core/shaderhost/src/proc_layer_render.h): the EIShaderProcLayers record, the lines a
// shader writes resolved into pixels (box exactly, other filters as SlabResolver over the same
// data), the status string reaching progress, bad lines, a failing shader, cancellation, alpha,
// unwritten and rewritten lines, the callback outside a call, and the refusals. The plug-in is
// tests/abi/proc_test_shader.c (its "mode" parameter picks the behaviour; it logs to "log").
#include "proc_layer_render.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "test_support.h"
#include "slabfarm/layer_registry.h"
#include "slabfarm/slab_resolve.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;

ProcGeometry geometry(uint32_t width, uint32_t height, int subpixels,
                      PixelFilter filter = PixelFilter()) {
  ProcGeometry g;
  g.width = width;
  g.height = height;
  g.subpixels = subpixels;
  g.filter = filter;
  return g;
}

// The plug-in's gradient at global sub-pixel (x, y), as the bytes it writes.
struct Bytes {
  int r, g, b;
};
Bytes gradient(int x, int y, int b = 7) { return {x % 256, y % 256, b}; }

class ProcLayerRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("slabfarm_proc_layer_render_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    log_ = (dir_ / "log.txt").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // proc_test_shader with `mode` (empty: none), InitLayers run; its one layer is layer_.
  std::unique_ptr<LayerShader> load(const std::string& mode, const std::string& name =
                                                                 "proc_test_shader") {
    ShaderSpec spec;
    spec.nameOrPath = name;
    spec.params = {{"log", log_}};
    if (!mode.empty()) spec.params.emplace_back("mode", mode);
    auto shader = LayerShader::load(spec, testing_support::testShaderPath());
    EXPECT_TRUE(shader.ok()) << shader.status().message();
    if (!shader.ok()) return nullptr;
    const Status st = shader.value()->initLayers(registry_);
    EXPECT_TRUE(st.isOk()) << st.message();
    EXPECT_EQ(shader.value()->layerIds().size(), 1u);
    layer_ = shader.value()->layerIds().empty() ? 0 : shader.value()->layerIds()[0];
    return std::move(shader).value();
  }

  std::vector<std::string> logLines() const {
    std::vector<std::string> lines;
    std::ifstream in(log_);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
  // The log's line starting with `prefix` (the plug-in writes each kind once), or "".
  std::string logLine(const std::string& prefix) const {
    for (const std::string& l : logLines())
      if (l.rfind(prefix, 0) == 0) return l;
    return "";
  }

  LayerRegistry registry_;
  uint32_t layer_ = 0;
  fs::path dir_;
  std::string log_;
};

// Pixel (x, y)'s channel c of a W-wide RGBA float image.
float at(const std::vector<float>& px, uint32_t width, uint32_t x, uint32_t y, int c) {
  return px[(size_t(y) * width + x) * 4 + size_t(c)];
}

TEST_F(ProcLayerRenderTest, GradientAtOneSubpixelIsTheBytesOver255) {
  auto shader = load("gradient");
  ASSERT_TRUE(shader);
  const auto g = geometry(5, 4, 1);
  auto px = renderProcLayer(*shader, layer_, g, {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  ASSERT_EQ(px.value().size(), 5u * 4u * 4u);
  for (uint32_t y = 0; y < 4; ++y) {
    for (uint32_t x = 0; x < 5; ++x) {
      EXPECT_EQ(at(px.value(), 5, x, y, 0), float(x) / 255.0f);
      EXPECT_EQ(at(px.value(), 5, x, y, 1), float(y) / 255.0f);
      EXPECT_EQ(at(px.value(), 5, x, y, 2), 7.0f / 255.0f);
      EXPECT_EQ(at(px.value(), 5, x, y, 3), 1.0f);  // opaque: no transparency
    }
  }
  // The record: the whole frame is the one slab; box width 1, S 1, ratio 1, offsets 0,
  // perspective, the layer, no transparency, an empty status string, the callback.
  EXPECT_EQ(logLine("record"),
            "record 0 0 5 4 0 0 5 4 0 0 5 4 0 0 5 4 1 1 1 0 0 1 " + std::to_string(layer_) +
                " 0 0 1");
  EXPECT_EQ(logLine("end"), "end 4 0");
}

TEST_F(ProcLayerRenderTest, BoxAtTwoSubpixelsIsTheMeanOfTheSubpixels) {
  auto shader = load("gradient");
  ASSERT_TRUE(shader);
  const uint32_t w = 130, h = 3;  // 260 sub-pixels wide: r wraps at 256 inside pixel 128
  auto px = renderProcLayer(*shader, layer_, geometry(w, h, 2), {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  for (uint32_t y = 0; y < h; ++y) {
    for (uint32_t x = 0; x < w; ++x) {
      double r = 0, gr = 0;
      for (int j = 0; j < 2; ++j) {
        for (int i = 0; i < 2; ++i) {
          const Bytes b = gradient(int(x) * 2 + i, int(y) * 2 + j);
          r += b.r / 255.0 / 4;
          gr += b.g / 255.0 / 4;
        }
      }
      EXPECT_NEAR(at(px.value(), w, x, y, 0), r, 1e-6) << x << "," << y;
      EXPECT_NEAR(at(px.value(), w, x, y, 1), gr, 1e-6) << x << "," << y;
      EXPECT_NEAR(at(px.value(), w, x, y, 2), 7.0 / 255.0, 1e-6);
      EXPECT_NEAR(at(px.value(), w, x, y, 3), 1.0, 1e-6);
    }
  }
  EXPECT_NEAR(at(px.value(), w, 128, 0, 0), (0.0 + 1.0) / 2 / 255.0, 1e-6);  // the wrap
}

// Other filters: bit for bit what SlabResolver gives over the whole frame's sub-pixels as
// floats, although the render resolves in bands (37 rows: several, the last one short).
TEST_F(ProcLayerRenderTest, FiltersMatchSlabResolverOverTheSameData) {
  for (PixelFilterKind kind : {PixelFilterKind::kGaussian, PixelFilterKind::kMitchell}) {
    SCOPED_TRACE(pixelFilterKindName(kind));
    auto shader = load("");
    ASSERT_TRUE(shader);
    const int w = 20, h = 37, s = 3;
    const PixelFilter filter = PixelFilter::withDefaultWidth(kind);
    auto px = renderProcLayer(*shader, layer_, geometry(w, h, s, filter), {});
    ASSERT_TRUE(px.ok()) << px.status().message();

    std::vector<float> sub(size_t(w) * s * h * s * 4);
    for (int y = 0; y < h * s; ++y) {
      for (int x = 0; x < w * s; ++x) {
        const Bytes b = gradient(x, y);
        float* p = &sub[(size_t(y) * w * s + x) * 4];
        p[0] = float(b.r) / 255.0f;
        p[1] = float(b.g) / 255.0f;
        p[2] = float(b.b) / 255.0f;
        p[3] = 1.0f;
      }
    }
    auto resolver = SlabResolver::create(filter, s, w, h);
    ASSERT_TRUE(resolver.ok());
    std::vector<float> expected(size_t(w) * h * 4);
    ASSERT_TRUE(resolver.value().resolve({sub.data(), 4, 0, h * s}, 0, h, expected.data()).isOk());
    // The host filters premultiplied colour and divides by the filtered alpha afterwards.
    for (size_t i = 0; i < expected.size(); i += 4)
      for (size_t c = 0; c < 3; ++c) expected[i + c] = expected[i + 3] > 0 ? expected[i + c] / expected[i + 3] : 0.0f;
    ASSERT_EQ(px.value().size(), expected.size());
    for (size_t i = 0; i < expected.size(); ++i)
      ASSERT_EQ(px.value()[i], expected[i]) << "float " << i;
    const std::string width = kind == PixelFilterKind::kGaussian ? "3" : "4";
    EXPECT_NE(logLine("record").find(" " + width + " 3 1 0 0 1 "), std::string::npos)
        << logLine("record");  // shadePixelWidth = the filter's width, scale = S
    shader.reset();
    fs::remove(log_);
  }
}

TEST_F(ProcLayerRenderTest, StatusStringAndLineCountsReachProgress) {
  auto shader = load("gradient");
  ASSERT_TRUE(shader);
  std::vector<std::string> statuses;
  std::vector<uint32_t> lines, totals;
  ProcControl control;
  control.progress = [&](const std::string& status, uint32_t n, uint32_t total) {
    statuses.push_back(status);
    lines.push_back(n);
    totals.push_back(total);
  };
  ASSERT_TRUE(renderProcLayer(*shader, layer_, geometry(3, 2, 2), control).ok());
  EXPECT_EQ(statuses, std::vector<std::string>(4, "gl\xC3\xBChen"));
  EXPECT_EQ(lines, (std::vector<uint32_t>{1, 2, 3, 4}));
  EXPECT_EQ(totals, std::vector<uint32_t>(4, 4));
}

TEST_F(ProcLayerRenderTest, ProgressCountsDistinctLinesAndAShaderWithoutStatusIsEmpty) {
  auto shader = load("twice");
  ASSERT_TRUE(shader);
  std::vector<std::string> statuses;
  std::vector<uint32_t> lines;
  ProcControl control;
  control.progress = [&](const std::string& status, uint32_t n, uint32_t) {
    statuses.push_back(status);
    lines.push_back(n);
  };
  ASSERT_TRUE(renderProcLayer(*shader, layer_, geometry(3, 2, 1), control).ok());
  EXPECT_EQ(statuses, std::vector<std::string>(4, ""));
  EXPECT_EQ(lines, (std::vector<uint32_t>{1, 1, 2, 2}));  // each line written twice
}

TEST_F(ProcLayerRenderTest, ALineWrittenTwiceKeepsTheLaterOne) {
  auto shader = load("twice");
  ASSERT_TRUE(shader);
  auto px = renderProcLayer(*shader, layer_, geometry(4, 3, 1), {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  for (uint32_t y = 0; y < 3; ++y)
    for (uint32_t x = 0; x < 4; ++x) EXPECT_EQ(at(px.value(), 4, x, y, 2), 9.0f / 255.0f);
}

TEST_F(ProcLayerRenderTest, LinesNeverWrittenAreTransparentBlack) {
  auto shader = load("half");
  ASSERT_TRUE(shader);
  auto px = renderProcLayer(*shader, layer_, geometry(3, 4, 1), {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  for (uint32_t y = 0; y < 4; ++y) {
    for (uint32_t x = 0; x < 3; ++x) {
      const bool written = y < 2;
      EXPECT_EQ(at(px.value(), 3, x, y, 0), written ? float(x) / 255.0f : 0.0f);
      EXPECT_EQ(at(px.value(), 3, x, y, 1), written ? float(y) / 255.0f : 0.0f);
      EXPECT_EQ(at(px.value(), 3, x, y, 2), written ? 7.0f / 255.0f : 0.0f);
      EXPECT_EQ(at(px.value(), 3, x, y, 3), written ? 1.0f : 0.0f);
    }
  }
  // At S = 2 a pixel row can be half written (6 lines, the top 3): alpha 1/2 there.
  shader.reset();
  shader = load("half");
  ASSERT_TRUE(shader);
  px = renderProcLayer(*shader, layer_, geometry(1, 3, 2), {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  EXPECT_NEAR(at(px.value(), 1, 0, 0, 3), 1.0, 1e-6);
  EXPECT_NEAR(at(px.value(), 1, 0, 1, 3), 0.5, 1e-6);
  // Colour is straight alpha: g of line 2 keeps its value where half the pixel is unwritten.
  EXPECT_NEAR(at(px.value(), 1, 0, 1, 1), 2.0 / 255.0, 1e-6);
  EXPECT_EQ(at(px.value(), 1, 0, 2, 3), 0.0f);
}

TEST_F(ProcLayerRenderTest, AlphaCountsOnlyWithTransparency) {
  auto shader = load("alpha");
  ASSERT_TRUE(shader);
  ProcGeometry g = geometry(3, 2, 1);
  g.transparency = true;
  auto px = renderProcLayer(*shader, layer_, g, {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  for (uint32_t y = 0; y < 2; ++y) {
    for (uint32_t x = 0; x < 3; ++x) {
      EXPECT_EQ(at(px.value(), 3, x, y, 3), 128.0f / 255.0f);  // theAlpha[i].a
      EXPECT_EQ(at(px.value(), 3, x, y, 0), float(x) / 255.0f);  // colour as written
    }
  }
  EXPECT_NE(logLine("record").find(" 1 0 1"), std::string::npos) << logLine("record");

  shader.reset();
  shader = load("alpha");
  ASSERT_TRUE(shader);
  g.transparency = false;  // theAlpha is ignored
  px = renderProcLayer(*shader, layer_, g, {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  for (size_t i = 3; i < px.value().size(); i += 4) EXPECT_EQ(px.value()[i], 1.0f);

  shader.reset();
  shader = load("gradient");  // theAlpha NULL with transparency: opaque
  ASSERT_TRUE(shader);
  g.transparency = true;
  px = renderProcLayer(*shader, layer_, g, {});
  ASSERT_TRUE(px.ok()) << px.status().message();
  for (size_t i = 3; i < px.value().size(); i += 4) EXPECT_EQ(px.value()[i], 1.0f);
}

TEST_F(ProcLayerRenderTest, RecordCarriesTheGeometry) {
  auto shader = load("");
  ASSERT_TRUE(shader);
  ProcGeometry g = geometry(2, 3, 3, PixelFilter::withDefaultWidth(PixelFilterKind::kMitchell));
  g.perspective = false;
  g.transparency = true;
  ASSERT_TRUE(renderProcLayer(*shader, layer_, g, {}).ok());
  EXPECT_EQ(logLine("record"),
            "record 0 0 6 9 0 0 6 9 0 0 2 3 0 0 2 3 4 3 1 0 0 0 " + std::to_string(layer_) +
                " 1 0 1");
}

TEST_F(ProcLayerRenderTest, ABadLineFailsTheRenderEvenThoughTheShaderReturns0) {
  auto shader = load("badline");
  ASSERT_TRUE(shader);
  auto px = renderProcLayer(*shader, layer_, geometry(5, 4, 2), {});
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().code(), StatusCode::kInvalidArgument);
  // The first bad line (8 = H·S), not the second (-1).
  EXPECT_EQ(px.status().message(),
            shader->label() + ": HostLayersWriteSlabLineProc: line 8 outside the slab's rows 0..7");
  EXPECT_EQ(logLine("end"), "end 1 0");  // both refused, line 0 accepted, the shader said 0
}

TEST_F(ProcLayerRenderTest, ANullColourFailsTheRender) {
  auto shader = load("nullcolor");
  ASSERT_TRUE(shader);
  auto px = renderProcLayer(*shader, layer_, geometry(2, 2, 1), {});
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().message(),
            shader->label() + ": HostLayersWriteSlabLineProc: line 0: theColor is NULL");
  EXPECT_EQ(logLine("end"), "end 0 0");
}

TEST_F(ProcLayerRenderTest, ANonZeroReturnNamesTheCallAndTheCode) {
  auto shader = load("fail");
  ASSERT_TRUE(shader);
  auto px = renderProcLayer(*shader, layer_, geometry(2, 2, 1), {});
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().message(), shader->label() + ": EIShaderProcLayers returned 42");
}

TEST_F(ProcLayerRenderTest, CancellationStopsTheShaderAndFailsTheRender) {
  auto shader = load("");
  ASSERT_TRUE(shader);
  int polls = 0, progress = 0;
  ProcControl control;
  control.cancelled = [&] { return polls++ >= 3; };  // the 4th line is cancelled
  control.progress = [&](const std::string&, uint32_t, uint32_t) { ++progress; };
  auto px = renderProcLayer(*shader, layer_, geometry(4, 8, 2), control);
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(px.status().message(), shader->label() + ": EIShaderProcLayers: cancelled");
  EXPECT_EQ(logLine("end"), "end 3 -3");  // stopped after 3 of 16 lines, returned the code
  EXPECT_EQ(polls, 4);
  EXPECT_EQ(progress, 3);
}

TEST_F(ProcLayerRenderTest, AShaderIgnoringCancellationStillFailsAsCancelled) {
  auto shader = load("ignorecancel");
  ASSERT_TRUE(shader);
  int polls = 0;
  ProcControl control;
  control.cancelled = [&] { return polls++ >= 3; };
  auto px = renderProcLayer(*shader, layer_, geometry(4, 8, 2), control);
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(px.status().message(), shader->label() + ": EIShaderProcLayers: cancelled");
  EXPECT_EQ(logLine("end"), "end 3 0");  // wrote all 16, 13 refused, returned 0
  EXPECT_EQ(polls, 4);                   // once cancelled, stays cancelled without asking
}

TEST_F(ProcLayerRenderTest, TheCallbackOutsideACallReturnsBadState) {
  auto shader = load("gradient");
  ASSERT_TRUE(shader);
  ASSERT_TRUE(renderProcLayer(*shader, layer_, geometry(2, 2, 1), {}).ok());
  ASSERT_TRUE(shader->cleanup().isOk());  // the plug-in calls the kept pointer from Cleanup
  EXPECT_EQ(logLine("late"), "late " + std::to_string(EI_ERR_BAD_STATE));
}

TEST_F(ProcLayerRenderTest, RefusesWithoutTheFeatureTheLayerOrAGoodGeometry) {
  {
    ShaderSpec spec{"test_shader_ok", {{"log", log_}}};
    auto plain = LayerShader::load(spec, testing_support::testShaderPath());  // no shaderProcLayersFlag
    ASSERT_TRUE(plain.ok()) << plain.status().message();
    ASSERT_TRUE(plain.value()->initLayers(registry_).isOk());
    const uint32_t id = plain.value()->layerIds().at(0);
    auto px = renderProcLayer(*plain.value(), id, geometry(2, 2, 1), {});
    ASSERT_FALSE(px.ok());
    EXPECT_EQ(px.status().message(),
              plain.value()->label() + ": layer " + std::to_string(id) +
                  ": no Proc render: the shader does not set shaderProcLayersFlag");
  }
  fs::remove(log_);
  auto shader = load("gradient");
  ASSERT_TRUE(shader);
  const std::string where = shader->label() + ": layer ";
  auto px = renderProcLayer(*shader, 999, geometry(2, 2, 1), {});
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().message(), where + "999: not a layer this shader created");
  px = renderProcLayer(*shader, layer_, geometry(0, 4, 1), {});
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().message(),
            where + std::to_string(layer_) + ": resolve: frame size 0x4 out of range 1..300000");
  px = renderProcLayer(*shader, layer_, geometry(2, 2, 9), {});
  ASSERT_FALSE(px.ok());
  EXPECT_EQ(px.status().message(),
            where + std::to_string(layer_) + ": resolve: subpixels 9 out of range 1..8");
  EXPECT_EQ(logLine("record"), "");  // the shader was never called
}

}  // namespace
}  // namespace slabfarm
