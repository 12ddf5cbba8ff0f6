// SlabLayerStorage (see slab_layer_storage.h).
#include "slabfarm/slab_layer_storage.h"

#include <algorithm>
#include <cstring>

namespace slabfarm {

SlabLayerStorage::SlabLayerStorage(const LayerRegistry& registry, uint32_t width, int64_t firstRow,
                                   uint32_t rows)
    : width_(width), firstRow_(firstRow), rows_(rows) {
  blocks_.resize(registry.layers().size());
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const RegisteredLayer& layer = registry.layers()[i];
    Block& b = blocks_[i];
    b.elementBytes = layer.elementBytes;
    if (b.elementBytes == 0) continue;
    b.pattern.assign(b.elementBytes, 0);
    std::memcpy(b.pattern.data(), layer.description.defaultValue.data(),
                std::min(b.elementBytes, kLayerDefaultBytes));
    b.bytes.resize(size_t(width) * rows * b.elementBytes);
  }
  reset();
}

size_t SlabLayerStorage::bytesPerRow(const LayerRegistry& registry, uint32_t width) {
  size_t bytes = 0;
  for (const RegisteredLayer& layer : registry.layers()) bytes += layer.elementBytes * width;
  return bytes;
}

void SlabLayerStorage::reset() {
  for (Block& b : blocks_) {
    if (b.elementBytes == 0 || b.bytes.empty()) continue;
    const bool allZero = std::all_of(b.pattern.begin(), b.pattern.end(), [](uint8_t v) { return v == 0; });
    if (allZero) {
      std::memset(b.bytes.data(), 0, b.bytes.size());
      continue;
    }
    // Double the filled prefix each step: a few large copies instead of one per element.
    std::memcpy(b.bytes.data(), b.pattern.data(), b.elementBytes);
    size_t filled = b.elementBytes;
    while (filled < b.bytes.size()) {
      const size_t n = std::min(filled, b.bytes.size() - filled);
      std::memcpy(b.bytes.data() + filled, b.bytes.data(), n);
      filled += n;
    }
  }
}

}  // namespace slabfarm
