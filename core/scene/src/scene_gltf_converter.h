// Private to the glTF importer: GltfConverter turns a tinygltf Model (already parsed, nothing
// checked) into a Scene — materials and textures (scene_gltf_materials.cpp), triangle meshes
// (scene_gltf_meshes.cpp), the node tree with its cameras and lights (scene_gltf_nodes.cpp),
// animation (scene_gltf_animation.cpp) and our scene extras (scene_gltf_extras.cpp); run() in
// scene_gltf_converter.cpp puts them in order. Every index from the file is checked before use;
// errors are "<what>: <reason>" ("mesh 2 primitive 0: no POSITION attribute").
//
// Ownership: borrows the Model (it must outlive the converter) and builds its own Scene, which
// run() hands out. Thread contract: one thread; run() once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "scene_import.h"
#include "scene_tinygltf.h"
#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm::scene_import {

// Whether we honour extension `name`; a file requiring any other one is refused.
bool gltfExtensionSupported(const std::string& name);

// obj[key] as a number, or `fallback` when obj is no object, lacks it or it is no number.
double gltfNumber(const tinygltf::Value& obj, const char* key, double fallback);
// The first three numbers of `v`, or `fallback` when it has fewer.
Vec3 gltfVec3(const std::vector<double>& v, Vec3 fallback);

class GltfConverter {
 public:
  GltfConverter(const tinygltf::Model& model, std::filesystem::path dir) : m_(model), dir_(std::move(dir)) {}

  Result<Scene> run();

 private:
  void warn(const std::string& w);  // once per distinct text

  // Materials and textures.
  Status convertMaterials();
  Status convertMaterial(std::size_t index, Material& out);
  PbrInput pbrInput(const tinygltf::Material& g, const std::string& who);
  Status applySpecularGlossiness(const std::string& who, const tinygltf::Value& sg, Material& out);
  Status textureRef(const std::string& who, int textureIndex, int texCoord, TextureRef& out);
  Result<Texture> textureOf(int image);
  std::uint32_t defaultMaterial();

  // Meshes.
  Result<std::vector<std::uint32_t>> meshInstances(int index);
  Status convertPrimitive(std::size_t meshIndex, std::size_t primIndex, Mesh& out, bool& skipped);
  Status readVertices(const tinygltf::Primitive& p, const std::string& who, Mesh& out);
  Status readTriangles(const tinygltf::Primitive& p, int mode, const std::string& who, Mesh& out);

  // Nodes, cameras, lights.
  Status convertNodes();
  Result<std::vector<int>> rootNodes() const;
  Status convertNode(int gi, std::int32_t parent, std::vector<std::pair<int, std::int32_t>>& stack);
  Status setLocal(const tinygltf::Node& g, const std::string& who, Node& n);
  Status addCamera(const tinygltf::Node& g, const std::string& who, std::uint32_t node);
  Status addLight(const tinygltf::Value& ext, const std::string& who, std::uint32_t node);

  // Animation and our scene extras.
  Status convertAnimations();
  Status convertChannel(const tinygltf::Animation& ga, std::size_t c, const std::string& who, Animation& anim);
  Status readKeys(const tinygltf::AnimationSampler& s, const std::string& cwho, AnimChannel& out);
  Status convertSceneExtras();

  const tinygltf::Model& m_;
  std::filesystem::path dir_;
  Scene scene_;
  std::map<int, std::int32_t> imageToTexture_;
  std::map<int, std::vector<std::uint32_t>> meshMap_;
  std::vector<std::int32_t> nodeMap_;  // glTF node -> scene node, -1 when not in the scene
  std::int32_t defaultMaterial_ = -1;
};

}  // namespace slabfarm::scene_import
