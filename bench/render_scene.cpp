// Scene B of docs/benchmarks.md "Reference measurements": the model, a ground plane, one point light, a framing camera.
#include "render_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "slabfarm/math.h"
#include "slabfarm/mesh_primitives.h"

namespace slabfarm::bench {

Result<BenchScene> makeBenchScene(const std::filesystem::path& model, float aspect) {
  Result<Scene> loaded = loadScene(model);
  if (!loaded.ok()) return loaded.status();
  BenchScene out;
  out.scene = std::move(loaded).value();
  Scene& scene = out.scene;
  const size_t modelMeshes = scene.meshes.size();
  size_t modelTriangles = 0;
  for (const Node& n : scene.nodes)
    for (uint32_t m : n.meshes) modelTriangles += scene.meshes[m].triangleCount();

  out.modelBounds = sceneBounds(scene, 0);
  if (out.modelBounds.empty()) return Status::invalidArgument(model.string() + ": no visible triangle at time 0");
  const Bounds& b = out.modelBounds;
  const Vec3 centre = (b.lo + b.hi) * 0.5f;
  const float radius = std::max(length(b.hi - b.lo) * 0.5f, 1e-3f);

  // The model's own lights and cameras would change what is measured: scene B has exactly one
  // light and the fitted camera.
  scene.lights.clear();
  scene.cameras.clear();

  // One point light above, in front of and left of the model. glTF point lights fall off with
  // the inverse square, so intensity = distance^2 gives irradiance 1 at the centre.
  const Vec3 lightOffset = Vec3{-0.5f, 2.5f, 1.0f} * radius;
  Light light;
  light.name = "bench point light";
  light.type = LightType::kPoint;
  light.intensity = dot(lightOffset, lightOffset);
  light.node = addRootNode(scene, light.name, trsMatrix(centre + lightOffset, Quat{}, {1, 1, 1}));
  scene.lights.push_back(light);
  scene.ambient = {0.1f, 0.1f, 0.1f};

  // The default camera, framed on the model alone (the ground is added afterwards); its far
  // plane would cut the ground off, so the camera sees to infinity.
  addDefaultsWhereMissing(scene, aspect);
  if (scene.cameras.empty()) return Status::invalidArgument(model.string() + ": no camera could be added");
  scene.cameras.front().zfar = std::numeric_limits<float>::infinity();
  scene.cameras.front().name = "bench camera";

  // The ground: a matte grey plane touching the model's lowest point, 20 radii square.
  Material ground;
  ground.name = "bench ground";
  ground.diffuse = {0.55f, 0.55f, 0.5f};
  ground.specular = {0.02f, 0.02f, 0.02f};
  ground.ambient = ground.diffuse;
  scene.materials.push_back(ground);
  Mesh plane = makePlane(20 * radius, 20 * radius, 0);
  plane.name = "bench ground";
  plane.material = static_cast<uint32_t>(scene.materials.size() - 1);
  scene.meshes.push_back(std::move(plane));
  const uint32_t groundNode =
      addRootNode(scene, "bench ground", trsMatrix({centre.x, b.lo.y, centre.z}, Quat{}, {1, 1, 1}));
  scene.nodes[groundNode].meshes.push_back(static_cast<uint32_t>(scene.meshes.size() - 1));

  out.description = model.filename().string() + ": " + std::to_string(modelMeshes) + " meshes, " +
                    std::to_string(modelTriangles) + " triangles instanced; + ground plane (2 triangles), " +
                    "1 point light, ambient 0.1, fitted camera";
  return out;
}

}  // namespace slabfarm::bench
