// SlabLayerStorage (see slab_layer_storage.h).
#include "slabfarm/slab_layer_storage.h"

#include <algorithm>
#include <cstring>

namespace slabfarm {

SlabLayerStorage::SlabLayerStorage(const LayerRegistry& registry, uint32_t width, int64_t firstRow,
                                   uint32_t rows, std::span<const char> withPixels)
    : width_(width), firstRow_(firstRow), rows_(rows) {
  blocks_.resize(registry.layers().size());
  for (size_t i = 0; i < blocks_.size(); ++i) {
    const RegisteredLayer& layer = registry.layers()[i];
    Block& b = blocks_[i];
    b.elementBytes = layer.elementBytes;
    if (b.elementBytes == 0 || (!withPixels.empty() && !withPixels[i])) continue;
    b.pattern.assign(b.elementBytes, 0);
    std::memcpy(b.pattern.data(), layer.description.defaultValue.data(),
                std::min(b.elementBytes, kLayerDefaultBytes));
    b.size = size_t(width) * rows * b.elementBytes;
    if (b.size > 0) b.bytes.reset(new uint8_t[b.size]);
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
    if (!b.bytes) continue;
    const bool allZero = std::all_of(b.pattern.begin(), b.pattern.end(), [](uint8_t v) { return v == 0; });
    if (allZero) {
      std::memset(b.bytes.get(), 0, b.size);
      continue;
    }
    // Double the filled prefix each step: a few large copies instead of one per element.
    std::memcpy(b.bytes.get(), b.pattern.data(), b.elementBytes);
    size_t filled = b.elementBytes;
    while (filled < b.size) {
      const size_t n = std::min(filled, b.size - filled);
      std::memcpy(b.bytes.get() + filled, b.bytes.get(), n);
      filled += n;
    }
  }
}

}  // namespace slabfarm
