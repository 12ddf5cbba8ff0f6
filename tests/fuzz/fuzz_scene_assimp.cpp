// Fuzz target: Assimp's other importers through loadScene. The input's first byte picks the
// file's extension (kFormats), the rest is the file. As for OBJ, Assimp itself is Debian's
// build (not instrumented); our conversion of its scenes is.
#include <array>
#include <string>

#include "fuzz_scene_file.h"

namespace {
constexpr std::array<const char*, 8> kFormats = {"ply", "stl", "off", "dae", "3ds", "fbx", "x", "ase"};
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  slabfarm::fuzz::loadSceneBytes(data + 1, size - 1, kFormats[data[0] % kFormats.size()]);
  return 0;
}
