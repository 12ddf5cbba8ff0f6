# slabfarm_scene: the scene model and its importers (glTF 2.0 through tinygltf, compiled in
# from Debian's header; every other format through Assimp), mesh primitives, the built-in demo
# scene, and textures (OpenImageIO's TextureSystem).
# May use: base.
slabfarm_library(scene
  USES base
  PRIVATE_LIBS assimp::assimp nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
target_include_directories(slabfarm_scene SYSTEM PRIVATE ${SLABFARM_TINYGLTF_INCLUDE_DIR})
