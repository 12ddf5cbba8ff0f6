// Job files and the value parsers shared with `slabfarm render`'s flags: every parser (good
// values, edges, the reason of each error), applyRenderSetting for every setting, every job
// key, the file:line + key + value of each job-file error, relative paths, and flags applied
// over a loaded job (how the CLI overrides a job file).
#include "slabfarm/render_job.h"
#include "slabfarm/render_setting_values.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace slabfarm {
namespace {

template <class T>
T parsedOk(const Result<T>& r, const std::string& text) {
  EXPECT_TRUE(r.ok()) << text << ": " << r.status().message();
  return r.ok() ? r.value() : T{};
}

template <class T>
std::string reason(const Result<T>& r) {
  EXPECT_FALSE(r.ok());
  return r.ok() ? std::string("(accepted)") : r.status().message();
}

std::string applyError(const char* name, const char* text) {
  RenderSettings s;
  const RenderSettings before = s;
  Status st = applyRenderSetting(s, name, text);
  EXPECT_FALSE(st.isOk()) << name << " " << text;
  // A rejected value leaves the settings as they were.
  for (const std::string& n : renderSettingNames()) {
    EXPECT_EQ(renderSettingText(s, n), renderSettingText(before, n)) << name << " " << text;
  }
  return st.message();
}

RenderJob jobOk(const std::string& text, const std::filesystem::path& base = {}) {
  Result<RenderJob> r = parseRenderJob(text, "job.toml", base);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? r.value() : RenderJob{};
}

std::string jobError(const std::string& text) {
  Result<RenderJob> r = parseRenderJob(text, "job.toml");
  EXPECT_FALSE(r.ok()) << text;
  return r.ok() ? std::string("(accepted)") : r.status().message();
}

// ---- value parsers ----

TEST(RenderJobParsers, ImageSize) {
  ImageSize s = parsedOk(parseImageSize("1920x1080"), "1920x1080");
  EXPECT_EQ(s.width, 1920u);
  EXPECT_EQ(s.height, 1080u);
  s = parsedOk(parseImageSize("1X1"), "1X1");
  EXPECT_EQ(s.width, 1u);
  EXPECT_EQ(s.height, 1u);
  s = parsedOk(parseImageSize("300000x7"), "300000x7");
  EXPECT_EQ(s.width, 300000u);
  const std::string syntax = "expected WIDTHxHEIGHT such as 1920x1080";
  for (const char* text : {"", "1920", "x1080", "1920x", "1920x1080x2", " 1920x1080",
                           "1920x1080 ", "+1920x1080", "-5x5", "19.5x10", "axb", "1920*1080"}) {
    EXPECT_EQ(reason(parseImageSize(text)), syntax) << text;
  }
  EXPECT_EQ(reason(parseImageSize("0x5")), "width must be 1..300000");
  EXPECT_EQ(reason(parseImageSize("300001x5")), "width must be 1..300000");
  EXPECT_EQ(reason(parseImageSize("99999999999x5")), "width must be 1..300000");
  EXPECT_EQ(reason(parseImageSize("5x0")), "height must be 1..300000");
  EXPECT_EQ(reason(parseImageSize("5x300001")), "height must be 1..300000");
}

TEST(RenderJobParsers, FrameRange) {
  FrameRange r = parsedOk(parseFrameRange("1-24"), "1-24");
  EXPECT_EQ(r.first, 1);
  EXPECT_EQ(r.last, 24);
  r = parsedOk(parseFrameRange("7"), "7");
  EXPECT_EQ(r.first, 7);
  EXPECT_EQ(r.last, 7);
  r = parsedOk(parseFrameRange("0-0"), "0-0");
  EXPECT_EQ(r.last, 0);
  r = parsedOk(parseFrameRange("2147483647"), "2147483647");
  EXPECT_EQ(r.first, 2147483647);
  const std::string syntax =
      "expected FIRST-LAST or FRAME such as 1-24 or 7 (frame numbers 0 or more)";
  for (const char* text : {"", "-", "1-", "-3", "3--5", "a-b", "1-2-3", " 1-2", "1 - 2", "1.5"}) {
    EXPECT_EQ(reason(parseFrameRange(text)), syntax) << text;
  }
  EXPECT_EQ(reason(parseFrameRange("24-1")), "the first frame is after the last");
  EXPECT_EQ(reason(parseFrameRange("2147483648")), "frame numbers must be at most 2147483647");
  EXPECT_EQ(reason(parseFrameRange("0-9999999999")), "frame numbers must be at most 2147483647");
}

TEST(RenderJobParsers, LayerListNamesAndSpellings) {
  using C = LayerContent;
  EXPECT_EQ(parsedOk(parseLayerList("diffuse,lights,coverage"), ""),
            (std::vector<C>{C::kDiffuse, C::kLights, C::kCoverage}));
  // Spec order whatever the order given; repeats merge; spaces around names are ignored.
  EXPECT_EQ(parsedOk(parseLayerList("coverage, diffuse ,lights,diffuse"), ""),
            (std::vector<C>{C::kDiffuse, C::kLights, C::kCoverage}));
  EXPECT_EQ(parsedOk(parseLayerList("shade-color,refl-bm,motion_blur"), ""),
            (std::vector<C>{C::kReflBm, C::kShadeColor, C::kMotionBlur}));
  EXPECT_EQ(parsedOk(parseLayerList("all"), "all"), allStandardLayers());
  EXPECT_EQ(parsedOk(parseLayerList("default"), "default"), defaultLayers());
  std::vector<C> more = defaultLayers();
  more.push_back(C::kGroupId);
  EXPECT_EQ(parsedOk(parseLayerList("group-id,default"), ""), more);
  EXPECT_EQ(parsedOk(parseLayerList("all,diffuse"), ""), allStandardLayers());
  EXPECT_TRUE(parsedOk(parseLayerList("none"), "none").empty());
  // Every standard content by its layerContentName spelling, and with '-' for '_'.
  for (C c : allStandardLayers()) {
    std::string name = layerContentName(c);
    EXPECT_EQ(parsedOk(parseLayerList(name), name), std::vector<C>{c});
    std::replace(name.begin(), name.end(), '_', '-');
    EXPECT_EQ(parsedOk(parseLayerList(name), name), std::vector<C>{c});
  }
}

TEST(RenderJobParsers, LayerListErrors) {
  EXPECT_EQ(reason(parseLayerList("")), "empty list (none asks for no layers)");
  EXPECT_EQ(reason(parseLayerList("  ")), "empty list (none asks for no layers)");
  EXPECT_EQ(reason(parseLayerList("diffuse,,lights")), "empty name in the list");
  EXPECT_EQ(reason(parseLayerList("diffuse,")), "empty name in the list");
  EXPECT_EQ(reason(parseLayerList("difuse")),
            "unknown layer 'difuse' (diffuse, lights, luminance, specular, ambient, "
            "reflection, refl_bm, refraction, transparency, fog, shade_color, coverage, "
            "group_id, uv, pixel_mask, motion_blur, or all, default, none)");
  EXPECT_EQ(reason(parseLayerList("Diffuse")).rfind("unknown layer 'Diffuse' (", 0), 0u);
  EXPECT_EQ(reason(parseLayerList("custom")),
            "'custom' is not a standard content (custom layers come from shaders)");
  EXPECT_EQ(reason(parseLayerList("none,diffuse")), "none cannot be combined with layer names");
}

TEST(RenderJobParsers, DepthFormatTransfer) {
  EXPECT_EQ(parsedOk(parseDepth("8"), "8"), 8);
  EXPECT_EQ(parsedOk(parseDepth("16"), "16"), 16);
  EXPECT_EQ(parsedOk(parseDepth("32"), "32"), 32);
  for (const char* text : {"", "4", "24", "08", "8 ", "float"})
    EXPECT_EQ(reason(parseDepth(text)), "must be 8, 16 or 32") << text;
  EXPECT_EQ(parsedOk(parseOutputFormat("psd"), "psd"), OutputFormat::kPsd);
  EXPECT_EQ(parsedOk(parseOutputFormat("psb"), "psb"), OutputFormat::kPsb);
  EXPECT_EQ(parsedOk(parseOutputFormat("auto"), "auto"), OutputFormat::kAutomatic);
  EXPECT_EQ(parsedOk(parseOutputFormat("exr"), "exr"), OutputFormat::kExr);
  for (const char* text : {"", "PSD", "EXR", "tif", "openexr", "automatic"})
    EXPECT_EQ(reason(parseOutputFormat(text)), "must be psd, psb, auto or exr") << text;
  EXPECT_EQ(parsedOk(parseTransfer("srgb"), "srgb"), LayerTransfer::kSrgb);
  EXPECT_EQ(parsedOk(parseTransfer("linear"), "linear"), LayerTransfer::kLinear);
  for (const char* text : {"", "sRGB", "gamma", "lin"})
    EXPECT_EQ(reason(parseTransfer(text)), "must be srgb or linear") << text;
}

// ---- applyRenderSetting ----

TEST(ApplyRenderSetting, EverySettingReadsItsTextFormBack) {
  const std::vector<std::pair<std::string, std::string>> values = {
      {"size", "1920x1080"}, {"subpixels", "3"},       {"filter", "gaussian:2.5"},
      {"slab_rows", "64"},   {"frames", "1-24"},       {"fps", "29.97"},
      {"shutter", "0.5"},    {"passes", "7"},          {"ray_depth", "0"},
      {"shading", "subpixel"}, {"depth", "16"},       {"format", "psb"},        {"transfer", "linear"},
      {"layers", "diffuse,uv"}, {"groups", "kind"},    {"threads", "3"},
      {"slab_timeout", "0"},  {"seed", "18446744073709551615"},
      {"camera", "Camera.001"}};
  ASSERT_EQ(values.size(), renderSettingNames().size());
  RenderSettings s;
  for (size_t i = 0; i < values.size(); ++i) {
    const auto& [name, text] = values[i];
    EXPECT_EQ(name, renderSettingNames()[i]);  // the documentation order
    EXPECT_NE(renderSettingText(s, name), text) << name << " must change";
    Status st = applyRenderSetting(s, name, text);
    ASSERT_TRUE(st.isOk()) << name << ": " << st.message();
    EXPECT_EQ(renderSettingText(s, name), text) << name;
  }
  EXPECT_TRUE(validateRenderSettings(s).isOk()) << validateRenderSettings(s).message();
  EXPECT_EQ(s.width, 1920u);
  EXPECT_EQ(s.filter.kind(), PixelFilterKind::kGaussian);
  EXPECT_EQ(s.frameFirst, 1);
  EXPECT_EQ(s.frameLast, 24);
  EXPECT_EQ(s.fps, 29.97f);
  EXPECT_EQ(s.rayDepth, 0u);
  EXPECT_EQ(s.seed, UINT64_MAX);
  ASSERT_TRUE(applyRenderSetting(s, "width", "800").isOk());
  ASSERT_TRUE(applyRenderSetting(s, "height", "600").isOk());
  EXPECT_EQ(renderSettingText(s, "size"), "800x600");
  ASSERT_TRUE(applyRenderSetting(s, "filter", "mitchell").isOk());
  EXPECT_EQ(s.filter.width(), 4.0f);
  ASSERT_TRUE(applyRenderSetting(s, "camera", "").isOk());
  EXPECT_EQ(s.camera, "");
}

TEST(ApplyRenderSetting, ErrorsAreTheReasonAndLeaveTheSettings) {
  EXPECT_EQ(applyError("subpixels", "9"), "must be 1..8");
  EXPECT_EQ(applyError("subpixels", "0"), "must be 1..8");
  EXPECT_EQ(applyError("subpixels", "-1"), "must be 1..8");
  EXPECT_EQ(applyError("subpixels", "99999999999999999999"), "must be 1..8");
  EXPECT_EQ(applyError("subpixels", "abc"), "must be a whole number");
  EXPECT_EQ(applyError("subpixels", "4.0"), "must be a whole number");
  EXPECT_EQ(applyError("subpixels", ""), "must be a whole number");
  EXPECT_EQ(applyError("subpixels", "+4"), "must be a whole number");
  EXPECT_EQ(applyError("width", "0"), "must be 1..300000");
  EXPECT_EQ(applyError("height", "300001"), "must be 1..300000");
  EXPECT_EQ(applyError("size", "640"), "expected WIDTHxHEIGHT such as 1920x1080");
  EXPECT_EQ(applyError("slab_rows", "300001"), "must be 0..300000");
  EXPECT_EQ(applyError("slab_rows", "-1"), "must be 0..300000");
  EXPECT_EQ(applyError("passes", "0"), "must be 1..64");
  EXPECT_EQ(applyError("passes", "-1"), "must be 1..64");
  EXPECT_EQ(applyError("ray_depth", "33"), "must be 0..32");
  EXPECT_EQ(applyError("threads", "4294967296"), "must be 0..1024");
  EXPECT_EQ(applyError("threads", "1025"), "must be 0..1024");
  EXPECT_EQ(applyError("slab_timeout", "604801"), "must be 0..604800");
  EXPECT_EQ(applyError("fps", "abc"), "must be a number");
  EXPECT_EQ(applyError("fps", "24fps"), "must be a number");
  EXPECT_EQ(applyError("fps", "0"), "must be more than 0 and at most 1000");
  EXPECT_EQ(applyError("fps", "-24"), "must be more than 0 and at most 1000");
  EXPECT_EQ(applyError("fps", "1e60"), "must be more than 0 and at most 1000");
  EXPECT_EQ(applyError("fps", "inf"), "must be more than 0 and at most 1000");
  EXPECT_EQ(applyError("shutter", "nan"), "must be 0..1");
  EXPECT_EQ(applyError("shutter", "1.01"), "must be 0..1");
  EXPECT_EQ(applyError("shutter", "-1e60"), "must be 0..1");
  EXPECT_EQ(applyError("frames", "5-3"), "the first frame is after the last");
  EXPECT_EQ(applyError("depth", "24"), "must be 8, 16 or 32");
  EXPECT_EQ(applyError("format", "tif"), "must be psd, psb, auto or exr");
  EXPECT_EQ(applyError("transfer", "gamma"), "must be srgb or linear");
  EXPECT_EQ(applyError("layers", "difuse").rfind("unknown layer 'difuse'", 0), 0u);
  // parsePixelFilter's reason, without its own "filter '...': " prefix.
  EXPECT_EQ(applyError("filter", "mitchel:4"),
            "unknown filter 'mitchel' (box, triangle, gaussian, mitchell, blackman-harris)");
  EXPECT_EQ(applyError("filter", "box:0.5"), "width 0.5 out of range [1, 16] pixels");
  EXPECT_EQ(applyError("seed", "-1"), "must be 0 or more");
  EXPECT_EQ(applyError("seed", "18446744073709551616"), "must be at most 18446744073709551615");
  EXPECT_EQ(applyError("seed", "0x10"), "must be a whole number");
  EXPECT_EQ(applyError("subpixel", "4"), "unknown setting 'subpixel'");
  EXPECT_EQ(applyError("groups", "kinds"), "must be none or kind");
}

// ---- job files ----

bool sameSettings(const RenderSettings& a, const RenderSettings& b) {
  for (const std::string& n : renderSettingNames()) {
    if (renderSettingText(a, n) != renderSettingText(b, n)) {
      ADD_FAILURE() << n << ": " << renderSettingText(a, n) << " vs " << renderSettingText(b, n);
      return false;
    }
  }
  return a.filter.kind() == b.filter.kind() && a.filter.width() == b.filter.width();
}

TEST(RenderJobFile, AnEmptyJobHasTheDefaults) {
  const RenderJob job = jobOk("");
  RenderSettings defaults;
  defaults.layers = defaultLayers();
  EXPECT_TRUE(sameSettings(job.settings, defaults));
  EXPECT_TRUE(job.scene.empty());
  EXPECT_FALSE(job.demo);
  EXPECT_TRUE(job.output.empty());
  EXPECT_EQ(job.workers, 0);
}

// The example job file of docs/render-settings.md, every key set.
constexpr const char* kFullJob = R"(# a comment
scene = "scenes/robot.gltf"
output = "out/shot_####.psd"
workers = 0

[render]
size = "1920x1080"
subpixels = 6
filter = "mitchell:4"
slab_rows = 32
frames = "1-24"
fps = 25
shutter = 0.5
passes = 8
ray_depth = 2
shading = "subpixel"
depth = 16
format = "psb"
transfer = "linear"
layers = ["diffuse", "lights", "specular", "coverage", "group-id"]
threads = 2
seed = 1234
camera = "Main camera"
)";

TEST(RenderJobFile, EveryKey) {
  const RenderJob job = jobOk(kFullJob);
  EXPECT_EQ(job.scene, std::filesystem::path("scenes/robot.gltf"));
  EXPECT_EQ(job.output, "out/shot_####.psd");
  EXPECT_FALSE(job.demo);
  EXPECT_EQ(job.workers, 0);
  const RenderSettings& s = job.settings;
  EXPECT_EQ(s.width, 1920u);
  EXPECT_EQ(s.height, 1080u);
  EXPECT_EQ(s.subpixels, 6);
  EXPECT_EQ(s.filter.kind(), PixelFilterKind::kMitchell);
  EXPECT_EQ(s.filter.width(), 4.0f);
  EXPECT_EQ(s.slabRows, 32u);
  EXPECT_EQ(s.frameFirst, 1);
  EXPECT_EQ(s.frameLast, 24);
  EXPECT_EQ(s.fps, 25.0f);
  EXPECT_EQ(s.shutter, 0.5f);
  EXPECT_EQ(s.passes, 8u);
  EXPECT_EQ(s.rayDepth, 2u);
  EXPECT_EQ(s.shading, ShadingRate::kSubpixel);
  EXPECT_EQ(s.depth, 16);
  EXPECT_EQ(s.format, OutputFormat::kPsb);
  EXPECT_EQ(s.transfer, LayerTransfer::kLinear);
  EXPECT_EQ(s.layers, (std::vector<LayerContent>{LayerContent::kDiffuse, LayerContent::kLights,
                                                  LayerContent::kSpecular, LayerContent::kCoverage,
                                                  LayerContent::kGroupId}));
  EXPECT_EQ(s.threads, 2u);
  EXPECT_EQ(s.seed, 1234u);
  EXPECT_EQ(s.camera, "Main camera");
  EXPECT_TRUE(validateRenderSettings(s).isOk());
}

TEST(RenderJobFile, OtherSpellingsOfValues) {
  RenderJob job = jobOk("demo = true\n[render]\nwidth = 800\nheight = 600\nframes = 7\n"
                        "layers = \"all\"\nfps = 23.976\nshutter = 1\n");
  EXPECT_TRUE(job.demo);
  EXPECT_EQ(job.settings.width, 800u);
  EXPECT_EQ(job.settings.height, 600u);
  EXPECT_EQ(job.settings.frameFirst, 7);
  EXPECT_EQ(job.settings.frameLast, 7);
  EXPECT_EQ(job.settings.layers, allStandardLayers());
  EXPECT_EQ(job.settings.fps, 23.976f);
  EXPECT_EQ(job.settings.shutter, 1.0f);
  job = jobOk("render.width = 100\nrender.layers = []\n");  // dotted keys, empty array
  EXPECT_EQ(job.settings.width, 100u);
  EXPECT_EQ(job.settings.height, 360u);
  EXPECT_TRUE(job.settings.layers.empty());
  job = jobOk("render = { subpixels = 2, layers = \"default,uv\" }\n");
  EXPECT_EQ(job.settings.subpixels, 2);
  EXPECT_EQ(job.settings.layers.back(), LayerContent::kUv);
  job = jobOk("scene = \"a.glb\"\ndemo = false\n");
  EXPECT_FALSE(job.demo);
  EXPECT_EQ(job.scene, std::filesystem::path("a.glb"));
}

TEST(RenderJobFile, UnknownKeysNameTheKeyAndLine) {
  EXPECT_EQ(jobError("scene = \"a.gltf\"\n\n[render]\nsize = \"64x64\"\n\n\nsubpixel = 4\n"),
            "job.toml:7: unknown key render.subpixel");
  EXPECT_EQ(jobError("scenes = \"a.gltf\"\n"), "job.toml:1: unknown key scenes");
  EXPECT_EQ(jobError("output = \"o.psd\"\nsubpixels = 4\n"),
            "job.toml:2: unknown key subpixels (render settings go in the [render] table)");
  EXPECT_EQ(jobError("[render]\nsubpixels = 4\n[render.extra]\nx = 1\n"),
            "job.toml:3: unknown key render.extra");
  EXPECT_EQ(jobError("[output_options]\nx = 1\n"), "job.toml:1: unknown key output_options");
  EXPECT_EQ(jobError("[render]\nframes = 3\n[[passes]]\nx = 1\n"),
            "job.toml:3: unknown key passes (render settings go in the [render] table)");
}

TEST(RenderJobFile, ShaderTablesApplyShadersInFileOrder) {
  const RenderJob job = jobOk(
      "demo = true\nshader_path = [\"plugins\", \"/opt/shaders\"]\n\n"
      "[[shader]]\nname = \"glow\"\nparams = { threshold = 0.5, radius = 6, label = \"a=b\", on = true }\n\n"
      "[[shader]]\nname = \"lib/my.so\"\n",
      "/jobs");
  ASSERT_EQ(job.settings.shaders.size(), 2u);
  EXPECT_EQ(job.settings.shaders[0].nameOrPath, "glow");
  const std::vector<std::pair<std::string, std::string>> params = {
      {"threshold", "0.5"}, {"radius", "6"}, {"label", "a=b"}, {"on", "true"}};
  EXPECT_EQ(job.settings.shaders[0].params, params);
  EXPECT_EQ(job.settings.shaders[1].nameOrPath, "/jobs/lib/my.so");  // a path: from the job's folder
  EXPECT_TRUE(job.settings.shaders[1].params.empty());
  const std::vector<std::string> path = {"/jobs/plugins", "/opt/shaders"};
  EXPECT_EQ(job.settings.shaderPath, path);
}

TEST(RenderJobFile, BadShaderTablesNameTheLine) {
  EXPECT_EQ(jobError("demo = true\n\n[[shader]]\nfile = \"glow.so\"\n"),
            "job.toml:4: unknown key shader.file (a [[shader]] has name and params)");
  EXPECT_EQ(jobError("shader = \"glow.so\"\n"),
            "job.toml:1: shader must be [[shader]] tables (name = \"glow\", params = {...})");
  EXPECT_EQ(jobError("[[shader]]\nparams = { a = 1 }\n"), "job.toml:1: [[shader]] without name");
  EXPECT_EQ(jobError("[[shader]]\nname = \"glow\"\nparams = { a = [1] }\n"),
            "job.toml:3: shader.params.a = [1]: must be a string, number or true/false");
  EXPECT_EQ(jobError("[[shader]]\nname = \"glow\"\nparams = { a = \"x,y\" }\n"),
            "job.toml:3: shader.params.a = \"x,y\": keys and values must not contain ',' (nor keys '=' or ':')");
  EXPECT_EQ(jobError("shader_path = \"dir\"\n"), "job.toml:1: shader_path = \"dir\": must be a list of folders");
  // Found by fuzz_job_toml: a name with ':' read as a spec's parameters, which the job file
  // written back could not read (tests/fuzz/corpus/job_toml/regress-shader-name-with-colon).
  EXPECT_EQ(jobError("[[shader]]\nname = \"idfile:a:b = c\"\n"),
            "job.toml:2: shader.name = \"idfile:a:b = c\": must not contain ':' (a shader's parameters go in params = { ... })");
}

TEST(RenderJobFile, WrongTypesNameKeyAndValue) {
  auto render = [](const std::string& line) { return jobError("[render]\n" + line + "\n"); };
  EXPECT_EQ(render("subpixels = \"4\""),
            "job.toml:2: render.subpixels = \"4\": must be an integer");
  EXPECT_EQ(render("subpixels = 4.0"), "job.toml:2: render.subpixels = 4.0: must be an integer");
  EXPECT_EQ(render("width = \"800\""), "job.toml:2: render.width = \"800\": must be an integer");
  EXPECT_EQ(render("fps = \"24\""), "job.toml:2: render.fps = \"24\": must be a number");
  EXPECT_EQ(render("shutter = true"), "job.toml:2: render.shutter = true: must be a number");
  EXPECT_EQ(render("filter = 3"), "job.toml:2: render.filter = 3: must be a string");
  EXPECT_EQ(render("size = [1920, 1080]"),
            "job.toml:2: render.size = [1920, 1080]: must be a string");
  EXPECT_EQ(render("depth = \"16\""), "job.toml:2: render.depth = \"16\": must be an integer");
  EXPECT_EQ(render("frames = 1.5"),
            "job.toml:2: render.frames = 1.5: must be a string such as \"1-24\" or an integer");
  EXPECT_EQ(render("layers = 5"),
            "job.toml:2: render.layers = 5: must be a string or an array of strings");
  EXPECT_EQ(render("layers = [\"diffuse\", 3]"),
            "job.toml:2: render.layers = [\"diffuse\", 3]: must be a string or an array of "
            "strings");
  EXPECT_EQ(render("layers = [\"diffuse,lights\"]"),
            "job.toml:2: render.layers = [\"diffuse,lights\"]: element \"diffuse,lights\" is "
            "not a layer name");
  EXPECT_EQ(render("camera = { name = \"a\" }"),
            "job.toml:2: render.camera = {...}: must be a string");
  EXPECT_EQ(render("seed = 1979-05-27"),
            "job.toml:2: render.seed = a date/time: must be an integer");
  EXPECT_EQ(jobError("scene = 5\n"), "job.toml:1: scene = 5: must be a string");
  EXPECT_EQ(jobError("scene = \"\"\n"), "job.toml:1: scene = \"\": must not be empty");
  EXPECT_EQ(jobError("output = false\n"), "job.toml:1: output = false: must be a string");
  EXPECT_EQ(jobError("demo = \"yes\"\n"), "job.toml:1: demo = \"yes\": must be true or false");
  EXPECT_EQ(jobError("workers = 1.5\n"), "job.toml:1: workers = 1.5: must be an integer");
  EXPECT_EQ(jobError("render = 5\n"), "job.toml:1: render = 5: must be a table ([render])");
  EXPECT_EQ(jobError("camera = \"a\\tb\"\nrender = \"x\"\n"),
            "job.toml:1: unknown key camera (render settings go in the [render] table)");
  EXPECT_EQ(jobError("render = \"a\\tb\\\"\"\n"),
            "job.toml:1: render = \"a\\u0009b\\\"\": must be a table ([render])");
}

TEST(RenderJobFile, OutOfRangeValuesNameKeyAndValue) {
  auto render = [](const std::string& line) { return jobError("\n[render]\n" + line + "\n"); };
  EXPECT_EQ(render("subpixels = 9"), "job.toml:3: render.subpixels = 9: must be 1..8");
  EXPECT_EQ(render("subpixels = -2"), "job.toml:3: render.subpixels = -2: must be 1..8");
  EXPECT_EQ(render("size = \"0x10\""),
            "job.toml:3: render.size = \"0x10\": width must be 1..300000");
  EXPECT_EQ(render("height = 300001"), "job.toml:3: render.height = 300001: must be 1..300000");
  EXPECT_EQ(render("filter = \"mitchel:4\""),
            "job.toml:3: render.filter = \"mitchel:4\": unknown filter 'mitchel' (box, triangle, "
            "gaussian, mitchell, blackman-harris)");
  EXPECT_EQ(render("slab_rows = -1"), "job.toml:3: render.slab_rows = -1: must be 0..300000");
  EXPECT_EQ(render("frames = \"5-3\""),
            "job.toml:3: render.frames = \"5-3\": the first frame is after the last");
  EXPECT_EQ(render("frames = -1"),
            "job.toml:3: render.frames = -1: expected FIRST-LAST or FRAME such as 1-24 or 7 "
            "(frame numbers 0 or more)");
  EXPECT_EQ(render("fps = 0.0"),
            "job.toml:3: render.fps = 0.0: must be more than 0 and at most 1000");
  EXPECT_EQ(render("fps = inf"),
            "job.toml:3: render.fps = inf: must be more than 0 and at most 1000");
  EXPECT_EQ(render("shutter = 1.5"), "job.toml:3: render.shutter = 1.5: must be 0..1");
  EXPECT_EQ(render("shutter = nan"), "job.toml:3: render.shutter = nan: must be 0..1");
  EXPECT_EQ(render("passes = 65"), "job.toml:3: render.passes = 65: must be 1..64");
  EXPECT_EQ(render("ray_depth = 33"), "job.toml:3: render.ray_depth = 33: must be 0..32");
  EXPECT_EQ(render("depth = 12"), "job.toml:3: render.depth = 12: must be 8, 16 or 32");
  EXPECT_EQ(render("format = \"tif\""),
            "job.toml:3: render.format = \"tif\": must be psd, psb, auto or exr");
  EXPECT_EQ(render("transfer = \"gamma\""),
            "job.toml:3: render.transfer = \"gamma\": must be srgb or linear");
  EXPECT_EQ(render("layers = \"none,diffuse\""),
            "job.toml:3: render.layers = \"none,diffuse\": none cannot be combined with layer "
            "names");
  EXPECT_EQ(render("threads = 5000"), "job.toml:3: render.threads = 5000: must be 0..1024");
  EXPECT_EQ(render("seed = -1"), "job.toml:3: render.seed = -1: must be 0 or more");
  EXPECT_EQ(jobError("workers = -1\n"),
            "job.toml:1: workers = -1: must be 0 or more (0: this process)");
  // workers > 0 is a valid job (the farm reads it); `slabfarm render` refuses it for now.
  EXPECT_EQ(jobOk("workers = 3\n").workers, 3);
}

TEST(RenderJobFile, TheFirstErrorInTheFileIsReported) {
  // toml++ keeps keys sorted ("depth" before "threads"); the report follows the file.
  EXPECT_EQ(jobError("[render]\nthreads = 9999\ndepth = 3\n"),
            "job.toml:2: render.threads = 9999: must be 0..1024");
  EXPECT_EQ(jobError("zzz = 1\n[render]\ndepth = 3\n"), "job.toml:1: unknown key zzz");
}

TEST(RenderJobFile, SizeAndWidthHeightExcludeEachOther) {
  EXPECT_EQ(jobError("[render]\nsize = \"64x64\"\nwidth = 800\n"),
            "job.toml:3: render.width = 800: render.size (line 2) already sets it; give size "
            "or width and height");
  EXPECT_EQ(jobError("[render]\nheight = 50\nsize = \"64x64\"\n"),
            "job.toml:3: render.size = \"64x64\": render.width/height (line 2) already set; "
            "give size or width and height");
}

TEST(RenderJobFile, SceneAndDemoExcludeEachOther) {
  EXPECT_EQ(jobError("scene = \"a.gltf\"\ndemo = true\n"),
            "job.toml:2: scene and demo = true both set; give one");
  EXPECT_EQ(jobError("demo = true\n\nscene = \"a.gltf\"\n"),
            "job.toml:3: scene and demo = true both set; give one");
}

TEST(RenderJobFile, SyntaxErrorsNameTheLine) {
  const std::string dup = jobError("[render]\ndepth = 8\ndepth = 16\n");
  EXPECT_EQ(dup.rfind("job.toml:3: ", 0), 0u) << dup;
  const std::string broken = jobError("scene = \"a.gltf\"\nrender = = 4\n");
  EXPECT_EQ(broken.rfind("job.toml:2: ", 0), 0u) << broken;
  const std::string unterminated = jobError("\n\noutput = \"shot.psd\n");
  EXPECT_EQ(unterminated.rfind("job.toml:3: ", 0), 0u) << unterminated;
}

TEST(RenderJobFile, RelativePathsResolveAgainstTheBaseFolder) {
  const std::string text = "scene = \"scenes/a.gltf\"\noutput = \"out/shot_####.psd\"\n";
  RenderJob job = jobOk(text, "/jobs/one");
  EXPECT_EQ(job.scene, std::filesystem::path("/jobs/one/scenes/a.gltf"));
  EXPECT_EQ(job.output, "/jobs/one/out/shot_####.psd");
  job = jobOk(text);
  EXPECT_EQ(job.scene, std::filesystem::path("scenes/a.gltf"));
  EXPECT_EQ(job.output, "out/shot_####.psd");
  job = jobOk("scene = \"/abs/a.gltf\"\noutput = \"/abs/o.psd\"\n", "/jobs/one");
  EXPECT_EQ(job.scene, std::filesystem::path("/abs/a.gltf"));
  EXPECT_EQ(job.output, "/abs/o.psd");
}

class RenderJobFileOnDisk : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("slabfarm_render_job_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_ / "sub");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  std::filesystem::path dir_;
};

TEST_F(RenderJobFileOnDisk, LoadsAndResolvesAgainstTheFilesFolder) {
  const std::filesystem::path p = write("sub/job.toml", kFullJob);
  Result<RenderJob> job = loadRenderJob(p);
  ASSERT_TRUE(job.ok()) << job.status().message();
  EXPECT_EQ(job.value().scene, dir_ / "sub" / "scenes/robot.gltf");
  EXPECT_EQ(job.value().output, (dir_ / "sub" / "out/shot_####.psd").string());
  EXPECT_EQ(job.value().settings.subpixels, 6);
}

TEST_F(RenderJobFileOnDisk, ErrorsNameThePathGiven) {
  const std::filesystem::path p = write("sub/bad.toml", "demo = true\n[render]\nsubpixels = 9\n");
  Result<RenderJob> job = loadRenderJob(p);
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().message(), p.string() + ":3: render.subpixels = 9: must be 1..8");
  job = loadRenderJob(dir_ / "missing.toml");
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().code(), StatusCode::kIoError);
  EXPECT_EQ(job.status().message(),
            (dir_ / "missing.toml").string() + ": cannot open: No such file or directory");
  job = loadRenderJob(dir_ / "sub");
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().message(), (dir_ / "sub").string() + ": is a folder");
  const std::filesystem::path big = write("big.toml", std::string((1 << 20) + 1, '#'));
  job = loadRenderJob(big);
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.status().message(), big.string() + ": larger than 1 MiB: not a job file");
}

TEST(RenderJobFile, FlagsAppliedOverAJobOverrideIt) {
  // What `slabfarm render --job` does: load, then apply each given flag's text.
  RenderJob job = jobOk("[render]\nwidth = 800\nheight = 600\nsubpixels = 2\ndepth = 16\n");
  ASSERT_TRUE(applyRenderSetting(job.settings, "subpixels", "6").isOk());
  ASSERT_TRUE(applyRenderSetting(job.settings, "size", "32x16").isOk());
  EXPECT_EQ(job.settings.subpixels, 6);
  EXPECT_EQ(job.settings.width, 32u);
  EXPECT_EQ(job.settings.height, 16u);
  EXPECT_EQ(job.settings.depth, 16);  // not given as a flag: the job's value stays
  // A job written from a settings' text forms reads back to the same settings.
  std::string text = "[render]\n";
  for (const std::string& n : renderSettingNames()) {
    text += n + " = \"" + renderSettingText(job.settings, n) + "\"\n";
  }
  // Integer and number keys take TOML integers/floats, so quote only the string keys.
  std::string typed = "[render]\n";
  for (const std::string& n : renderSettingNames()) {
    const std::string v = renderSettingText(job.settings, n);
    const bool isString = n == "size" || n == "filter" || n == "frames" || n == "format" ||
                          n == "transfer" || n == "layers" || n == "camera" || n == "groups" ||
                          n == "shading";
    typed += n + " = " + (isString ? "\"" + v + "\"" : v) + "\n";
  }
  EXPECT_TRUE(sameSettings(jobOk(typed).settings, job.settings)) << typed;
  EXPECT_NE(jobError(text).find("must be an integer"), std::string::npos);
}

}  // namespace
}  // namespace slabfarm
