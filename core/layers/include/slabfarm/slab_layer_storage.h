// SlabLayerStorage: the sub-pixel data of every layer of a LayerRegistry over one slab — the
// spec's promise that "the host guarantees the layer's data storage for each rendered
// sub-pixel". One contiguous block per layer, rows of `width` sub-pixels, covering global
// sub-pixel rows [firstRow, firstRow + rows) (the slab plus its guard band, docs/rendering.md).
// Addressing is by global sub-pixel coordinates, so code filling a slab never needs to know
// where the slab starts. Layers without pixel data (element size 0) get no block.
//
// Ownership: owns its blocks; it copies what it needs of the registry (sizes, defaults).
// Thread contract: distinct sub-pixels may be written from different threads at once;
// reset() and construction are single-threaded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "slabfarm/layer_registry.h"

namespace slabfarm {

class SlabLayerStorage {
 public:
  // `withPixels`, when not empty, has one entry per registry layer: layers with 0 get no block
  // (the renderer resolves them per pixel as it traces, so their sub-pixels are never stored).
  SlabLayerStorage(const LayerRegistry& registry, uint32_t width, int64_t firstRow, uint32_t rows,
                   std::span<const char> withPixels = {});

  // Bytes one sub-pixel row takes over all layers: what a slab-height budget divides by.
  static size_t bytesPerRow(const LayerRegistry& registry, uint32_t width);

  uint32_t width() const { return width_; }
  int64_t firstRow() const { return firstRow_; }
  uint32_t rows() const { return rows_; }
  bool contains(uint32_t x, int64_t y) const {
    return x < width_ && y >= firstRow_ && y < firstRow_ + int64_t(rows_);
  }

  // The element of layer `index` (an index into registry.layers()) at global sub-pixel (x, y);
  // nullptr for a layer without pixel data. (x, y) must be inside: see contains().
  uint8_t* element(size_t index, uint32_t x, int64_t y) {
    Block& b = blocks_[index];
    if (!b.bytes) return nullptr;
    return b.bytes.get() + ((size_t(y - firstRow_) * width_) + x) * b.elementBytes;
  }
  const uint8_t* element(size_t index, uint32_t x, int64_t y) const {
    return const_cast<SlabLayerStorage*>(this)->element(index, x, y);
  }
  // All of layer `index`'s bytes, row-major; empty for a layer without pixel data.
  std::span<const uint8_t> layerBytes(size_t index) const {
    return {blocks_[index].bytes.get(), blocks_[index].size};
  }
  // Bytes per sub-pixel of layer `index`; 0 when it has no block.
  size_t elementBytes(size_t index) const { return blocks_[index].bytes ? blocks_[index].elementBytes : 0; }

  // Every element back to its layer's default value.
  void reset();

 private:
  struct Block {
    size_t elementBytes = 0;
    std::vector<uint8_t> pattern;  // one element holding the default
    std::unique_ptr<uint8_t[]> bytes;  // not value-initialised: reset() writes every byte once
    size_t size = 0;
  };
  uint32_t width_;
  int64_t firstRow_;
  uint32_t rows_;
  std::vector<Block> blocks_;
};

}  // namespace slabfarm
