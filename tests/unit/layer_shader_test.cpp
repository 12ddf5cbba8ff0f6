// LayerShader (layer_shader.h): finding plug-ins (search path, SLABFARM_SHADER_PATH, paths),
// each refusal, parameters, InitLayers through the real callbacks, Enum, bad records, Cleanup.
// The plug-ins are tests/abi/shader_in_c.c and the variants of tests/abi/test_shader.c, built
// into SLABFARM_TEST_SHADER_DIR; test_shader logs what the host did to a file ("log" param).
#include "test_support.h"
#include "slabfarm/layer_shader.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace slabfarm {
namespace {

namespace fs = std::filesystem;
const std::string kDir = testing_support::testShaderDir();

// Sets (or unsets) SLABFARM_SHADER_PATH for one test and restores it.
class ShaderPathEnv {
 public:
  explicit ShaderPathEnv(const char* value) {
    if (const char* old = std::getenv("SLABFARM_SHADER_PATH")) old_ = old;
    if (value) ::setenv("SLABFARM_SHADER_PATH", value, 1);
    else ::unsetenv("SLABFARM_SHADER_PATH");
  }
  ~ShaderPathEnv() {
    if (old_) ::setenv("SLABFARM_SHADER_PATH", old_->c_str(), 1);
    else ::unsetenv("SLABFARM_SHADER_PATH");
  }

 private:
  std::optional<std::string> old_;
};

class LayerShaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("slabfarm_layer_shader_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    log_ = (dir_ / "log.txt").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // test_shader_<variant> with its log going to log_.
  Result<std::unique_ptr<LayerShader>> loadTest(const std::string& variant) {
    ShaderSpec spec;
    spec.nameOrPath = "test_shader_" + variant;
    spec.params = {{"log", log_}};
    return LayerShader::load(spec, testing_support::testShaderPath());
  }
  std::string loadError(const std::string& variant) {
    auto shader = loadTest(variant);
    return shader.ok() ? std::string("(loaded)") : shader.status().message();
  }
  std::string file(const std::string& variant) const {
    return kDir + "/test_shader_" + variant + ".so";
  }
  std::vector<std::string> logLines() const {
    std::vector<std::string> lines;
    std::ifstream in(log_);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }
  bool logHas(const std::string& line) const {
    for (const std::string& l : logLines())
      if (l == line) return true;
    return false;
  }

  fs::path dir_;
  std::string log_;
};

TEST(ShaderSpecParse, NameAloneAndWithParameters) {
  Result<ShaderSpec> s = parseShaderSpec("glow");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.value().nameOrPath, "glow");
  EXPECT_TRUE(s.value().params.empty());

  s = parseShaderSpec("glow:radius=3,mode=a=b,empty=");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s.value().nameOrPath, "glow");
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(s.value().params, (std::vector<P>{{"radius", "3"}, {"mode", "a=b"}, {"empty", ""}}));

  s = parseShaderSpec("/opt/shaders/glow.so:radius=3");
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.value().nameOrPath, "/opt/shaders/glow.so");
}

TEST(ShaderSpecParse, ErrorsNameTheSpecAndTheItem) {
  EXPECT_EQ(parseShaderSpec(":a=1").status().message(), "shader spec ':a=1': no shader name or path");
  EXPECT_EQ(parseShaderSpec("glow:radius").status().message(),
            "shader spec 'glow:radius': parameter 'radius' is not key=value");
  EXPECT_EQ(parseShaderSpec("glow:").status().message(),
            "shader spec 'glow:': parameter '' is not key=value");
  EXPECT_EQ(parseShaderSpec("glow:a=1,,b=2").status().message(),
            "shader spec 'glow:a=1,,b=2': parameter '' is not key=value");
  EXPECT_EQ(parseShaderSpec("glow:=1").status().message(),
            "shader spec 'glow:=1': parameter '=1' has no key");
  EXPECT_EQ(parseShaderSpec("glow:a=1,a=2").status().message(),
            "shader spec 'glow:a=1,a=2': parameter 'a' given twice");
}

TEST(ShaderSpecParse, PathOrName) {
  EXPECT_FALSE(shaderSpecIsPath("glow"));
  EXPECT_TRUE(shaderSpecIsPath("glow.so"));
  EXPECT_TRUE(shaderSpecIsPath("./glow"));
  EXPECT_TRUE(shaderSpecIsPath("/x/glow.so"));
  EXPECT_FALSE(shaderSpecIsPath("glow.so.1"));  // a versioned name is neither
}

TEST(ShaderSearch, FlagsThenEnvironmentThenBuiltIn) {
  ShaderPathEnv env("/env/a::/env/b");
  ShaderSearchPath p;
  p.directories = {"/flag/a", "", "/flag/b"};
  p.builtInDirectory = "/built/in";
  EXPECT_EQ(shaderSearchDirectories(p),
            (std::vector<std::string>{"/flag/a", "/flag/b", "/env/a", "/env/b", "/built/in"}));
  EXPECT_FALSE(ShaderSearchPath::defaultBuiltInDirectory().empty());
  EXPECT_EQ(ShaderSearchPath().builtInDirectory, ShaderSearchPath::defaultBuiltInDirectory());
}

TEST_F(LayerShaderTest, LoadsByNameFromTheSearchPath) {
  ShaderPathEnv env(nullptr);
  ShaderSearchPath p = testing_support::testShaderPath();
  p.directories.insert(p.directories.begin(), (dir_ / "empty").string());  // searched first
  auto shader = LayerShader::load({"shader_in_c", {}}, p);
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  EXPECT_EQ(shader.value()->name(), "shader_in_c");
  EXPECT_EQ(shader.value()->fileName(), fs::path(kDir + "/shader_in_c.so").lexically_normal().string());
  EXPECT_EQ(shader.value()->displayName(), "shader_in_c");
  EXPECT_EQ(shader.value()->apiVersion(), EI_LAYERS_API_VERSION);
  EXPECT_EQ(shader.value()->features(), 0u);
  EXPECT_EQ(shader.value()->shaderVersion(), 1u);
  EXPECT_EQ(shader.value()->label(), "shader 'shader_in_c' (" + shader.value()->fileName() + ")");
}

TEST_F(LayerShaderTest, LoadsByNameThroughTheEnvironment) {
  ShaderPathEnv env(("/nonexistent:" + kDir).c_str());
  ShaderSearchPath p;
  p.builtInDirectory.clear();
  auto shader = LayerShader::load({"shader_in_c", {}}, p);
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  EXPECT_EQ(shader.value()->name(), "shader_in_c");
}

TEST_F(LayerShaderTest, LoadsByPath) {
  ShaderPathEnv env(nullptr);
  ShaderSearchPath nowhere;
  nowhere.builtInDirectory.clear();
  auto shader = LayerShader::load({kDir + "/shader_in_c.so", {}}, nowhere);
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  EXPECT_EQ(shader.value()->name(), "shader_in_c");  // the file's stem

  // A path is not searched: the same name relative to nowhere is not found.
  auto missing = LayerShader::load({(dir_ / "shader_in_c.so").string(), {}}, testing_support::testShaderPath());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().message(),
            "shader 'shader_in_c' (" + (dir_ / "shader_in_c.so").string() + "): no such file");
}

TEST_F(LayerShaderTest, NotFoundListsTheFoldersSearched) {
  ShaderPathEnv env("/env/one");
  ShaderSearchPath p;
  p.directories = {"/flag/one", kDir};
  p.builtInDirectory = "/built/in";
  auto shader = LayerShader::load({"no_such_shader", {}}, p);
  ASSERT_FALSE(shader.ok());
  EXPECT_EQ(shader.status().message(),
            "shader 'no_such_shader': no_such_shader.so not found in /flag/one, " + kDir +
                ", /env/one, /built/in (--shader-path, SLABFARM_SHADER_PATH, built-in)");
}

TEST_F(LayerShaderTest, EmptySpecIsRefused) {
  EXPECT_EQ(LayerShader::load({"", {}}, testing_support::testShaderPath()).status().message(),
            "shader '': no name or path");
}

TEST_F(LayerShaderTest, RefusesWhatDlopenRefuses) {
  const std::string junk = (dir_ / "junk.so").string();
  std::ofstream(junk) << "not an ELF file";
  auto shader = LayerShader::load({junk, {}}, testing_support::testShaderPath());
  ASSERT_FALSE(shader.ok());
  EXPECT_EQ(shader.status().message().rfind("shader 'junk' (" + junk + "): dlopen failed: ", 0), 0u)
      << shader.status().message();
}

TEST_F(LayerShaderTest, RefusesEachBadPlugIn) {
  EXPECT_EQ(loadError("wrong_major"),
            "shader 'test_shader_wrong_major' (" + file("wrong_major") +
                "): built for API 2.0, this host is 1.1");
  EXPECT_EQ(loadError("no_init_layers"),
            "shader 'test_shader_no_init_layers' (" + file("no_init_layers") +
                "): does not export EIShaderInitLayers (required)");
  EXPECT_EQ(loadError("flag_no_symbol"),
            "shader 'test_shader_flag_no_symbol' (" + file("flag_no_symbol") +
                "): sets shaderFillLayersFlag but does not export EIShaderFillLayers");
  EXPECT_EQ(loadError("unknown_feature"),
            "shader 'test_shader_unknown_feature' (" + file("unknown_feature") +
                "): feature bits 0x100 unknown to this host (API 1.1)");
  // None of them got as far as Initialize.
  EXPECT_TRUE(logLines().empty());
}

TEST_F(LayerShaderTest, FailedInformationIsReported) {
  EXPECT_EQ(loadError("info_fails"), "shader 'test_shader_info_fails' (" + file("info_fails") +
                                         "): EIShaderInformation returned 4");
  EXPECT_FALSE(logHas("cleanup"));
}

TEST_F(LayerShaderTest, FailedInitializeIsReportedAndNotCleanedUp) {
  EXPECT_EQ(loadError("init_fails"), "shader 'test_shader_init_fails' (" + file("init_fails") +
                                         "): EIShaderInitialize returned 5");
  EXPECT_TRUE(logHas("init_failed"));
  EXPECT_FALSE(logHas("cleanup"));
}

TEST_F(LayerShaderTest, ParametersAndFileNameReachInitialize) {
  ShaderSpec spec;
  spec.nameOrPath = "test_shader_ok";
  spec.params = {{"log", log_}, {"radius", "3"}, {"mode", "a=b"}};
  auto shader = LayerShader::load(spec, testing_support::testShaderPath());
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  const std::vector<std::string> lines = logLines();
  ASSERT_GE(lines.size(), 4u);
  EXPECT_EQ(lines[0], "param log=" + log_);
  EXPECT_EQ(lines[1], "param radius=3");
  EXPECT_EQ(lines[2], "param mode=a=b");
  EXPECT_EQ(lines[3], "file " + file("ok"));
}

TEST_F(LayerShaderTest, ShaderInCCreatesItsLayerWithTheRightFields) {
  auto spec = parseShaderSpec("shader_in_c:name=Glanz,hidden=1");
  ASSERT_TRUE(spec.ok());
  auto shader = LayerShader::load(spec.value(), testing_support::testShaderPath());
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  LayerRegistry registry;
  ASSERT_TRUE(registry.create(LayerDescription{}).ok());  // a layer before it: ids go on
  Status st = shader.value()->initLayers(registry);
  ASSERT_TRUE(st.isOk()) << st.message();
  ASSERT_EQ(registry.layers().size(), 2u);
  ASSERT_EQ(shader.value()->layerIds(), std::vector<uint32_t>{2});
  const RegisteredLayer& layer = registry.layers()[1];
  EXPECT_EQ(layer.id, 2u);
  EXPECT_EQ(layer.description.name, "Glanz");
  EXPECT_EQ(layer.description.flags, kLayerFlagLayer | kLayerFlagHidden);
  EXPECT_EQ(layer.description.dataType, LayerDataType::kArgbS8);
  EXPECT_EQ(layer.elementBytes, 4u);
  EXPECT_EQ(layer.description.content, LayerContent::kSpecular);
  EXPECT_EQ(layer.description.blendKey, fourCC("lddg"));
  EXPECT_EQ(layer.description.creator, fourCC("shc1"));
  EXPECT_EQ(layer.description.parentId, 0u);

  // Its own parameter check: an unknown key fails Initialize with its code 1.
  auto bad = LayerShader::load(parseShaderSpec("shader_in_c:colour=red").value(), testing_support::testShaderPath());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(), "shader 'shader_in_c' (" + kDir + "/shader_in_c.so" +
                                        "): EIShaderInitialize returned 1");
}

TEST_F(LayerShaderTest, EnumSeesTheLayersCreatedBeforeAndCreateFillsEveryField) {
  LayerRegistry registry;
  LayerDescription diffuse;
  diffuse.name = "Diffuse";
  diffuse.content = LayerContent::kDiffuse;
  ASSERT_TRUE(registry.create(diffuse).ok());
  LayerDescription shade;
  shade.name = "Shade";
  shade.flags = kLayerFlagLayer | kLayerFlagHidden;
  shade.dataType = LayerDataType::kRgb8;
  shade.content = LayerContent::kShadeColor;
  ASSERT_TRUE(registry.create(shade).ok());

  auto shader = loadTest("ok");
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  Status st = shader.value()->initLayers(registry);
  ASSERT_TRUE(st.isOk()) << st.message();
  EXPECT_TRUE(logHas("enum 0 1 1 3 1 Diffuse"));
  EXPECT_TRUE(logHas("enum 1 2 5 2 11 Shade"));
  EXPECT_TRUE(logHas("enum_end 2 -1"));  // EI_ERR_BAD_PARAM after the last layer
  EXPECT_TRUE(logHas("create 0 3"));     // the new id written back

  ASSERT_EQ(registry.layers().size(), 3u);
  const LayerDescription& d = registry.layers()[2].description;
  EXPECT_EQ(d.name, "Test custom");
  EXPECT_EQ(d.dataType, LayerDataType::kCustom);
  EXPECT_EQ(registry.layers()[2].elementBytes, 8u);
  EXPECT_EQ(d.defaultValue[0], 0xAB);
  EXPECT_EQ(d.defaultValue[7], 0xCD);
  EXPECT_EQ(d.defaultValue[8], 0);
  EXPECT_EQ(d.blendKey, fourCC("mul "));
  EXPECT_EQ(d.creator, fourCC("tst1"));
  EXPECT_NE(d.userData, nullptr);
  EXPECT_EQ(d.passFirst, 2);
  EXPECT_EQ(d.passLast, 3);

  EXPECT_EQ(shader.value()->initLayers(registry).message(),
            shader.value()->label() + ": EIShaderInitLayers called twice");
}

TEST_F(LayerShaderTest, CleanupRunsOnceAndCallbacksAreDeadAfterInitLayers) {
  {
    auto shader = loadTest("ok");
    ASSERT_TRUE(shader.ok()) << shader.status().message();
    LayerRegistry registry;
    ASSERT_TRUE(shader.value()->initLayers(registry).isOk());
    EXPECT_FALSE(logHas("cleanup"));
  }
  const std::vector<std::string> lines = logLines();
  ASSERT_GE(lines.size(), 2u);
  // Cleanup called the saved callbacks: outside InitLayers both refuse (EI_ERR_BAD_STATE).
  EXPECT_EQ(lines[lines.size() - 2], "late -2 -2");
  EXPECT_EQ(lines.back(), "cleanup");
  int cleanups = 0;
  for (const std::string& l : lines) cleanups += l == "cleanup";
  EXPECT_EQ(cleanups, 1);
}

TEST_F(LayerShaderTest, NonZeroFromInitLayersIsAnError) {
  auto shader = loadTest("init_layers_fails");
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  LayerRegistry registry;
  EXPECT_EQ(shader.value()->initLayers(registry).message(),
            "shader 'test_shader_init_layers_fails' (" + file("init_layers_fails") +
                "): EIShaderInitLayers returned -7");
}

TEST_F(LayerShaderTest, BadRecordFailsEvenWhenTheShaderIgnoresTheCode) {
  auto shader = loadTest("bad_data_type");
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  LayerRegistry registry;
  EXPECT_EQ(shader.value()->initLayers(registry).message(),
            "shader 'test_shader_bad_data_type' (" + file("bad_data_type") +
                "): layer 'Test custom': layerDataType = 9: must be 0..3 (LDATA_*)");
  EXPECT_TRUE(logHas("create -1 0"));  // the shader got EI_ERR_BAD_PARAM, no id
  EXPECT_TRUE(registry.layers().empty());
  EXPECT_TRUE(shader.value()->layerIds().empty());
}

TEST_F(LayerShaderTest, BadParentNamesTheField) {
  auto shader = loadTest("bad_parent");
  ASSERT_TRUE(shader.ok()) << shader.status().message();
  LayerRegistry registry;
  ASSERT_TRUE(registry.create(LayerDescription{}).ok());
  EXPECT_EQ(shader.value()->initLayers(registry).message(),
            "shader 'test_shader_bad_parent' (" + file("bad_parent") +
                "): layer 'Test custom': layerParentID = 999: no such layer (a parent must be "
                "created before its children; 1 exist)");
  EXPECT_TRUE(logHas("create -1 0"));
  EXPECT_EQ(registry.layers().size(), 1u);
}

}  // namespace
}  // namespace slabfarm
