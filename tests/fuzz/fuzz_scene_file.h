// The scene loaders' entry point is loadScene(path) (core/scene/scene.h): a fuzz input is
// written to a file of the given extension in a scratch folder of this process and loaded
// from there, as a worker loads a bundle's scene. Test-only.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "slabfarm/scene.h"

namespace slabfarm::fuzz {

inline void loadSceneBytes(const uint8_t* data, size_t size, const std::string& extension) {
  static const std::filesystem::path scratch = [] {
    std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("slabfarm-fuzz-scene-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    return dir;
  }();
  const std::filesystem::path file = scratch / ("scene." + extension);
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    if (!out) std::abort();  // the scratch folder itself failed: not a finding
  }
  (void)loadScene(file);
}

}  // namespace slabfarm::fuzz
