// Test support for the worker's tests (worker_test_support.h).
#include "worker_test_support.h"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "slabfarm/scene_bundle.h"

namespace slabfarm::worker::testing_support {

namespace fs = std::filesystem;

void TempDirTest::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir_ = fs::temp_directory_path() /
         ("slabfarm_worker_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  fs::remove_all(dir_);
  fs::create_directories(dir_);
}

void TempDirTest::TearDown() {
  std::error_code ec;
  fs::remove_all(dir_, ec);
}

void writeFile(const fs::path& file, const std::string& bytes) {
  fs::create_directories(file.parent_path());
  std::ofstream(file, std::ios::binary) << bytes;
}

std::string readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<std::string> filesBelow(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file()) out.push_back(it->path().lexically_relative(dir).generic_string());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<uint8_t> rawBundle(const std::vector<std::pair<std::string, std::string>>& entries) {
  std::vector<uint8_t> out = bundleHeaderBytes(uint32_t(entries.size()));
  for (const auto& [name, bytes] : entries) {
    const std::vector<uint8_t> h = bundleEntryHeaderBytes(name, bytes.size());
    out.insert(out.end(), h.begin(), h.end());
    out.insert(out.end(), bytes.begin(), bytes.end());
  }
  return out;
}

std::string tinyPng() {
  static const unsigned char k[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00,
      0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x02, 0x08, 0x02, 0x00, 0x00, 0x00, 0xfd, 0xd4, 0x9a, 0x73, 0x00,
      0x00, 0x00, 0x12, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0xf8, 0xcf, 0xc0, 0xc0, 0x00, 0xc2, 0x0c,
      0xff, 0x81, 0x00, 0x00, 0x1f, 0xee, 0x05, 0xfb, 0x0b, 0xd9, 0x68, 0x8b, 0x00, 0x00, 0x00, 0x00, 0x49,
      0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  return std::string(reinterpret_cast<const char*>(k), sizeof k);
}

fs::path writeTwoQuadGltf(const fs::path& root) {
  using nlohmann::json;
  const float positions[] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0};
  const float normals[] = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const float uvs[] = {0, 1, 1, 1, 1, 0, 0, 0};
  const uint16_t indices[] = {0, 1, 2, 0, 2, 3};
  std::string bin;
  auto append = [&](const void* p, size_t n) {
    const size_t at = bin.size();
    bin.append(static_cast<const char*>(p), n);
    return at;
  };
  const size_t pos = append(positions, sizeof positions), nrm = append(normals, sizeof normals),
               uv = append(uvs, sizeof uvs), idx = append(indices, sizeof indices);
  json d;
  d["asset"] = {{"version", "2.0"}};
  d["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", "quad%20data.bin"}}});
  d["bufferViews"] = json::array({{{"buffer", 0}, {"byteOffset", pos}, {"byteLength", sizeof positions}},
                                  {{"buffer", 0}, {"byteOffset", nrm}, {"byteLength", sizeof normals}},
                                  {{"buffer", 0}, {"byteOffset", uv}, {"byteLength", sizeof uvs}},
                                  {{"buffer", 0}, {"byteOffset", idx}, {"byteLength", sizeof indices}}});
  d["accessors"] = json::array(
      {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
        {"min", {-0.5, -0.5, 0}}, {"max", {0.5, 0.5, 0}}},
       {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
       {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
       {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}});
  d["images"] = json::array({{{"uri", "textures/checker.png"}}, {{"uri", "../assets/wood.png"}}});
  d["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
  d["materials"] = json::array({{{"name", "checker"}, {"doubleSided", true},
                                 {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}},
                                {{"name", "wood"}, {"doubleSided", true},
                                 {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}}}});
  const json attributes = {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}};
  d["meshes"] = json::array({{{"primitives", json::array({{{"attributes", attributes}, {"indices", 3}, {"material", 0}}})}},
                             {{"primitives", json::array({{{"attributes", attributes}, {"indices", 3}, {"material", 1}}})}}});
  d["nodes"] = json::array({{{"name", "left"}, {"mesh", 0}, {"translation", {-0.6, 0, 0}}},
                            {{"name", "right"}, {"mesh", 1}, {"translation", {0.6, 0, 0}}}});
  d["scenes"] = json::array({{{"nodes", {0, 1}}}});
  d["scene"] = 0;
  const fs::path scene = root / "shot" / "scene.gltf";
  writeFile(scene, d.dump(1));
  writeFile(root / "shot" / "quad data.bin", bin);
  writeFile(root / "shot" / "textures" / "checker.png", tinyPng());
  writeFile(root / "assets" / "wood.png", tinyPng() + std::string(1, '\0'));  // other bytes than checker
  return scene;
}

void expectOneLine(const std::string& message, const std::string& prefix, const std::string& part) {
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  EXPECT_EQ(message.rfind(prefix, 0), 0u) << message;
  EXPECT_NE(message.find(part), std::string::npos) << message;
}

}  // namespace slabfarm::worker::testing_support
