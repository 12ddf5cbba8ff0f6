// Private to the scene importers (scene.cpp, scene_gltf.cpp, scene_assimp.cpp): the two format
// back ends and the checks and helpers they share. Pure functions; no state.
#pragma once

#include <filesystem>
#include <string>

#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm::scene_import {

// Back ends. Messages are "<reason>" only; loadScene prefixes the file name.
Result<Scene> importGltf(const std::filesystem::path& file);
Result<Scene> importAssimp(const std::filesystem::path& file);

// Final checks every importer's output passes before loadScene returns it: index ranges, finite
// positions, an acyclic node tree, normals present, at least one triangle; fills objectId.
Status validateScene(Scene& scene);

// Replaces `mesh` by one with a vertex per triangle corner and the face normal on each (glTF's rule
// for primitives without NORMAL). Degenerate triangles get +Z so nothing is NaN.
void makeFlatNormals(Mesh& mesh);
// Unit-length normals; zero or non-finite ones are replaced by +Z.
void sanitizeNormals(Mesh& mesh);

// The glTF metallic-roughness model folded into EIAS Phong terms (docs/scene-import.md §2).
struct PbrInput {
  Vec3 baseColor{1, 1, 1};
  float alpha = 1;
  float metallic = 1;
  float roughness = 1;
  Vec3 emissive{0, 0, 0};  // emissive factor * emissive strength
  float transmission = 0;
  float ior = 1.5f;
};
void applyMetallicRoughness(const PbrInput& in, Material& out);
// Phong exponent equivalent to a GGX roughness: n = 2 / alpha^2 - 2, alpha = roughness^2, kept
// in [1, 10000].
float phongExponentFromRoughness(float roughness);

}  // namespace slabfarm::scene_import
