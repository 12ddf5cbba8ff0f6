// demo_scene.h: the built-in scene is deterministic and self-contained, passes the importers'
// checks, and has what every standard layer needs — a mirror that shows other objects and the
// sky, closed refractive glass, two Phong-transparent panes one behind the other, an emitter,
// a textured object, fog, a lat-long environment whose sun matches the sun light, lights, a
// framing camera and a node moving through time 0. Its PNG textures decode (OpenImageIO, as the
// renderer reads them) to the documented sizes and contents.
#include "slabfarm/demo_scene.h"

#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <fstream>
#include <cmath>
#include <vector>

#include "scene_import.h"
#include "slabfarm/mesh_primitives.h"

namespace slabfarm {
namespace {

float maxComponent(Vec3 v) { return std::max(v.x, std::max(v.y, v.z)); }

struct Object {
  std::uint32_t node = 0;
  const Mesh* mesh = nullptr;
  const Material* material = nullptr;
  Bounds bounds;  // world space at time 0
  Vec3 centre() const { return (bounds.lo + bounds.hi) * 0.5f; }
};

// Every node with a mesh, with its world bounds at time 0.
std::vector<Object> objects(const Scene& s) {
  const std::vector<Mat4> world = worldTransforms(s, 0);
  std::vector<Object> out;
  for (std::uint32_t n = 0; n < s.nodes.size(); ++n)
    for (std::uint32_t m : s.nodes[n].meshes) {
      Object o;
      o.node = n;
      o.mesh = &s.meshes[m];
      o.material = &s.materials[o.mesh->material];
      for (Vec3 p : o.mesh->positions) o.bounds.extend(transformPoint(world[n], p));
      out.push_back(o);
    }
  return out;
}

// Whether the ray origin + t * dir, t > 0, passes through the box grown by `pad`.
bool rayHitsBox(Vec3 origin, Vec3 dir, const Bounds& b, float pad = 0) {
  float t0 = 1e-4f, t1 = 1e30f;
  for (int a = 0; a < 3; ++a) {
    const float lo = b.lo[a] - pad, hi = b.hi[a] + pad;
    if (std::fabs(dir[a]) < 1e-12f) {
      if (origin[a] < lo || origin[a] > hi) return false;
      continue;
    }
    float ta = (lo - origin[a]) / dir[a], tb = (hi - origin[a]) / dir[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

Vec3 cameraPosition(const Scene& s) { return translationOf(worldTransforms(s, 0)[s.cameras.at(0).node]); }

TEST(DemoSceneTest, DeterministicAndSelfContained) {
  const Scene a = makeDemoScene(), b = makeDemoScene();
  EXPECT_TRUE(a.source.empty());
  EXPECT_TRUE(a.warnings.empty());
  ASSERT_EQ(a.textures.size(), 3u);
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (std::size_t t = 0; t < a.textures.size(); ++t) {
    EXPECT_TRUE(a.textures[t].path.empty()) << t;
    EXPECT_FALSE(a.textures[t].encoded.empty()) << t;
    EXPECT_EQ(a.textures[t].mimeType, "image/png");
    EXPECT_EQ(a.textures[t].encoded, b.textures[t].encoded) << t;
  }
  ASSERT_EQ(a.meshes.size(), b.meshes.size());
  for (std::size_t m = 0; m < a.meshes.size(); ++m) {
    ASSERT_EQ(a.meshes[m].positions.size(), b.meshes[m].positions.size());
    for (std::size_t v = 0; v < a.meshes[m].positions.size(); ++v) {
      EXPECT_EQ(a.meshes[m].positions[v].x, b.meshes[m].positions[v].x);
      EXPECT_EQ(a.meshes[m].positions[v].y, b.meshes[m].positions[v].y);
      EXPECT_EQ(a.meshes[m].positions[v].z, b.meshes[m].positions[v].z);
    }
    EXPECT_EQ(a.meshes[m].indices, b.meshes[m].indices);
  }
}

TEST(DemoSceneTest, PassesImporterChecksWithOneNodePerObject) {
  const Scene demo = makeDemoScene();
  Scene checked = demo;
  ASSERT_TRUE(scene_import::validateScene(checked).isOk());
  std::size_t triangles = 0;
  std::vector<int> uses(demo.meshes.size(), 0);
  for (std::size_t n = 0; n < demo.nodes.size(); ++n) {
    EXPECT_EQ(demo.nodes[n].objectId, n + 1) << "group ID of node " << n;
    EXPECT_EQ(checked.nodes[n].objectId, demo.nodes[n].objectId);
    EXPECT_LE(demo.nodes[n].meshes.size(), 1u);
    for (std::uint32_t m : demo.nodes[n].meshes) ++uses[m];
  }
  for (std::size_t m = 0; m < demo.meshes.size(); ++m) {
    EXPECT_EQ(uses[m], 1) << "mesh " << m << " should be its own object";
    EXPECT_EQ(demo.meshes[m].uvs.size(), demo.meshes[m].positions.size()) << "mesh " << m << " has UVs";
    EXPECT_LT(demo.meshes[m].material, demo.materials.size());
    triangles += demo.meshes[m].triangleCount();
  }
  EXPECT_GE(demo.meshes.size(), 9u);  // several group IDs
  EXPECT_GE(triangles, 500u);         // round enough
  EXPECT_LE(triangles, 10000u);       // and cheap to render
}

TEST(DemoSceneTest, HasEveryKindOfSurface) {
  const Scene s = makeDemoScene();
  const std::vector<Object> objs = objects(s);
  const Vec3 eye = cameraPosition(s);
  const Object *mirror = nullptr, *glass = nullptr, *emitter = nullptr, *textured = nullptr, *phong = nullptr,
               *ground = nullptr;
  std::vector<const Object*> blended;
  for (const Object& o : objs) {
    const Material& m = *o.material;
    if (maxComponent(m.reflectivity) > 0.5f) mirror = &o;
    if (maxComponent(m.refraction) > 0.5f) glass = &o;
    if (maxComponent(m.luminance) > 0.5f) emitter = &o;
    if (m.diffuseTexture.valid() && m.diffuseTexture.texture != s.environment.texture) textured = &o;
    if (m.alphaMode == AlphaMode::kBlend && m.opacity > 0.05f && m.opacity < 0.95f) blended.push_back(&o);
    if (m.alphaMode == AlphaMode::kOpaque && !m.diffuseTexture.valid() && maxComponent(m.reflectivity) == 0 &&
        maxComponent(m.refraction) == 0 && maxComponent(m.luminance) == 0 && maxComponent(m.specular) > 0.2f &&
        maxComponent(m.diffuse) > 0.5f)
      phong = &o;
    if (o.bounds.hi.y <= 1e-3f && o.bounds.hi.x - o.bounds.lo.x > 50 && o.bounds.hi.z - o.bounds.lo.z > 50) ground = &o;
  }
  ASSERT_NE(ground, nullptr);
  ASSERT_NE(phong, nullptr);
  ASSERT_NE(emitter, nullptr);
  ASSERT_NE(textured, nullptr);
  EXPECT_FALSE(textured->mesh->uvs.empty());

  // Glass: refraction with a solid interior, on a closed mesh.
  ASSERT_NE(glass, nullptr);
  EXPECT_FLOAT_EQ(glass->material->ior, 1.5f);
  EXPECT_FALSE(glass->material->thinWalled);
  EXPECT_EQ(glass->material->alphaMode, AlphaMode::kOpaque);
  EXPECT_TRUE(isClosedMesh(*glass->mesh));

  // Two Phong-transparent surfaces, the far one behind the near one as the camera sees them.
  ASSERT_GE(blended.size(), 2u);
  std::sort(blended.begin(), blended.end(),
            [&](const Object* a, const Object* b) { return length(a->centre() - eye) < length(b->centre() - eye); });
  EXPECT_TRUE(rayHitsBox(eye, blended[0]->centre() - eye, blended[1]->bounds, 0.01f))
      << "the second transparent surface is not behind the first";

  // The mirror: its top reflects camera rays into the open sky (refl_bm), and some of its
  // visible points reflect another object (traced reflection; ground and mat do not count).
  ASSERT_NE(mirror, nullptr);
  const Vec3 c = mirror->centre();
  const float r = (mirror->bounds.hi.y - mirror->bounds.lo.y) / 2;
  bool seesSky = false, seesObject = false;
  const Vec3 toEye = normalize(eye - c);
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j) {
      const Vec3 n = normalize(toEye + Vec3{0.25f * static_cast<float>(i), 0.25f * static_cast<float>(j), 0});
      const Vec3 p = c + n * r;
      if (dot(n, eye - p) <= 0) continue;  // not visible
      const Vec3 d = normalize(p - eye);
      const Vec3 reflected = d - n * (2 * dot(d, n));
      bool hitsSomething = false;
      for (const Object& o : objs) {
        if (&o == mirror || !rayHitsBox(p, reflected, o.bounds)) continue;
        hitsSomething = true;
        if (&o != ground && o.bounds.hi.y - o.bounds.lo.y > 0.1f) seesObject = true;
      }
      if (!hitsSomething && reflected.y > 0) seesSky = true;
    }
  EXPECT_TRUE(seesSky) << "no mirror reflection escapes to the environment";
  EXPECT_TRUE(seesObject) << "the mirror reflects no other object";
}

TEST(DemoSceneTest, CameraFramesEveryObjectAndLightsReachIt) {
  const Scene s = makeDemoScene();
  ASSERT_EQ(s.cameras.size(), 1u);
  const Camera& cam = s.cameras[0];
  EXPECT_EQ(cam.projection, Projection::kPerspective);
  const std::vector<Mat4> world = worldTransforms(s, 0);
  const Mat4 view = inverseAffine(world[cam.node]);
  const float aspect = 16.0f / 9.0f;
  const float tanV = std::tan(cam.verticalFov(aspect) / 2), tanH = tanV * aspect;
  for (const Object& o : objects(s)) {
    if (o.bounds.hi.x - o.bounds.lo.x > 50) continue;  // the ground reaches past the frame
    const Vec3 p = transformPoint(view, o.centre());
    ASSERT_LT(p.z, -cam.znear) << o.mesh->name << " is behind the camera";
    EXPECT_LT(std::fabs(p.x / (-p.z * tanH)), 0.95f) << o.mesh->name << " is out of frame";
    EXPECT_LT(std::fabs(p.y / (-p.z * tanV)), 0.95f) << o.mesh->name << " is out of frame";
  }

  // A spot or point key light and a directional one, both from above; ambient fill.
  bool local = false, directional = false;
  for (const Light& l : s.lights) {
    EXPECT_GT(l.intensity * maxComponent(l.color), 0.0f) << l.name;
    const Mat4& m = world[l.node];
    const Vec3 along = normalize(transformVector(m, {0, 0, -1}));
    EXPECT_LT(along.y, -0.3f) << l.name << " does not shine down";
    if (l.type == LightType::kDirectional) directional = true;
    if (l.type == LightType::kSpot || l.type == LightType::kPoint) {
      local = true;
      const Vec3 pos = translationOf(m);
      // The middle of the set is inside the cone, lit at a sensible level (no 1/pi: shading.md).
      const Vec3 toCentre = Vec3{0, 0.5f, 0} - pos;
      if (l.type == LightType::kSpot) {
        EXPECT_LT(std::acos(dot(normalize(toCentre), along)), l.innerCone) << l.name;
      }
      const float lit = l.intensity / dot(toCentre, toCentre);
      EXPECT_GT(lit, 0.3f) << l.name;
      EXPECT_LT(lit, 1.5f) << l.name;
    }
  }
  EXPECT_TRUE(local);
  EXPECT_TRUE(directional);
  EXPECT_GT(maxComponent(s.ambient), 0.0f);
}

TEST(DemoSceneTest, FogIsLightNearAndThickFar) {
  const Scene s = makeDemoScene();
  EXPECT_EQ(s.fog.mode, FogMode::kExponential);
  EXPECT_GT(s.fog.density, 0.0f);
  const Vec3 eye = cameraPosition(s);
  float nearest = 1e30f;
  for (const Object& o : objects(s))
    if (o.bounds.hi.x - o.bounds.lo.x < 50) nearest = std::min(nearest, length(o.centre() - eye));
  EXPECT_GT(fogFactor(s.fog, nearest), 0.05f);  // visible in the fog layer
  EXPECT_LT(fogFactor(s.fog, nearest), 0.2f);   // near objects stay clear
  EXPECT_GT(fogFactor(s.fog, 100), 0.5f);       // the far ground fades out
}

TEST(DemoSceneTest, OneNodeSlidesThroughTimeZero) {
  const Scene s = makeDemoScene();
  ASSERT_FALSE(s.animations.empty());
  const float dt = 0.01f;
  const std::vector<Mat4> before = worldTransforms(s, -dt), at = worldTransforms(s, 0), after = worldTransforms(s, dt);
  int moving = 0;
  for (std::size_t n = 0; n < s.nodes.size(); ++n) {
    const Vec3 step = translationOf(after[n]) - translationOf(before[n]);
    if (length(step) == 0) continue;
    ++moving;
    EXPECT_FALSE(s.nodes[n].meshes.empty()) << "the moving node is an object";
    const float speed = length(step) / (2 * dt);
    EXPECT_GT(speed, 1.0f);  // a few pixels at 24 fps, shutter 0.5
    EXPECT_LT(speed, 3.0f);
    // At time 0 the node is where its static transform puts it (the middle of its slide).
    const Vec3 p0 = translationOf(at[n]);
    EXPECT_NEAR(p0.x, s.nodes[n].translation.x, 1e-5f);
    EXPECT_NEAR(p0.y, s.nodes[n].translation.y, 1e-5f);
    EXPECT_NEAR(p0.z, s.nodes[n].translation.z, 1e-5f);
  }
  EXPECT_EQ(moving, 1);
}

struct Decoded {
  int width = 0, height = 0, channels = 0;
  std::vector<unsigned char> pixels;
  const unsigned char* at(int x, int y) const {
    return &pixels[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) *
                   static_cast<std::size_t>(channels)];
  }
};

Decoded decodePng(const Texture& t) {
  Decoded d;
  OIIO::Filesystem::IOMemReader reader(t.encoded.data(), t.encoded.size());
  auto in = OIIO::ImageInput::open(t.name + ".png", nullptr, &reader);
  if (!in) {
    ADD_FAILURE() << t.name << ": " << OIIO::geterror();
    return d;
  }
  const OIIO::ImageSpec& spec = in->spec();
  d.width = spec.width;
  d.height = spec.height;
  d.channels = spec.nchannels;
  d.pixels.resize(static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height) *
                  static_cast<std::size_t>(d.channels));
  EXPECT_EQ(in->format_name(), std::string("png"));
  EXPECT_TRUE(in->read_image(0, 0, 0, d.channels, OIIO::TypeDesc::UINT8, d.pixels.data())) << in->geterror();
  return d;
}

TEST(DemoSceneTest, TexturesDecodeToTheirSizesAndPatterns) {
  const Scene s = makeDemoScene();
  ASSERT_EQ(s.textures.size(), 3u);

  const Decoded brick = decodePng(s.textures[0]);
  EXPECT_EQ(brick.width, kDemoBrickTextureSize);
  EXPECT_EQ(brick.height, kDemoBrickTextureSize);
  ASSERT_EQ(brick.channels, 3);
  const unsigned char* mortar = brick.at(1, 1);
  const unsigned char* clay = brick.at(30, 16);
  EXPECT_LT(std::abs(mortar[0] - mortar[2]), 30);      // grey
  EXPECT_GT(clay[0], clay[1] + 60);                     // red
  EXPECT_GT(clay[0], clay[2] + 60);

  const Decoded checker = decodePng(s.textures[1]);
  EXPECT_EQ(checker.width, kDemoCheckerWidth);
  EXPECT_EQ(checker.height, kDemoCheckerHeight);
  ASSERT_EQ(checker.channels, 3);
  EXPECT_GT(checker.at(10, 10)[0], 200);
  EXPECT_LT(checker.at(74, 10)[0], 100);
  EXPECT_LT(checker.at(10, 74)[0], 100);
  EXPECT_GT(checker.at(74, 74)[0], 200);

  // The sky: environment.texture, blue at the zenith, earth below the horizon, and the sun disc
  // (the only pure white) where environmentUv puts the direction towards the sun light.
  ASSERT_EQ(s.environment.texture, 2);
  EXPECT_GT(s.environment.intensity * maxComponent(s.environment.color), 0.5f);
  const Decoded sky = decodePng(s.textures[2]);
  EXPECT_EQ(sky.width, kDemoEnvironmentWidth);
  EXPECT_EQ(sky.height, kDemoEnvironmentHeight);
  EXPECT_EQ(sky.width, 2 * sky.height);
  ASSERT_EQ(sky.channels, 3);
  EXPECT_GT(sky.at(100, 0)[2], sky.at(100, 0)[0] + 60);
  EXPECT_GT(sky.at(100, sky.height - 1)[0], sky.at(100, sky.height - 1)[2]);
  double sx = 0, sy = 0;
  int white = 0;
  for (int y = 0; y < sky.height; ++y)
    for (int x = 0; x < sky.width; ++x) {
      const unsigned char* p = sky.at(x, y);
      if (p[0] == 255 && p[1] == 255 && p[2] == 255) {
        sx += x + 0.5;
        sy += y + 0.5;
        ++white;
      }
    }
  ASSERT_GT(white, 4);
  const Light* sun = nullptr;
  for (const Light& l : s.lights)
    if (l.type == LightType::kDirectional) sun = &l;
  ASSERT_NE(sun, nullptr);
  const Vec3 towardsSun = normalize(transformVector(worldTransforms(s, 0)[sun->node], {0, 0, 1}));
  const Vec2 uv = environmentUv(towardsSun);
  EXPECT_NEAR(sx / white, uv.x * sky.width, 1.5);
  EXPECT_NEAR(sy / white, uv.y * sky.height, 1.5);
  EXPECT_GT(towardsSun.y, 0.3f);  // the sun is up
}

}  // namespace
}  // namespace slabfarm

namespace slabfarm {
namespace {

// A .sfdemo file loads as the built-in demo (how a demo job travels to a farm's workers); any
// other first line is refused naming the file.
TEST(DemoSceneFileTest, LoadsAsTheBuiltInDemo) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "demo_scene_file_test";
  std::filesystem::create_directories(dir);
  ASSERT_TRUE(writeDemoSceneFile(dir / "demo.sfdemo").isOk());
  Result<Scene> loaded = loadScene(dir / "demo.sfdemo");
  ASSERT_TRUE(loaded.ok()) << loaded.status().message();
  const Scene built = makeDemoScene();
  EXPECT_EQ(loaded.value().meshes.size(), built.meshes.size());
  EXPECT_EQ(loaded.value().nodes.size(), built.nodes.size());
  ASSERT_EQ(loaded.value().meshes[0].positions.size(), built.meshes[0].positions.size());
  EXPECT_EQ(loaded.value().meshes[0].positions[0].x, built.meshes[0].positions[0].x);
  { std::ofstream(dir / "other.sfdemo") << "something else\n"; }
  Result<Scene> bad = loadScene(dir / "other.sfdemo");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("other.sfdemo"), std::string::npos) << bad.status().message();
}

}  // namespace
}  // namespace slabfarm
