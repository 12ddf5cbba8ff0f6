// Test support shared by the unit tests: where the test plug-ins are, and reading a rendered
// 32-bit PSD back as floats through the project's reader.
// Thread contract: plain functions; gtest assertions report failures in the calling test.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "slabfarm/layer_shader.h"

namespace slabfarm::testing_support {

// The test plug-ins' folder (tests/abi, SLABFARM_TEST_SHADER_DIR) as the only search folder:
// nothing from the environment or the build's bundled shaders.
ShaderSearchPath testShaderPath();
std::string testShaderDir();

// Every layer's RGBA (floats; 32-bit documents) by layer name, plus "composite" (RGB, a = 1),
// `pixels` per layer. Layers whose planes do not cover `pixels` are left zero.
std::map<std::string, std::vector<float>> readPsdLayers(const std::filesystem::path& file, size_t pixels);

}  // namespace slabfarm::testing_support
