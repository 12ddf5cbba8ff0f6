// Fuzz target: the OBJ importer through loadScene on a .obj file: Assimp's parser (Debian's,
// not instrumented: only its crashes show) and our conversion of what it returns (instrumented).
#include "fuzz_scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  slabfarm::fuzz::loadSceneBytes(data, size, "obj");
  return 0;
}
