// Fuzz target: a scene bundle as a worker receives it (farm/scene_bundle.h): readBundleIndex,
// then, when the index holds, unpackSceneBundle into a scratch folder (its hash taken of the
// input, so the unpack's own checks and writes run), emptied after each input.
#include <unistd.h>

#include <filesystem>

#include "slabfarm/scene_bundle.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slabfarm;
  static const std::filesystem::path scratch =
      std::filesystem::temp_directory_path() / ("slabfarm-fuzz-bundle-" + std::to_string(getpid()));
  const std::span<const uint8_t> bytes(data, size);
  if (!readBundleIndex(bytes).ok()) return 0;
  std::error_code ignored;
  std::filesystem::remove_all(scratch, ignored);
  (void)unpackSceneBundle(bytes, sha256Of(bytes), scratch / "unpacked");
  std::filesystem::remove_all(scratch, ignored);
  return 0;
}
