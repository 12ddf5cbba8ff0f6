// RenderSettings: the default layer lists, validateRenderSettings' ranges (both edges of every
// range, each message naming the setting and its value), the text form of each setting, and
// frameOutputPath's '#' runs, padding and the "_####" it adds for several frames.
#include "slabfarm/render_settings.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace slabfarm {
namespace {

RenderSettings valid() {
  RenderSettings s;
  s.layers = defaultLayers();
  return s;
}

std::string validationError(const std::function<void(RenderSettings&)>& change) {
  RenderSettings s = valid();
  change(s);
  Status st = validateRenderSettings(s);
  EXPECT_FALSE(st.isOk());
  return st.message();
}

bool accepted(const std::function<void(RenderSettings&)>& change) {
  RenderSettings s = valid();
  change(s);
  Status st = validateRenderSettings(s);
  EXPECT_TRUE(st.isOk()) << st.message();
  return st.isOk();
}

TEST(RenderSettings, DefaultsAreValidAndDocumented) {
  const RenderSettings s;
  EXPECT_TRUE(validateRenderSettings(s).isOk());
  EXPECT_TRUE(validateRenderSettings(valid()).isOk());
  // docs/render-settings.md lists these defaults.
  EXPECT_EQ(renderSettingText(s, "size"), "640x360");
  EXPECT_EQ(renderSettingText(s, "subpixels"), "4");
  EXPECT_EQ(renderSettingText(s, "filter"), "box:1");
  EXPECT_EQ(renderSettingText(s, "slab_rows"), "0");
  EXPECT_EQ(renderSettingText(s, "frames"), "0");
  EXPECT_EQ(renderSettingText(s, "fps"), "24");
  EXPECT_EQ(renderSettingText(s, "shutter"), "0");
  EXPECT_EQ(renderSettingText(s, "passes"), "4");
  EXPECT_EQ(renderSettingText(s, "ray_depth"), "4");
  EXPECT_EQ(renderSettingText(s, "shading"), "facet");
  EXPECT_EQ(renderSettingText(s, "depth"), "8");
  EXPECT_EQ(renderSettingText(s, "format"), "auto");
  EXPECT_EQ(renderSettingText(s, "transfer"), "srgb");
  EXPECT_EQ(renderSettingText(s, "threads"), "0");
  EXPECT_EQ(renderSettingText(s, "slab_timeout"), "600");
  EXPECT_EQ(renderSettingText(s, "seed"), "0");
  EXPECT_EQ(renderSettingText(s, "camera"), "");
}

TEST(RenderSettings, DefaultLayersAreTheColourContentsPlusCoverage) {
  const std::vector<LayerContent> expected = {
      LayerContent::kDiffuse,     LayerContent::kLights,       LayerContent::kLuminance,
      LayerContent::kSpecular,    LayerContent::kAmbient,      LayerContent::kReflection,
      LayerContent::kReflBm,      LayerContent::kRefraction,   LayerContent::kTransparency,
      LayerContent::kFog,         LayerContent::kShadeColor,   LayerContent::kCoverage};
  EXPECT_EQ(defaultLayers(), expected);
  for (LayerContent c : defaultLayers()) {
    EXPECT_TRUE(!isDataContent(c) || c == LayerContent::kCoverage) << layerContentName(c);
  }
}

TEST(RenderSettings, AllStandardLayersAreEveryContentButCustomInSpecOrder) {
  const std::vector<LayerContent> all = allStandardLayers();
  ASSERT_EQ(all.size(), size_t(kLayerContentCount - 1));
  for (size_t i = 0; i < all.size(); ++i) EXPECT_EQ(int(all[i]), int(i) + 1);
  EXPECT_EQ(all.front(), LayerContent::kDiffuse);
  EXPECT_EQ(all.back(), LayerContent::kMotionBlur);
}

TEST(RenderSettings, ValidationNamesTheSettingAndItsValue) {
  EXPECT_EQ(validationError([](RenderSettings& s) { s.width = 0; }),
            "size 0x360: width must be 1..300000");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.height = 300001; }),
            "size 640x300001: height must be 1..300000");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.subpixels = 9; }),
            "subpixels 9: must be 1..8");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.subpixels = 0; }),
            "subpixels 0: must be 1..8");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.slabRows = 300001; }),
            "slab_rows 300001: must be 0..300000");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.frameFirst = 5, s.frameLast = 3; }),
            "frames 5-3: the first frame is after the last");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.frameFirst = -1, s.frameLast = 2; }),
            "frames -1-2: frame numbers must be 0 or more");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.fps = 0; }),
            "fps 0: must be more than 0 and at most 1000");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.fps = 1000.5f; }),
            "fps 1000.5: must be more than 0 and at most 1000");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.fps = NAN; }),
            "fps nan: must be more than 0 and at most 1000");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.shutter = 1.5f; }),
            "shutter 1.5: must be 0..1");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.shutter = -0.25f; }),
            "shutter -0.25: must be 0..1");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.passes = 0; }), "passes 0: must be 1..64");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.passes = 65; }),
            "passes 65: must be 1..64");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.rayDepth = 33; }),
            "ray_depth 33: must be 0..32");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.depth = 12; }),
            "depth 12: must be 8, 16 or 32");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.format = OutputFormat(7); }),
            "format unknown: must be psd, psb, auto or exr");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.transfer = LayerTransfer(5); }),
            "transfer unknown: must be srgb or linear");
  EXPECT_EQ(validationError([](RenderSettings& s) {
              s.layers = {LayerContent::kDiffuse, LayerContent::kDiffuse};
            }),
            "layers diffuse,diffuse: 'diffuse' is listed twice");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.layers = {LayerContent::kCustom}; }),
            "layers custom: 'custom' is not a standard content");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.layers = {LayerContent(99)}; }),
            "layers unknown: 'unknown' is not a standard content");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.threads = 1025; }),
            "threads 1025: must be 0..1024");
}

TEST(RenderSettings, RangeEdgesAreAccepted) {
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.width = 1, s.height = 1; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) {
    s.width = 300000, s.height = 300000, s.format = OutputFormat::kPsb;
  }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.subpixels = 1; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.subpixels = 8; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.slabRows = 300000; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.frameFirst = 3, s.frameLast = 3; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.frameFirst = 0, s.frameLast = INT32_MAX; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.fps = 1000; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.fps = 0.001f; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.shutter = 1; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.passes = 1; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.passes = 64; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.rayDepth = 0; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.rayDepth = 32; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.depth = 16; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.depth = 32; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.threads = 1024; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.seed = UINT64_MAX; }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.layers.clear(); }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.layers = allStandardLayers(); }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.camera = "Kamera ü"; }));
}

TEST(RenderSettings, PsdFormatLimitsTheSideAcrossSettings) {
  EXPECT_EQ(validationError([](RenderSettings& s) {
              s.width = 30001, s.height = 10, s.format = OutputFormat::kPsd;
            }),
            "format psd: 30001 x 10 exceeds the PSD limit of 30000 px; write PSB instead");
  EXPECT_TRUE(accepted([](RenderSettings& s) {
    s.width = 30000, s.height = 10, s.format = OutputFormat::kPsd;
  }));
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.width = 30001, s.height = 10; }));
}

TEST(RenderSettings, ExrNeedsDepth32) {
  EXPECT_EQ(validationError([](RenderSettings& s) { s.format = OutputFormat::kExr; }),
            "format exr needs depth 32 (its layers are kept as 32-bit floats), not 8");
  EXPECT_EQ(validationError([](RenderSettings& s) { s.format = OutputFormat::kExr, s.depth = 16; }),
            "format exr needs depth 32 (its layers are kept as 32-bit floats), not 16");
  EXPECT_TRUE(accepted([](RenderSettings& s) { s.format = OutputFormat::kExr, s.depth = 32; }));
  // The layer rows travel as a 32-bit document's, PSB past 30000 px: EXR sides go to 300000.
  EXPECT_TRUE(accepted([](RenderSettings& s) {
    s.format = OutputFormat::kExr, s.depth = 32, s.width = 300000, s.height = 2;
  }));
  EXPECT_EQ(psdFormatOf(OutputFormat::kExr), PsdFormat::kAutomatic);
  EXPECT_EQ(psdFormatOf(OutputFormat::kPsd), PsdFormat::kPsd);
  EXPECT_EQ(psdFormatOf(OutputFormat::kPsb), PsdFormat::kPsb);
  EXPECT_EQ(psdFormatOf(OutputFormat::kAutomatic), PsdFormat::kAutomatic);
}

TEST(RenderSettings, CheckLooksAtOneSettingOnly) {
  RenderSettings s = valid();
  s.subpixels = 0;
  EXPECT_TRUE(checkRenderSetting(s, "passes").isOk());
  EXPECT_EQ(checkRenderSetting(s, "subpixels").message(), "must be 1..8");
  s.width = 0;
  EXPECT_EQ(checkRenderSetting(s, "width").message(), "must be 1..300000");
  EXPECT_TRUE(checkRenderSetting(s, "height").isOk());
  EXPECT_EQ(checkRenderSetting(s, "subpixel").message(), "unknown setting 'subpixel'");
  EXPECT_EQ(renderSettingText(s, "subpixel"), "");
  for (const std::string& name : renderSettingNames()) {
    EXPECT_TRUE(checkRenderSetting(valid(), name).isOk()) << name;
  }
}

TEST(RenderSettings, TextFormsOfNonDefaultValues) {
  RenderSettings s;
  s.width = 1920, s.height = 1080;
  s.frameFirst = 1, s.frameLast = 24;
  s.fps = 29.97f;
  s.shutter = 0.5f;
  s.format = OutputFormat::kPsb;
  s.transfer = LayerTransfer::kLinear;
  s.layers = {LayerContent::kDiffuse, LayerContent::kShadeColor, LayerContent::kMotionBlur};
  s.filter = PixelFilter::withDefaultWidth(PixelFilterKind::kMitchell);
  EXPECT_EQ(renderSettingText(s, "size"), "1920x1080");
  EXPECT_EQ(renderSettingText(s, "width"), "1920");
  EXPECT_EQ(renderSettingText(s, "height"), "1080");
  EXPECT_EQ(renderSettingText(s, "frames"), "1-24");
  EXPECT_EQ(renderSettingText(s, "fps"), "29.97");
  EXPECT_EQ(renderSettingText(s, "shutter"), "0.5");
  EXPECT_EQ(renderSettingText(s, "format"), "psb");
  EXPECT_EQ(renderSettingText(s, "transfer"), "linear");
  EXPECT_EQ(renderSettingText(s, "layers"), "diffuse,shade_color,motion_blur");
  EXPECT_EQ(renderSettingText(s, "filter"), "mitchell:4");
  s.layers.clear();
  EXPECT_EQ(renderSettingText(s, "layers"), "none");
  s.format = OutputFormat::kPsd;
  EXPECT_EQ(renderSettingText(s, "format"), "psd");
  s.format = OutputFormat::kExr;
  EXPECT_EQ(renderSettingText(s, "format"), "exr");
}

TEST(FrameOutputPath, ReplacesTheRunOfHashesZeroPadded) {
  EXPECT_EQ(frameOutputPath("shot_####.psd", 7, true), "shot_0007.psd");
  EXPECT_EQ(frameOutputPath("shot_####.psd", 7, false), "shot_0007.psd");
  EXPECT_EQ(frameOutputPath("shot_####.psd", 0, true), "shot_0000.psd");
  EXPECT_EQ(frameOutputPath("shot_####.psd", 12345, true), "shot_12345.psd");  // not cut
  EXPECT_EQ(frameOutputPath("shot_#.psd", 42, true), "shot_42.psd");
  EXPECT_EQ(frameOutputPath("#####", 3, true), "00003");
  EXPECT_EQ(frameOutputPath("out/f######.psb", 2147483647, true), "out/f2147483647.psb");
  EXPECT_EQ(frameOutputPath("shot_####.psd", -7, true), "shot_-0007.psd");
  // Only the last run of the file name is the frame field.
  EXPECT_EQ(frameOutputPath("a##b###.psd", 5, true), "a##b005.psd");
  EXPECT_EQ(frameOutputPath("take#2/shot_##.psd", 5, true), "take#2/shot_05.psd");
}

TEST(FrameOutputPath, WithoutHashesAddsAFrameFieldOnlyForSeveralFrames) {
  EXPECT_EQ(frameOutputPath("out.psd", 7, false), "out.psd");
  EXPECT_EQ(frameOutputPath("out.psd", 7, true), "out_0007.psd");
  EXPECT_EQ(frameOutputPath("renders/out.psb", 123456, true), "renders/out_123456.psb");
  EXPECT_EQ(frameOutputPath("x.tar.psd", 1, true), "x.tar_0001.psd");
  EXPECT_EQ(frameOutputPath("out", 3, true), "out_0003");
  // A '.' or '#' in a folder name is not an extension or a frame field.
  EXPECT_EQ(frameOutputPath("v1.2/out", 3, true), "v1.2/out_0003");
  EXPECT_EQ(frameOutputPath("take#2/out.psd", 3, true), "take#2/out_0003.psd");
  EXPECT_EQ(frameOutputPath("take#2/out.psd", 3, false), "take#2/out.psd");
  EXPECT_EQ(frameOutputPath("dir/.psd", 2, true), "dir/.psd_0002");
}

}  // namespace
}  // namespace slabfarm
