// Fuzz target: decodeManifest (farm/bundle_manifest.h), which the master runs on a client's
// manifest and a worker on the one it fetches. Checked beyond "no crash": a manifest that
// decodes encodes back to exactly the input (the encoding is canonical: its SHA-256 is the
// manifest's address), and its archive size is computed without overflow (UBSan).
#include <cstdlib>
#include <cstring>

#include "slabfarm/bundle_manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slabfarm;
  Result<BundleManifest> manifest = decodeManifest(std::span<const uint8_t>(data, size));
  if (!manifest.ok()) return 0;
  const std::vector<uint8_t> again = encodeManifest(manifest.value());
  if (again.size() != size || std::memcmp(again.data(), data, size) != 0) std::abort();
  (void)manifestArchiveSize(manifest.value());
  return 0;
}
