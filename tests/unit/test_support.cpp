// Test support (see test_support.h).
#include "test_support.h"

#include <gtest/gtest.h>

#include "slabfarm/psd_reader.h"

#ifndef SLABFARM_TEST_SHADER_DIR
#error "SLABFARM_TEST_SHADER_DIR must be defined (tests/abi/CMakeLists.txt)"
#endif

namespace slabfarm::testing_support {

std::string testShaderDir() { return SLABFARM_TEST_SHADER_DIR; }

ShaderSearchPath testShaderPath() {
  ShaderSearchPath p;
  p.directories = {testShaderDir()};
  p.builtInDirectory.clear();
  return p;
}

std::map<std::string, std::vector<float>> readPsdLayers(const std::filesystem::path& file, size_t pixels) {
  std::map<std::string, std::vector<float>> out;
  Result<PsdFile> f = PsdFile::open(file);
  EXPECT_TRUE(f.ok()) << f.status().message();
  if (!f.ok()) return out;
  const PsdInfo& info = f.value().info();
  for (size_t li = 0; li < info.layers.size(); ++li) {
    Result<std::vector<PsdPlane>> planes = decodePsdLayer(f.value(), li);
    EXPECT_TRUE(planes.ok()) << planes.status().message();
    if (!planes.ok()) continue;
    std::vector<float> rgba(pixels * 4, 0.0f);
    for (const PsdPlane& p : planes.value()) {
      const int c = p.channelId == -1 ? 3 : p.channelId;
      if (c < 0 || c > 3 || p.width() * p.height() != pixels) continue;
      for (size_t i = 0; i < pixels; ++i) rgba[i * 4 + size_t(c)] = p.normalized(i);
    }
    out[info.layers[li].name] = std::move(rgba);
  }
  Result<std::vector<PsdPlane>> comp = decodePsdComposite(f.value());
  EXPECT_TRUE(comp.ok()) << comp.status().message();
  std::vector<float> rgba(pixels * 4, 1.0f);
  for (size_t c = 0; comp.ok() && c < 3 && c < comp.value().size(); ++c)
    for (size_t i = 0; i < pixels; ++i) rgba[i * 4 + c] = comp.value()[c].normalized(i);
  out["composite"] = std::move(rgba);
  return out;
}

}  // namespace slabfarm::testing_support
