// ChannelData factories and the group helper of psd_document.h.
#include "slabfarm/psd_document.h"

#include <cstring>
#include <string>
#include <utility>

namespace slabfarm {

Status EncodedRows::readBytes(uint64_t offset, uint8_t* out, size_t size) const {
  if (offset > byteCount() || size > byteCount() - offset)
    return Status::corrupt("encoded rows: bytes " + std::to_string(offset) + "+" + std::to_string(size) + " of " +
                           std::to_string(byteCount()));
  if (source) return source->read(sourceOffset + offset, out, size);
  if (size > 0) std::memcpy(out, bytes.data() + offset, size);
  return Status::ok();
}

ChannelData ChannelData::constant(float value) {
  ChannelData d;
  d.kind_ = Kind::kConstant;
  d.constant_ = value;
  return d;
}

ChannelData ChannelData::plane(const void* samples, size_t strideSamples) {
  ChannelData d;
  d.kind_ = Kind::kPlane;
  d.plane_ = samples;
  d.stride_ = strideSamples;
  return d;
}

ChannelData ChannelData::encoded(std::vector<EncodedRows> blocks) {
  ChannelData d;
  d.kind_ = Kind::kEncoded;
  d.blocks_ = std::move(blocks);
  return d;
}

PsdLayer PsdLayer::group(std::string name, std::vector<PsdLayer> children, uint32_t blendKey) {
  PsdLayer g;
  g.name = std::move(name);
  g.isGroup = true;
  g.blendKey = blendKey;
  g.children = std::move(children);
  return g;
}

}  // namespace slabfarm
