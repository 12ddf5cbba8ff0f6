// Fuzz target: the glTF importer (tinygltf, compiled into core/scene and so instrumented, and
// our conversion to the scene model) through loadScene on a .gltf file; a file that starts with
// the binary magic is read as .glb whatever its name, so both forms are reached. Seeds embed
// their buffers as data: URIs (a scratch folder holds no other file).
#include "fuzz_scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  slabfarm::fuzz::loadSceneBytes(data, size, "gltf");
  return 0;
}
