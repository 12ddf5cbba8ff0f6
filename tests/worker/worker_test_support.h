// Test support for the worker's tests: a fresh temporary folder per test, small file helpers,
// a hand-built scene bundle archive, and a two-quad glTF scene with an external buffer and two
// external textures (one outside the scene's folder).
// Thread contract: plain functions, used from the test's thread.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace slabfarm::worker::testing_support {

// A folder below the system temp dir named after the test, created empty, removed at TearDown.
class TempDirTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  std::filesystem::path dir_;
};

void writeFile(const std::filesystem::path& file, const std::string& bytes);
std::string readFile(const std::filesystem::path& file);
// Every regular file below `dir`, as '/'-separated relative names, sorted.
std::vector<std::string> filesBelow(const std::filesystem::path& dir);

// An archive in the bundle format from (name, bytes) pairs, with no checks (tests make bad ones).
std::vector<uint8_t> rawBundle(const std::vector<std::pair<std::string, std::string>>& entries);

// A 2x2 RGB PNG.
std::string tinyPng();

// Writes `<root>/shot/scene.gltf` (two quads, meshes with the materials "checker" and "wood"),
// `<root>/shot/quad data.bin` (URI "quad%20data.bin"), `<root>/shot/textures/checker.png` and
// `<root>/assets/wood.png` (URI "../assets/wood.png"). Returns the scene's path.
std::filesystem::path writeTwoQuadGltf(const std::filesystem::path& root);

// One line, starting with `prefix`, containing `part`.
void expectOneLine(const std::string& message, const std::string& prefix, const std::string& part);

}  // namespace slabfarm::worker::testing_support
