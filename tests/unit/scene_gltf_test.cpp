// glTF import from small files written by the tests: geometry, camera, KHR light, materials,
// animation sampling (LINEAR, STEP, CUBICSPLINE), sparse accessors, .glb, and bad files that must
// fail with one line naming the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "slabfarm/scene.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string base64(const std::vector<std::uint8_t>& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < in.size(); i += 3) {
    const std::uint32_t b = (std::uint32_t{in[i]} << 16) | (i + 1 < in.size() ? std::uint32_t{in[i + 1]} << 8 : 0) |
                            (i + 2 < in.size() ? std::uint32_t{in[i + 2]} : 0);
    out += k[(b >> 18) & 63];
    out += k[(b >> 12) & 63];
    out += i + 1 < in.size() ? k[(b >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[b & 63] : '=';
  }
  return out;
}

// Builds one buffer, its bufferViews and accessors, then the JSON document around them.
class GltfBuilder {
 public:
  int floats(const std::vector<float>& v, const char* type, int comps) {
    return accessor(bytesOf(v.data(), v.size() * 4), 5126, v.size() / static_cast<std::size_t>(comps), type);
  }
  int indices(const std::vector<std::uint16_t>& v) { return accessor(bytesOf(v.data(), v.size() * 2), 5123, v.size(), "SCALAR"); }
  int view(const std::vector<std::uint8_t>& bytes) {
    while (bin_.size() % 4) bin_.push_back(0);
    doc_["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes.size()}});
    bin_.insert(bin_.end(), bytes.begin(), bytes.end());
    return static_cast<int>(doc_["bufferViews"].size() - 1);
  }
  json& doc() { return doc_; }
  const std::vector<std::uint8_t>& bin() const { return bin_; }
  // The document with the buffer embedded as a data URI.
  std::string text() {
    json d = doc_;
    d["asset"] = {{"version", "2.0"}};
    d["buffers"] = json::array({{{"byteLength", bin_.size()},
                                 {"uri", "data:application/octet-stream;base64," + base64(bin_)}}});
    return d.dump();
  }
  template <class T>
  static std::vector<std::uint8_t> bytesOf(const T* p, std::size_t n) {
    std::vector<std::uint8_t> b(n);
    std::memcpy(b.data(), p, n);
    return b;
  }

 private:
  int accessor(const std::vector<std::uint8_t>& bytes, int componentType, std::size_t count, const char* type) {
    const int v = view(bytes);
    doc_["accessors"].push_back({{"bufferView", v}, {"componentType", componentType}, {"count", count}, {"type", type}});
    return static_cast<int>(doc_["accessors"].size() - 1);
  }
  json doc_ = json::object();
  std::vector<std::uint8_t> bin_;
};

class SceneGltfTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("slabfarm_scene_gltf_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  // A triangle mesh 0 and a node 0 using it, as the start of most documents.
  static void addTriangle(GltfBuilder& b) {
    const int pos = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
    const int idx = b.indices({0, 1, 2});
    b.doc()["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}}});
  }
  static void expectOneLineNaming(const Status& s, const fs::path& file, const std::string& part) {
    EXPECT_FALSE(s.isOk());
    EXPECT_EQ(s.message().find('\n'), std::string::npos) << s.message();
    EXPECT_EQ(s.message().rfind(file.string() + ": ", 0), 0u) << s.message();
    EXPECT_NE(s.message().find(part), std::string::npos) << s.message();
  }
  fs::path dir_;
};

TEST_F(SceneGltfTest, TriangleWithCameraKhrLightAndMaterial) {
  GltfBuilder b;
  addTriangle(b);
  json& d = b.doc();
  d["extensionsUsed"] = {"KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_transmission",
                         "KHR_materials_ior"};
  d["meshes"][0]["primitives"][0]["material"] = 0;
  const std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', 13, 10, 26, 10, 1, 2, 3};
  d["images"] = json::array({{{"uri", "data:image/png;base64," + base64(png)}}, {{"uri", "tex%20file.png"}}});
  d["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
  d["materials"] = json::array({{{"name", "glassy"},
                                 {"doubleSided", true},
                                 {"alphaMode", "BLEND"},
                                 {"pbrMetallicRoughness",
                                  {{"baseColorFactor", {1.0, 0.5, 0.25, 0.5}},
                                   {"metallicFactor", 0.0},
                                   {"roughnessFactor", 0.5},
                                   {"baseColorTexture", {{"index", 0}}}}},
                                 {"emissiveFactor", {0.5, 0.25, 0.0}},
                                 {"emissiveTexture", {{"index", 1}}},
                                 {"extensions",
                                  {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}},
                                   {"KHR_materials_transmission", {{"transmissionFactor", 0.25}}},
                                   {"KHR_materials_ior", {{"ior", 1.33}}}}}}});
  d["cameras"] = json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}, {"aspectRatio", 1.5}}}}});
  d["extensions"]["KHR_lights_punctual"]["lights"] =
      json::array({{{"type", "spot"}, {"color", {1.0, 0.5, 0.5}}, {"intensity", 20.0}, {"range", 7.0},
                    {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.6}}}}});
  d["nodes"] = json::array({{{"name", "tri"}, {"mesh", 0}},
                            {{"name", "cam"}, {"camera", 0}, {"translation", {0.0, 0.0, 5.0}}},
                            {{"name", "rig"}, {"translation", {10.0, 0.0, 0.0}}, {"children", {3}}},
                            {{"name", "lamp"},
                             {"translation", {1.0, 2.0, 3.0}},
                             {"scale", {2.0, 2.0, 2.0}},
                             {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}}});
  d["scenes"] = json::array({{{"nodes", {0, 1, 2}}}});
  d["scene"] = 0;
  const fs::path file = write("tri.gltf", b.text());
  Result<Scene> r = loadScene(file);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();

  ASSERT_EQ(s.meshes.size(), 1u);
  EXPECT_EQ(s.meshes[0].triangleCount(), 1u);
  ASSERT_EQ(s.meshes[0].normals.size(), s.meshes[0].positions.size());  // flat normals generated
  EXPECT_NEAR(s.meshes[0].normals[0].z, 1.0f, 1e-6f);

  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_FLOAT_EQ(s.cameras[0].yfov, 0.5f);
  EXPECT_FLOAT_EQ(s.cameras[0].aspect, 1.5f);
  EXPECT_FLOAT_EQ(s.cameras[0].verticalFov(2.0f), 0.5f);  // glTF fixes the vertical angle
  EXPECT_TRUE(std::isinf(s.cameras[0].zfar));
  const std::vector<Mat4> world = worldTransforms(s, 0);
  EXPECT_FLOAT_EQ(translationOf(world[s.cameras[0].node]).z, 5.0f);

  ASSERT_EQ(s.lights.size(), 1u);
  const Light& l = s.lights[0];
  EXPECT_EQ(l.type, LightType::kSpot);
  EXPECT_FLOAT_EQ(l.innerCone, 0.2f);
  EXPECT_FLOAT_EQ(l.outerCone, 0.6f);
  EXPECT_FLOAT_EQ(l.intensity, 20.0f);
  EXPECT_FLOAT_EQ(l.range, 7.0f);
  EXPECT_FLOAT_EQ(l.color.y, 0.5f);
  const Vec3 lp = translationOf(world[l.node]);  // parent (10,0,0) + own (1,2,3)
  EXPECT_FLOAT_EQ(lp.x, 11.0f);
  EXPECT_FLOAT_EQ(lp.y, 2.0f);
  EXPECT_FLOAT_EQ(lp.z, 3.0f);
  const Vec3 dir = normalize(transformVector(world[l.node], {0, 0, -1}));
  EXPECT_NEAR(dir.z, -1.0f, 1e-6f);

  ASSERT_GE(s.materials.size(), 1u);
  const Material& m = s.materials[s.meshes[0].material];
  EXPECT_EQ(m.name, "glassy");
  EXPECT_TRUE(m.twoSided);
  EXPECT_EQ(m.alphaMode, AlphaMode::kBlend);
  EXPECT_FLOAT_EQ(m.opacity, 0.5f);
  EXPECT_FLOAT_EQ(m.luminance.x, 2.0f);  // emissive 0.5 x strength 4
  EXPECT_FLOAT_EQ(m.luminance.y, 1.0f);
  EXPECT_FLOAT_EQ(m.ior, 1.33f);
  EXPECT_NEAR(m.diffuse.x, 0.75f, 1e-6f);     // base x (1 - metallic) x (1 - transmission)
  EXPECT_NEAR(m.refraction.x, 0.25f, 1e-6f);  // base x transmission
  EXPECT_NEAR(m.phongExponent, 2.0f / (0.25f * 0.25f) - 2.0f, 1e-3f);
  const float f0 = std::pow((1.33f - 1) / (1.33f + 1), 2.0f);
  EXPECT_NEAR(m.specular.x, f0, 1e-6f);
  ASSERT_TRUE(m.diffuseTexture.valid());
  const Texture& t = s.textures[static_cast<std::size_t>(m.diffuseTexture.texture)];
  EXPECT_EQ(t.encoded, png);
  EXPECT_EQ(t.mimeType, "image/png");
  ASSERT_TRUE(m.luminanceTexture.valid());
  const Texture& e = s.textures[static_cast<std::size_t>(m.luminanceTexture.texture)];
  EXPECT_EQ(e.path, dir_ / "tex file.png");  // URI decoded, relative to the scene file
  EXPECT_FALSE(s.warnings.empty());          // ... and reported missing
}

// A parent animated in translation (LINEAR), rotation (LINEAR), scale (STEP) and a second node
// with a CUBICSPLINE translation; a child shows the hierarchy composed.
TEST_F(SceneGltfTest, AnimationSampledAtSeveralTimes) {
  GltfBuilder b;
  addTriangle(b);
  const int t3 = b.floats({0, 1, 2}, "SCALAR", 1);
  const int lin = b.floats({0, 0, 0, 10, 0, 0, 20, 0, 0}, "VEC3", 3);
  const float h = std::sqrt(0.5f);
  const int t2 = b.floats({0, 2}, "SCALAR", 1);
  const int rot = b.floats({0, 0, 0, 1, 0, h, 0, h}, "VEC4", 4);  // 0 -> 90 deg about Y
  const int tstep = b.floats({0, 1}, "SCALAR", 1);
  const int step = b.floats({1, 1, 1, 2, 2, 2}, "VEC3", 3);
  // Cubic keys (in-tangent, value, out-tangent) at t = 0 and 1: y from 0 to 1, out-tangent 3.
  const int cub = b.floats({0, 0, 0, 0, 0, 0, 0, 3, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0}, "VEC3", 3);
  json& d = b.doc();
  d["nodes"] = json::array({{{"name", "parent"}, {"mesh", 0}, {"children", {1}}},
                            {{"name", "child"}, {"translation", {0.0, 0.0, 1.0}}},
                            {{"name", "cubic"}, {"mesh", 0}}});
  d["scenes"] = json::array({{{"nodes", {0, 2}}}});
  d["animations"] = json::array(
      {{{"name", "move"},
        {"samplers", json::array({{{"input", t3}, {"output", lin}},
                                  {{"input", t2}, {"output", rot}, {"interpolation", "LINEAR"}},
                                  {{"input", tstep}, {"output", step}, {"interpolation", "STEP"}},
                                  {{"input", tstep}, {"output", cub}, {"interpolation", "CUBICSPLINE"}}})},
        {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                  {{"sampler", 1}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                                  {{"sampler", 2}, {"target", {{"node", 0}, {"path", "scale"}}}},
                                  {{"sampler", 3}, {"target", {{"node", 2}, {"path", "translation"}}}}})}}});
  const fs::path file = write("anim.gltf", b.text());
  Result<Scene> r = loadScene(file);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();
  ASSERT_EQ(s.nodes.size(), 3u);
  ASSERT_EQ(s.animations.size(), 1u);
  EXPECT_FLOAT_EQ(s.animationDuration(), 2.0f);
  EXPECT_EQ(s.meshes.size(), 1u);  // one glTF mesh used by two nodes stays one mesh
  EXPECT_EQ(s.nodes[0].meshes, s.nodes[2].meshes);
  std::uint32_t parent = 0, child = 0, cubic = 0;
  for (std::uint32_t i = 0; i < s.nodes.size(); ++i) {
    if (s.nodes[i].name == "parent") parent = i;
    if (s.nodes[i].name == "child") child = i;
    if (s.nodes[i].name == "cubic") cubic = i;
  }

  // LINEAR translation, clamped outside the keys.
  EXPECT_FLOAT_EQ(translationOf(worldTransforms(s, -1)[parent]).x, 0.0f);
  EXPECT_FLOAT_EQ(translationOf(worldTransforms(s, 0.5f)[parent]).x, 5.0f);
  EXPECT_FLOAT_EQ(translationOf(worldTransforms(s, 1.5f)[parent]).x, 15.0f);
  EXPECT_FLOAT_EQ(translationOf(worldTransforms(s, 9)[parent]).x, 20.0f);

  // STEP scale holds the previous key until the next key's time.
  const auto scaleX = [&](float t) { return length(transformVector(worldTransforms(s, t)[parent], {1, 0, 0})); };
  EXPECT_NEAR(scaleX(0.99f), 1.0f, 1e-5f);
  EXPECT_NEAR(scaleX(1.0f), 2.0f, 1e-5f);

  // LINEAR rotation is a slerp: 45 degrees at t = 1; the child at local (0,0,1) follows,
  // rotated, scaled (2 from t = 1) and translated by the parent.
  const Mat4 w1 = worldTransforms(s, 1.0f)[child];
  const float a = 3.14159265f / 4;
  EXPECT_NEAR(translationOf(w1).x, 10.0f + 2 * std::sin(a), 1e-4f);
  EXPECT_NEAR(translationOf(w1).z, 2 * std::cos(a), 1e-4f);

  // CUBICSPLINE: Hermite with out-tangent 3 at s = 0.5: 0.125 * 3 + 0.5 * 1 = 0.875 (linear: 0.5).
  EXPECT_NEAR(translationOf(worldTransforms(s, 0.5f)[cubic]).y, 0.875f, 1e-5f);
  EXPECT_NEAR(translationOf(worldTransforms(s, 0.0f)[cubic]).y, 0.0f, 1e-6f);
  EXPECT_NEAR(translationOf(worldTransforms(s, 1.0f)[cubic]).y, 1.0f, 1e-6f);

  // Bounds follow the animation: the triangle moved by the parent at t = 2 (x + 20).
  const Bounds bb = sceneBounds(s, 2.0f);
  EXPECT_GT(bb.hi.x, 19.0f);
}

TEST_F(SceneGltfTest, SparseAccessorOverridesValues) {
  GltfBuilder b;
  addTriangle(b);
  json& d = b.doc();
  // Positions: no bufferView (zeros) plus sparse values for vertices 1 and 2.
  const std::vector<std::uint16_t> which = {1, 2};
  const std::vector<float> vals = {2, 0, 0, 0, 3, 0};
  const int iv = b.view(GltfBuilder::bytesOf(which.data(), 4));
  const int vv = b.view(GltfBuilder::bytesOf(vals.data(), 24));
  d["accessors"].push_back({{"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                            {"sparse", {{"count", 2}, {"indices", {{"bufferView", iv}, {"componentType", 5123}}},
                                        {"values", {{"bufferView", vv}}}}}});
  d["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = d["accessors"].size() - 1;
  d["nodes"] = json::array({{{"mesh", 0}}});
  Result<Scene> r = loadScene(write("sparse.gltf", b.text()));
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Bounds bb = sceneBounds(r.value(), 0);
  EXPECT_FLOAT_EQ(bb.hi.x, 2.0f);
  EXPECT_FLOAT_EQ(bb.hi.y, 3.0f);
}

TEST_F(SceneGltfTest, BinaryGlbLoads) {
  GltfBuilder b;
  addTriangle(b);
  b.doc()["nodes"] = json::array({{{"mesh", 0}}});
  json d = b.doc();
  d["asset"] = {{"version", "2.0"}};
  d["buffers"] = json::array({{{"byteLength", b.bin().size()}}});
  std::string j = d.dump();
  while (j.size() % 4) j += ' ';
  std::vector<std::uint8_t> bin = b.bin();
  while (bin.size() % 4) bin.push_back(0);
  std::string glb = "glTF";
  auto u32 = [&](std::uint32_t v) { glb.append(reinterpret_cast<const char*>(&v), 4); };
  u32(2);
  u32(static_cast<std::uint32_t>(12 + 8 + j.size() + 8 + bin.size()));
  u32(static_cast<std::uint32_t>(j.size()));
  u32(0x4E4F534A);
  glb += j;
  u32(static_cast<std::uint32_t>(bin.size()));
  u32(0x004E4942);
  glb.append(reinterpret_cast<const char*>(bin.data()), bin.size());
  // Named .bin to show the magic, not the extension, picks the glTF reader.
  Result<Scene> r = loadScene(write("triangle.bin", glb));
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r.value().meshes.at(0).triangleCount(), 1u);
}

TEST_F(SceneGltfTest, AccessorBeyondItsBufferViewFails) {
  GltfBuilder b;
  addTriangle(b);
  json& d = b.doc();
  d["accessors"][0]["byteOffset"] = 8;  // 3 x VEC3 from offset 8 needs 44 of 36 bytes
  d["nodes"] = json::array({{{"mesh", 0}}});
  const fs::path file = write("bad_accessor.gltf", b.text());
  Result<Scene> r = loadScene(file);
  expectOneLineNaming(r.status(), file, "accessor 0: reads past the end of bufferView 0");
  EXPECT_EQ(r.status().code(), StatusCode::kCorrupt);
}

TEST_F(SceneGltfTest, BufferViewBeyondBufferFails) {
  GltfBuilder b;
  addTriangle(b);
  json& d = b.doc();
  d["bufferViews"][1]["byteOffset"] = 400;
  d["nodes"] = json::array({{{"mesh", 0}}});
  const fs::path file = write("bad_view.gltf", b.text());
  expectOneLineNaming(loadScene(file).status(), file, "bufferView 1: byteOffset 400 + byteLength 6 beyond buffer 0");
}

TEST_F(SceneGltfTest, MissingBufferFileFails) {
  GltfBuilder b;
  addTriangle(b);
  json d = b.doc();
  d["asset"] = {{"version", "2.0"}};
  d["buffers"] = json::array({{{"byteLength", b.bin().size()}, {"uri", "missing.bin"}}});
  d["nodes"] = json::array({{{"mesh", 0}}});
  const fs::path file = write("nobin.gltf", d.dump());
  expectOneLineNaming(loadScene(file).status(), file, "missing.bin");
}

TEST_F(SceneGltfTest, IndexOutOfRangeFails) {
  GltfBuilder b;
  const int pos = b.floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, "VEC3", 3);
  const int idx = b.indices({0, 1, 7});
  b.doc()["meshes"] = json::array({{{"primitives", json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}})}}});
  b.doc()["nodes"] = json::array({{{"mesh", 0}}});
  const fs::path file = write("badindex.gltf", b.text());
  expectOneLineNaming(loadScene(file).status(), file, "mesh 0 primitive 0: index 7 out of range (3 vertices)");
}

TEST_F(SceneGltfTest, NodeCycleFails) {
  GltfBuilder b;
  addTriangle(b);
  b.doc()["nodes"] = json::array({{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}});
  b.doc()["scenes"] = json::array({{{"nodes", {0}}}});
  const fs::path file = write("cycle.gltf", b.text());
  expectOneLineNaming(loadScene(file).status(), file, "node 0: appears twice");
}

TEST_F(SceneGltfTest, RequiredUnknownExtensionIsUnsupported) {
  GltfBuilder b;
  addTriangle(b);
  b.doc()["nodes"] = json::array({{{"mesh", 0}}});
  b.doc()["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.doc()["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  const fs::path file = write("draco.gltf", b.text());
  const Status s = loadScene(file).status();
  expectOneLineNaming(s, file, "required extension KHR_draco_mesh_compression is not supported");
  EXPECT_EQ(s.code(), StatusCode::kUnsupported);
}

TEST_F(SceneGltfTest, PointsOnlyHasNothingToRender) {
  GltfBuilder b;
  addTriangle(b);
  b.doc()["meshes"][0]["primitives"][0]["mode"] = 0;
  b.doc()["nodes"] = json::array({{{"mesh", 0}}});
  const fs::path file = write("points.gltf", b.text());
  expectOneLineNaming(loadScene(file).status(), file, "no triangles");
}

TEST_F(SceneGltfTest, BrokenJsonAndMissingFileFail) {
  const fs::path file = write("broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  expectOneLineNaming(loadScene(file).status(), file, "");
  const fs::path none = dir_ / "none.gltf";
  const Status s = loadScene(none).status();
  expectOneLineNaming(s, none, "no such file");
  EXPECT_EQ(s.code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace slabfarm
