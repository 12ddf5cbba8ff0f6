// Fuzz target: the PSD/PSB reader (core/psd/psd_reader.h) as `inspect --verify` drives it:
// the file walked, then every channel of every layer and the composite decoded.
#include "slabfarm/psd_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slabfarm;
  Result<PsdFile> file = PsdFile::fromBytes(std::vector<uint8_t>(data, data + size), "fuzz.psd");
  if (!file.ok()) return 0;
  for (size_t layer = 0; layer < file.value().info().layers.size(); ++layer)
    for (size_t channel = 0; channel < file.value().info().layers[layer].channels.size(); ++channel)
      (void)decodePsdLayerChannel(file.value(), layer, channel);
  (void)decodePsdComposite(file.value());
  return 0;
}
