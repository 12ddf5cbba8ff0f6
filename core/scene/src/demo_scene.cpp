// The built-in demo scene: geometry, materials, lights, fog, animation, and its three generated
// PNG textures (brick, checker, lat-long sky). Layout and layer coverage: docs/demo-scene.md.
#include "slabfarm/demo_scene.h"

#include <fstream>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "slabfarm/srgb.h"
#include "slabfarm/mesh_primitives.h"

// stb_image_write, static to this file: no symbol can clash with another copy in the process.
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>

namespace slabfarm {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kDegree = kPi / 180;

// Towards the sun: the directional light shines along the opposite direction, and the sky
// texture draws its disc here, so the mirror shows the sun where the shadows say it is.
const Vec3 kSunDirection = normalize(Vec3{-0.6f, 0.7f, 0.25f});

// Sky colours (linear). The fog takes the horizon colour so far ground fades into the sky.
constexpr Vec3 kZenith{0.10f, 0.22f, 0.55f};
constexpr Vec3 kHorizon{0.70f, 0.76f, 0.86f};
constexpr Vec3 kEarth{0.30f, 0.27f, 0.23f};

// An 8-bit RGB image being generated; colours are given linear and stored sRGB-encoded (how
// the texture system reads 8-bit images).
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  Image(int w, int h) : width(w), height(h), rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3) {}
  void set(int x, int y, Vec3 linear) {
    std::uint8_t* p = &rgb[(static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) * 3];
    for (int c = 0; c < 3; ++c)
      p[c] = static_cast<std::uint8_t>(std::lround(255 * srgbEncode(std::clamp(linear[c], 0.0f, 1.0f))));
  }
};

void appendBytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(context);
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

Texture pngTexture(const std::string& name, const Image& image) {
  Texture t;
  t.name = name;
  t.mimeType = "image/png";
  // stb fails only when out of memory; the texture would then be empty and the renderer's
  // texture system reports it (and samples white), like any unreadable texture.
  stbi_write_png_to_func(appendBytes, &t.encoded, image.width, image.height, 3, image.rgb.data(), image.width * 3);
  return t;
}

// lowbias32 (C. Wellons): a well-mixed integer hash, for per-brick colour variation.
std::uint32_t hash32(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return h;
}

// Running bond: 64 x 32 px bricks with 4 px mortar, every other course shifted by half a brick;
// 4 bricks by 8 courses, so the pattern tiles.
Image brickImage() {
  const int size = kDemoBrickTextureSize;
  Image img(size, size);
  const int brickW = size / 4, brickH = size / 8, mortar = 4;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      const int course = y / brickH;
      const int shifted = x + ((course & 1) ? brickW / 2 : 0);
      const int column = (shifted / brickW) % 4;
      const bool joint = (y % brickH) < mortar || (shifted % brickW) < mortar;
      if (joint) {
        img.set(x, y, {0.55f, 0.53f, 0.50f});
        continue;
      }
      const std::uint32_t h = hash32(static_cast<std::uint32_t>(course * 4 + column + 1));
      const float shade = 0.75f + 0.5f * static_cast<float>(h & 255) / 255.0f;    // 0.75 .. 1.25
      const float warm = 0.9f + 0.2f * static_cast<float>((h >> 8) & 255) / 255.0f;  // hue wobble
      img.set(x, y, Vec3{0.42f * warm, 0.12f, 0.06f / warm} * shade);
    }
  return img;
}

// 64 px tiles, light and dark: on the 7 m x 5 m mat each tile is a metre.
Image checkerImage() {
  Image img(kDemoCheckerWidth, kDemoCheckerHeight);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      img.set(x, y, ((x / 64 + y / 64) & 1) ? Vec3{0.08f, 0.08f, 0.09f} : Vec3{0.75f, 0.75f, 0.72f});
  return img;
}

float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// Lat-long sky in environmentUv's mapping (scene.h): gradient from the horizon to the zenith,
// earth colour below the horizon (blended over 3 degrees so the seam with the fogged ground is
// soft), and a sun disc of 2.5 degrees radius with a glow around it.
Image environmentImage() {
  Image img(kDemoEnvironmentWidth, kDemoEnvironmentHeight);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const float u = (static_cast<float>(x) + 0.5f) / static_cast<float>(img.width);
      const float v = (static_cast<float>(y) + 0.5f) / static_cast<float>(img.height);
      const float theta = 2 * kPi * (u - 0.5f), polar = kPi * v;
      const Vec3 d{std::sin(theta) * std::sin(polar), std::cos(polar), -std::cos(theta) * std::sin(polar)};
      const float elevation = kPi / 2 - polar;
      Vec3 c;
      if (elevation >= 0) {
        const float t = std::sqrt(elevation / (kPi / 2));
        c = kHorizon * (1 - t) + kZenith * t;
      } else {
        const float t = smoothstep(0, 3 * kDegree, -elevation);
        c = kHorizon * (1 - t) + kEarth * t;
      }
      const float angle = std::acos(std::clamp(dot(d, kSunDirection), -1.0f, 1.0f));
      const float glow = 0.6f * std::exp(-(angle / (6 * kDegree)) * (angle / (6 * kDegree)));
      c = c + Vec3{1.0f, 0.85f, 0.6f} * glow;
      if (angle < 2.5f * kDegree) c = {1, 1, 1};
      img.set(x, y, c);
    }
  return img;
}

// Material defaults for the demo: ambient reflects like diffuse (the importers' convention).
Material phong(const std::string& name, Vec3 diffuse, Vec3 specular, float exponent) {
  Material m;
  m.name = name;
  m.diffuse = diffuse;
  m.ambient = diffuse;
  m.specular = specular;
  m.phongExponent = exponent;
  return m;
}

Vec3 grey(float g) { return {g, g, g}; }

struct Builder {
  Scene scene;

  std::uint32_t addNode(const std::string& name, Vec3 translation, Quat rotation = {}) {
    Node n;
    n.name = name;
    n.translation = translation;
    n.rotation = rotation;
    n.objectId = static_cast<std::uint32_t>(scene.nodes.size() + 1);
    scene.nodes.push_back(n);
    const auto index = static_cast<std::uint32_t>(scene.nodes.size() - 1);
    scene.roots.push_back(index);
    return index;
  }
  // A node placed by a look direction (cameras and lights look down -Z).
  std::uint32_t addFrameNode(const std::string& name, Vec3 position, Vec3 forward) {
    Vec3 t, s;
    Quat q;
    decomposeTrs(lookAlong(position, forward, {0, 1, 0}), t, q, s);  // a rotation always decomposes
    return addNode(name, position, q);
  }
  // One object: its own mesh, material and node (so its own group ID).
  std::uint32_t addObject(const std::string& name, Mesh mesh, const Material& material, Vec3 translation,
                          Quat rotation = {}) {
    mesh.name = name;
    mesh.material = static_cast<std::uint32_t>(scene.materials.size());
    scene.materials.push_back(material);
    scene.meshes.push_back(std::move(mesh));
    const std::uint32_t node = addNode(name, translation, rotation);
    scene.nodes[node].meshes.push_back(static_cast<std::uint32_t>(scene.meshes.size() - 1));
    return node;
  }
};

// The demo's textures, in the order makeDemoScene adds them.
constexpr std::int32_t kBrick = 0, kChecker = 1, kSky = 2;

// The mat is 2 cm thick; everything stands on its top at y = 0.02.
constexpr float kFloor = 0.02f;

// The ground, the mat and the still objects on it.
void addStillObjects(Builder& b) {
  b.addObject("ground", makePlane(200, 200), phong("ground", {0.50f, 0.47f, 0.42f}, grey(0.02f), 8), {0, 0, 0});

  Material checker = phong("checker mat", grey(1), grey(0.05f), 20);
  checker.diffuseTexture.texture = kChecker;
  b.addObject("checker mat", makeBox({7, kFloor, 5}), checker, {0, kFloor / 2, 0});

  Material brick = phong("brick", grey(1), grey(0.03f), 10);
  brick.diffuseTexture.texture = kBrick;
  b.addObject("brick box", makeBox(1.3f), brick, {-2.5f, kFloor + 0.65f, -1.3f},
              quatFromAxisAngle({0, 1, 0}, 30 * kDegree));

  b.addObject("red sphere", makeUvSphere(0.6f, 32, 16), phong("red phong", {0.75f, 0.08f, 0.06f}, grey(0.7f), 30),
              {-1.3f, kFloor + 0.6f, 0.9f});

  Material mirror = phong("mirror", grey(0.03f), grey(0.9f), 400);
  mirror.reflectivity = grey(0.85f);
  b.addObject("mirror sphere", makeUvSphere(0.9f, 40, 20), mirror, {0.1f, kFloor + 0.9f, -1.2f});

  Material glass = phong("glass", grey(0), grey(0.8f), 300);
  glass.reflectivity = grey(0.04f);
  glass.refraction = {0.95f, 0.97f, 1.0f};
  glass.ior = 1.5f;
  glass.thinWalled = false;  // a closed sphere: the ray refracts in and out again
  b.addObject("glass sphere", makeUvSphere(0.6f, 40, 20), glass, {1.2f, kFloor + 0.6f, 1.2f});
}

// Two Phong-transparent panes, the blue one in front of the green one as the camera sees them,
// and the glowing lamp.
void addPanesAndLamp(Builder& b) {
  // makePlane faces +Y; a quarter turn about X stands it up facing the camera (+Z), upright.
  const Quat standUp = quatFromAxisAngle({1, 0, 0}, 90 * kDegree);
  Material blue = phong("blue pane", {0.15f, 0.35f, 0.9f}, grey(0.3f), 80);
  blue.alphaMode = AlphaMode::kBlend;
  blue.opacity = 0.4f;
  blue.twoSided = true;
  b.addObject("blue pane", makePlane(1.1f, 1.5f), blue, {2.5f, kFloor + 0.75f, 1.9f}, standUp);
  Material green = phong("green pane", {0.2f, 0.8f, 0.3f}, grey(0.3f), 80);
  green.alphaMode = AlphaMode::kBlend;
  green.opacity = 0.5f;
  green.twoSided = true;
  b.addObject("green pane", makePlane(1.1f, 1.5f), green, {2.75f, kFloor + 0.75f, 1.1f}, standUp);

  Material lamp = phong("lamp", {0.1f, 0.05f, 0.02f}, grey(0.1f), 20);
  lamp.luminance = {2.0f, 0.45f, 0.08f};  // clips to a saturated orange at 8 bits
  b.addObject("lamp", makeCylinder(0.2f, 1.8f, 32), lamp, {1.85f, kFloor + 0.9f, -1.7f});
}

// Slides along +X at 2 m/s through time 0 (frame 0): at 24 fps and shutter 0.5 it moves about
// 4 cm, a few pixels, while the shutter is open.
void addMovingSphere(Builder& b) {
  const Vec3 slideAt0{-0.3f, kFloor + 0.35f, 2.4f};
  const std::uint32_t moving = b.addObject(
      "moving sphere", makeUvSphere(0.35f, 24, 12), phong("yellow phong", {0.9f, 0.75f, 0.1f}, grey(0.4f), 40), slideAt0);
  Animation slide;
  slide.name = "slide";
  AnimChannel channel;
  channel.node = moving;
  channel.path = AnimPath::kTranslation;
  channel.interpolation = Interpolation::kLinear;
  channel.times = {-1, 1};
  channel.values = {{slideAt0.x - 2, slideAt0.y, slideAt0.z, 0}, {slideAt0.x + 2, slideAt0.y, slideAt0.z, 0}};
  slide.channels.push_back(channel);
  b.scene.animations.push_back(slide);
}

// The camera, the key spot and the sun.
void addCameraAndLights(Builder& b) {
  Camera camera;
  camera.name = "demo camera";
  camera.yfov = 38 * kDegree;
  camera.znear = 0.1f;
  const Vec3 eye{0.4f, 2.3f, 8.6f};
  camera.node = b.addFrameNode(camera.name, eye, Vec3{0.3f, 0.75f, 0} - eye);
  b.scene.cameras.push_back(camera);

  Light key;
  key.name = "key spot";
  key.type = LightType::kSpot;
  key.color = {1.0f, 0.95f, 0.88f};
  key.intensity = 65;  // cd: about 0.8 on the mat 9 m away
  key.innerCone = 22 * kDegree;
  key.outerCone = 32 * kDegree;
  const Vec3 keyAt{4.5f, 6.5f, 5.5f};
  key.node = b.addFrameNode(key.name, keyAt, Vec3{0.2f, 0.4f, 0.2f} - keyAt);
  b.scene.lights.push_back(key);

  Light sun;
  sun.name = "sun";
  sun.type = LightType::kDirectional;
  sun.color = {1.0f, 0.97f, 0.9f};
  sun.intensity = 0.45f;
  sun.node = b.addFrameNode(sun.name, {0, 10, 0}, -kSunDirection);
  b.scene.lights.push_back(sun);
}

// Ambient light, fog towards the horizon's colour, and the sky texture as the environment.
void setAtmosphere(Scene& s) {
  s.ambient = {0.09f, 0.10f, 0.13f};

  s.fog.mode = FogMode::kExponential;
  s.fog.color = kHorizon;
  s.fog.density = 0.012f;  // 7.5 % at the nearest object (6.5 m), 70 % 100 m out

  s.environment.color = {1, 1, 1};
  s.environment.intensity = 1;
  s.environment.texture = kSky;
}

}  // namespace

Scene makeDemoScene() {
  Builder b;
  b.scene.textures.push_back(pngTexture("demo brick", brickImage()));    // kBrick
  b.scene.textures.push_back(pngTexture("demo checker", checkerImage()));  // kChecker
  b.scene.textures.push_back(pngTexture("demo sky", environmentImage()));  // kSky
  addStillObjects(b);
  addPanesAndLamp(b);
  addMovingSphere(b);
  addCameraAndLights(b);
  setAtmosphere(b.scene);
  return std::move(b.scene);
}

}  // namespace slabfarm

namespace slabfarm {

Status writeDemoSceneFile(const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << kDemoSceneFileLine << "\n";
  out.close();
  if (!out) return Status::ioError(path.string() + ": cannot write");
  return Status::ok();
}

}  // namespace slabfarm
