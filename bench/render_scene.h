// The scene bench_render renders: scene B of docs/benchmarks.md "Reference measurements" — a loaded model standing on
// a ground plane, lit by one point light, seen by a camera that frames the model.
//
// The model (default assimp-testmodels' 2CylinderEngine) is loaded as it is; to it are added
// a matte ground plane 20 model radii square touching the model's lowest point, a point light
// above and in front of it (intensity chosen so the irradiance at the model's centre is about
// 1) and ambient 0.1, and, through addDefaultsWhereMissing, the default perspective camera
// (40° vertical field of view, fitted to the model's bounding sphere, seen from the front and
// a little above) with its far plane removed so the ground reaches the horizon. Most of the
// frame shows model or ground (the probe's scene B hit 82 % of its primary rays), so nearly
// every sub-pixel casts a shadow ray, as in a real shot.
// Pure apart from reading the model file; deterministic.
#pragma once

#include <filesystem>
#include <string>

#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm::bench {

// Where Debian's assimp-testmodels puts the model (its .gltf variant is Draco-compressed,
// which our glTF reader does not decode, so the binary .glb).
inline constexpr const char* kDefaultBenchModel =
    "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";

struct BenchScene {
  Scene scene;
  Bounds modelBounds;        // of the model alone, at time 0
  std::string description;   // one line: model, meshes, triangles, added pieces
};

// Scene B around `model` for an image of aspect width / height. Errors name the model file.
Result<BenchScene> makeBenchScene(const std::filesystem::path& model, float aspect);

}  // namespace slabfarm::bench
