// Real files from Debian's assimp-testmodels (/usr/share/assimp/models): every glTF 2.0 model
// loads or fails with one line; a dozen OBJ/FBX/DAE/PLY/STL/3DS files load with triangles and
// finite bounds; camera, light and texture facts of known files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "slabfarm/scene.h"

namespace slabfarm {
namespace {

namespace fs = std::filesystem;
const fs::path kModels = "/usr/share/assimp/models";

// The package is a build dependency (scripts/setup); without it these tests fail, never skip.
void requireModels() { ASSERT_TRUE(fs::is_directory(kModels / "glTF2")) << kModels << " missing: install assimp-testmodels"; }

void expectRenderable(const Scene& s, const std::string& what) {
  std::size_t triangles = 0;
  for (const Mesh& m : s.meshes) triangles += m.triangleCount();
  EXPECT_GT(triangles, 0u) << what;
  const Bounds b = sceneBounds(s, 0);
  EXPECT_FALSE(b.empty()) << what;
  EXPECT_TRUE(isFinite(b.lo) && isFinite(b.hi)) << what;
}

Result<Scene> load(const std::string& rel) { return loadScene(kModels / rel); }

std::uint32_t nodeNamed(const Scene& s, const std::string& name) {
  for (std::uint32_t i = 0; i < s.nodes.size(); ++i)
    if (s.nodes[i].name == name) return i;
  ADD_FAILURE() << "no node " << name;
  return 0;
}

TEST(SceneModelsTest, EveryGltf2ModelLoadsOrFailsWithOneLine) {
  requireModels();
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(kModels / "glTF2")) {
    const std::string ext = e.path().extension().string();
    if (e.is_regular_file() && (ext == ".gltf" || ext == ".glb")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 40u);
  int loaded = 0;
  for (const fs::path& f : files) {
    Result<Scene> r = loadScene(f);
    if (r.ok()) {
      ++loaded;
      expectRenderable(r.value(), f.string());
      std::cout << "  loaded  " << f.lexically_relative(kModels).string() << "\n";
    } else {
      const std::string m = r.status().message();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      EXPECT_EQ(m.rfind(f.string() + ": ", 0), 0u) << m;
      EXPECT_GT(m.size(), f.string().size() + 2) << m;
      std::cout << "  refused " << m.substr(kModels.string().size() + 1) << "\n";
    }
  }
  EXPECT_GE(loaded, 25);  // the valid samples; the broken ones exist to be refused
}

TEST(SceneModelsTest, KnownGltf2ModelsLoadAndKnownBadOnesFail) {
  requireModels();
  for (const char* ok : {"glTF2/BoxTextured-glTF/BoxTextured.gltf", "glTF2/BoxTextured-glTF-Binary/BoxTextured.glb",
                         "glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf",
                         "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
                         "glTF2/glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf",
                         "glTF2/simple_skin/simple_skin.gltf"}) {
    Result<Scene> r = load(ok);
    ASSERT_TRUE(r.ok()) << r.status().message();
    expectRenderable(r.value(), ok);
  }
  Result<Scene> engine = load("glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
  ASSERT_TRUE(engine.ok());
  std::size_t triangles = 0;
  for (const Mesh& m : engine.value().meshes) triangles += m.triangleCount();
  EXPECT_GT(triangles, 70000u);
  for (const char* bad : {"glTF2/IndexOutOfRange/IndexOutOfRange.gltf", "glTF2/MissingBin/BoxTextured.gltf",
                          "glTF2/RecursiveNodes/RecursiveNodes.gltf", "glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb"})
    EXPECT_FALSE(load(bad).ok()) << bad;
}

TEST(SceneModelsTest, BoxTexturedReferencesItsTextureFile) {
  requireModels();
  Result<Scene> r = load("glTF2/BoxTextured-glTF/BoxTextured.gltf");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.textures[0].path, kModels / "glTF2/BoxTextured-glTF/CesiumLogoFlat.png");
  EXPECT_TRUE(fs::exists(s.textures[0].path));
  EXPECT_FALSE(s.meshes.at(0).uvs.empty());
  // The embedded variant keeps the PNG bytes instead.
  Result<Scene> e = load("glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf");
  ASSERT_TRUE(e.ok());
  ASSERT_EQ(e.value().textures.size(), 1u);
  const std::vector<std::uint8_t>& png = e.value().textures[0].encoded;
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  EXPECT_EQ(png[2], 'N');
}

TEST(SceneModelsTest, Gltf2CamerasSample) {
  requireModels();
  Result<Scene> r = load("glTF2/cameras/Cameras.gltf");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();
  ASSERT_EQ(s.cameras.size(), 2u);
  EXPECT_EQ(s.cameras[0].projection, Projection::kPerspective);
  EXPECT_FLOAT_EQ(s.cameras[0].yfov, 0.7f);  // exact, not Assimp 5.2.5's yfov * aspect
  EXPECT_FLOAT_EQ(s.cameras[0].aspect, 1.0f);
  EXPECT_FLOAT_EQ(s.cameras[0].znear, 0.01f);
  EXPECT_FLOAT_EQ(s.cameras[0].zfar, 100.0f);
  EXPECT_EQ(s.cameras[1].projection, Projection::kOrthographic);
  EXPECT_FLOAT_EQ(s.cameras[1].xmag, 1.0f);
  EXPECT_FLOAT_EQ(s.cameras[1].ymag, 1.0f);
  const Vec3 p = translationOf(worldTransforms(s, 0)[s.cameras[0].node]);
  EXPECT_FLOAT_EQ(p.x, 0.5f);
  EXPECT_FLOAT_EQ(p.z, 3.0f);
}

TEST(SceneModelsTest, DozenAssimpFormatsLoad) {
  requireModels();
  for (const char* f : {"OBJ/spider.obj", "OBJ/box.obj", "OBJ/cube_usemtl.obj", "OBJ/WusonOBJ.obj", "FBX/box.fbx",
                        "FBX/phong_cube.fbx", "FBX/spider.fbx", "FBX/global_settings.fbx", "Collada/duck.dae",
                        "Collada/teapot_instancenodes.DAE", "PLY/cube.ply", "PLY/Wuson.ply",
                        "STL/Spider_binary.stl", "STL/triangle.stl", "3DS/fels.3ds", "glTF/TwoBoxes/TwoBoxes.gltf"}) {
    Result<Scene> r = load(f);
    ASSERT_TRUE(r.ok()) << r.status().message();
    expectRenderable(r.value(), f);
  }
}

TEST(SceneModelsTest, AssimpBadFilesFailWithOneLine) {
  requireModels();
  int refused = 0;
  for (const char* f : {"invalid/OutOfMemory.off", "invalid/empty.3ds", "invalid/empty.ase", "invalid/empty.lwo", "invalid/empty.obj",
                        "invalid/empty.off", "invalid/empty.ply", "invalid/empty.smd", "invalid/empty.x",
                        "invalid/malformed.obj", "invalid/malformed2.obj", "Collada/lights.dae"}) {
    const fs::path p = kModels / f;
    ASSERT_TRUE(fs::exists(p)) << p;
    Result<Scene> r = loadScene(p);
    if (r.ok()) continue;  // Assimp salvaged something: fine, as long as nothing crashed
    ++refused;
    EXPECT_EQ(r.status().message().find('\n'), std::string::npos) << r.status().message();
    EXPECT_EQ(r.status().message().rfind(p.string() + ": ", 0), 0u) << r.status().message();
    std::cout << "  refused " << r.status().message().substr(kModels.string().size() + 1) << "\n";
  }
  EXPECT_GE(refused, 8);
}

TEST(SceneModelsTest, OffHeaderClaimingMoreThanTheFileHoldsIsRefusedAtOnce) {
  requireModels();
  // Assimp itself spends ~15 s reserving memory for the 3.5e11 vertices this header claims.
  const fs::path p = kModels / "invalid/OutOfMemory.off";
  Result<Scene> r = loadScene(p);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), p.string() + ": OFF header declares 353535235358 vertices and 6 faces, more "
                                               "than a 309-byte file can hold");
}

// Assimp 5.2 loops for ever on a PLY header without end_header (found by the scene_assimp fuzz
// target; the input is tests/fuzz/corpus/scene_assimp/regress-ply-no-end-header).
TEST(SceneModelsTest, PlyHeaderWithoutEndHeaderIsRefusedInsteadOfHanging) {
  const fs::path dir = fs::temp_directory_path() / ("slabfarm-ply-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\n";
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  // No end_header at all; one only inside a comment, in a file Assimp knows by its magic; one
  // with more on its line.
  for (auto [name, line] : {std::pair{"no_end.ply", ""}, std::pair{"no_end.dat", "comment end_header\n"},
                            std::pair{"end_x.ply", "end_header\xe5\xe5\n"}}) {
    std::ofstream(dir / name) << header << line << body;
    Result<Scene> r = loadScene(dir / name);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_EQ(r.status().message(), (dir / name).string() +
                                        ": PLY header has no end_header line in its first 65536 bytes");
  }
  std::ofstream(dir / "good.ply") << header << "  end_header\n" << body;
  Result<Scene> good = loadScene(dir / "good.ply");
  ASSERT_TRUE(good.ok()) << good.status().message();
  EXPECT_EQ(good.value().meshes.at(0).triangleCount(), 1u);
  fs::remove_all(dir);
}

// A face line Assimp's PLY reader cannot parse becomes a face without indices, on which its
// post-processing dies (SIGBUS; found by the scene_assimp fuzz target, the input is
// tests/fuzz/corpus/scene_assimp/regress-ply-face-without-indices).
TEST(SceneModelsTest, FaceWithoutIndicesIsRefusedBeforeAssimpPostProcessing) {
  const fs::path dir = fs::temp_directory_path() / ("slabfarm-ply-face-test-" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "bad_face.ply";
  std::ofstream(file) << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                         "property float z\nelement face 2\nproperty list uint8 int32 vertex_index\nend_header\n"
                         "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n]]]]4 3 2 1 0\n";
  Result<Scene> r = loadScene(file);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), file.string() + ": mesh 0 face 1: no vertex indices");
  fs::remove_all(dir);
}

TEST(SceneModelsTest, DuckTextureCameraAndLight) {
  requireModels();
  Result<Scene> r = load("Collada/duck.dae");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();
  ASSERT_EQ(s.meshes.size(), 1u);
  const Material& m = s.materials.at(s.meshes[0].material);
  ASSERT_TRUE(m.diffuseTexture.valid());
  const Texture& t = s.textures.at(static_cast<std::size_t>(m.diffuseTexture.texture));
  EXPECT_EQ(t.path.filename(), "duckCM.tga");
  EXPECT_TRUE(fs::exists(t.path)) << t.path;
  EXPECT_EQ(s.meshes[0].uvs.size(), s.meshes[0].positions.size());
  ASSERT_EQ(s.cameras.size(), 1u);
  // Collada xfov is the full horizontal angle; Assimp 5.2.5 stores it full as well.
  EXPECT_NEAR(s.cameras[0].xfov, 0.950019f, 1e-4f);
  EXPECT_NEAR(s.cameras[0].verticalFov(1.5f), 2 * std::atan(std::tan(0.950019f / 2) / 1.5f), 1e-5f);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].type, LightType::kDirectional);
}

// Assimp reports lights at the origin of their node's space; the scene must place them through
// the node of the same name (render.md §5.3 item 2).
TEST(SceneModelsTest, FbxLightsPlacedByTheirNodes) {
  requireModels();
  Result<Scene> r = load("FBX/global_settings.fbx");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();
  ASSERT_EQ(s.lights.size(), 2u);
  const std::vector<Mat4> world = worldTransforms(s, 0);
  for (const Light& l : s.lights) {
    const std::uint32_t owner = static_cast<std::uint32_t>(s.nodes[l.node].parent);
    EXPECT_EQ(s.nodes[owner].name, l.name);
    const Vec3 a = translationOf(world[l.node]), b = translationOf(world[owner]);
    EXPECT_NEAR(length(a - b), 0.0f, 1e-4f) << l.name;
    EXPECT_GT(length(a), 0.1f) << l.name;  // not left at the origin
  }
}

// A Collada spot light: falloff_angle is the full cone, so the scene holds half of it, and the
// light sits where its node puts it, pointing down the node's -Z.
TEST(SceneModelsTest, ColladaSpotAngleIsHalvedAndPlacedByItsNode) {
  const fs::path file = fs::temp_directory_path() / ("slabfarm_scene_spot_" + std::to_string(::getpid()) + ".dae");
  std::ofstream(file) << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="meter" meter="1"/><up_axis>Y_UP</up_axis></asset>
  <library_lights><light id="spot" name="spot"><technique_common><spot>
    <color>2 2 2</color><constant_attenuation>1</constant_attenuation>
    <linear_attenuation>0</linear_attenuation><quadratic_attenuation>0</quadratic_attenuation>
    <falloff_angle>40</falloff_angle><falloff_exponent>0</falloff_exponent>
  </spot></technique_common></light></library_lights>
  <library_geometries><geometry id="tri" name="tri"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 1 0 0 0 1 0</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
      </accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene">
    <node id="tri" name="tri"><instance_geometry url="#tri"/></node>
    <node id="lamp" name="lamp"><translate>1 2 3</translate><rotate>1 0 0 -90</rotate>
      <instance_light url="#spot"/></node>
  </visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)";
  Result<Scene> r = loadScene(file);
  fs::remove(file);
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();
  ASSERT_EQ(s.lights.size(), 1u);
  const Light& l = s.lights[0];
  EXPECT_EQ(l.type, LightType::kSpot);
  EXPECT_NEAR(l.innerCone, 20.0f * 3.14159265f / 180, 1e-4f);
  EXPECT_GE(l.outerCone, l.innerCone);
  EXPECT_FLOAT_EQ(l.intensity, 2.0f);
  EXPECT_FLOAT_EQ(l.color.x, 1.0f);
  const Mat4 w = worldTransforms(s, 0)[l.node];
  const Vec3 p = translationOf(w);
  EXPECT_NEAR(p.x, 1.0f, 1e-5f);
  EXPECT_NEAR(p.y, 2.0f, 1e-5f);
  EXPECT_NEAR(p.z, 3.0f, 1e-5f);
  const Vec3 d = normalize(transformVector(w, {0, 0, -1}));  // -Z rotated -90 deg about X: down
  EXPECT_NEAR(d.y, -1.0f, 1e-4f);
}

TEST(SceneModelsTest, FbxCameraLooksDownItsNodeX) {
  requireModels();
  Result<Scene> r = load("FBX/global_settings.fbx");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Scene& s = r.value();
  ASSERT_FALSE(s.cameras.empty());
  const std::vector<Mat4> world = worldTransforms(s, 0);
  for (const Camera& c : s.cameras) {
    const std::uint32_t owner = static_cast<std::uint32_t>(s.nodes[c.node].parent);
    const Vec3 view = normalize(transformVector(world[c.node], {0, 0, -1}));
    const Vec3 nodeX = normalize(transformVector(world[owner], {1, 0, 0}));
    EXPECT_NEAR(dot(view, nodeX), 1.0f, 1e-4f) << c.name;
    EXPECT_NEAR(c.xfov, 0.857556f, 1e-4f);
  }
  (void)nodeNamed;
}

TEST(SceneModelsTest, AssimpAnimationInSeconds) {
  requireModels();
  Result<Scene> r = load("FBX/animation_with_skeleton.fbx");
  ASSERT_TRUE(r.ok()) << r.status().message();
  // 20 ticks at 24 ticks per second.
  EXPECT_NEAR(r.value().animationDuration(), 20.0f / 24.0f, 1e-3f);
}

}  // namespace
}  // namespace slabfarm
