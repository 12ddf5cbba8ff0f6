// Decoding the pixels of an open PsdFile into PsdPlanes: one layer channel, one layer, or
// the composite. Errors name the file and the offset, like the walk's.
#include <new>

#include "psd_byte_cursor.h"
#include "psd_channel_decode.h"
#include "psd_layer_records.h"
#include "slabfarm/psd_reader.h"

namespace slabfarm {
namespace {

Status outOfMemory(const PsdInfo& info, const std::string& what) {
  return Status::ioError(info.source + ": out of memory decoding " + what);
}

bool decodeChannel(const PsdFile& file, const PsdLayerInfo& layer, size_t channel,
                   PsdParseState& state, PsdPlane& plane) {
  const PsdInfo& info = file.info();
  const PsdChannelInfo& ch = layer.channels[channel];
  plane.channelId = ch.id;
  plane.rect = psdChannelRect(layer, ch.id);
  plane.depth = info.depth == 1 ? 8 : info.depth;
  if (plane.rect.empty()) return true;
  PsdParseContext ctx(state, "layer record " + std::to_string(layer.index) + " channel " +
                                 std::to_string(channel) + " (id " + std::to_string(ch.id) + ")");
  PsdByteCursor data(file.bytes(), ch.offset, ch.offset + ch.length, state);
  if (ch.length < 2) {
    return data.fail("channel has no data for its " + std::to_string(plane.rect.width()) + " x " +
                     std::to_string(plane.rect.height()) + " plane");
  }
  data.skip(2, "compression");
  return decodePsdChannelPayload(data, ch.compression, info.depth, info.psb(), plane);
}

}  // namespace

float PsdPlane::normalized(size_t i) const {
  if (depth == 8) return float(u8[i]) / 255.0f;
  if (depth == 16) return float(u16[i]) / 65535.0f;
  return f32[i];
}

Result<PsdPlane> decodePsdLayerChannel(const PsdFile& file, size_t layer, size_t channel) {
  const PsdInfo& info = file.info();
  if (layer >= info.layers.size() || channel >= info.layers[layer].channels.size()) {
    return Status::invalidArgument(info.source + ": no layer record " + std::to_string(layer) +
                                   " channel " + std::to_string(channel));
  }
  try {
    PsdParseState state(info.source);
    PsdPlane plane;
    if (!decodeChannel(file, info.layers[layer], channel, state, plane)) return state.status();
    return plane;
  } catch (const std::bad_alloc&) {
    return outOfMemory(info, "layer record " + std::to_string(layer));
  }
}

Result<std::vector<PsdPlane>> decodePsdLayer(const PsdFile& file, size_t layer) {
  const PsdInfo& info = file.info();
  if (layer >= info.layers.size()) {
    return Status::invalidArgument(info.source + ": no layer record " + std::to_string(layer));
  }
  try {
    PsdParseState state(info.source);
    std::vector<PsdPlane> planes(info.layers[layer].channels.size());
    for (size_t j = 0; j < planes.size(); ++j) {
      if (!decodeChannel(file, info.layers[layer], j, state, planes[j])) return state.status();
    }
    return planes;
  } catch (const std::bad_alloc&) {
    return outOfMemory(info, "layer record " + std::to_string(layer));
  }
}

Result<std::vector<PsdPlane>> decodePsdComposite(const PsdFile& file) {
  const PsdInfo& info = file.info();
  try {
    PsdParseState state(info.source);
    PsdParseContext ctx(state, "composite image");
    PsdByteCursor c(file.bytes(), info.compositeOffset, info.fileSize, state);
    c.skip(2, "compression");
    const uint64_t rows = info.height, rowBytes = psdRowBytes(info.width, info.depth);
    const uint64_t tallRows = rows * info.channels;
    std::vector<PsdPlane> planes(info.channels);
    for (size_t k = 0; k < planes.size(); ++k) {
      planes[k].channelId = int16_t(k);
      planes[k].rect = PixelRect{0, 0, int32_t(info.width), int32_t(info.height)};
    }
    uint16_t compression = info.compositeCompression;
    if (!checkPsdChannelPayload(c, compression, info.width, tallRows, info.depth, info.psb()) ||
        !checkPsdPlaneMemory(c, info.width, info.height, info.depth, info.channels)) {
      return state.status();
    }
    if (compression == kPsdRaw || compression == kPsdRle) {
      // Channel by channel, so peak memory is the result plus one row table.
      std::vector<uint64_t> counts;
      uint64_t total = 0;
      if (compression == kPsdRle &&
          !readPsdRleCounts(c, tallRows, rowBytes, info.psb(), &counts, &total)) {
        return state.status();
      }
      for (size_t k = 0; k < planes.size(); ++k) {
        std::vector<uint8_t> scratch;
        uint8_t* out = preparePsdPlane(planes[k], info.depth, scratch);
        if (compression == kPsdRle) {
          if (!unpackPsdRleRows(c, counts.data() + k * rows, rows, rowBytes, out))
            return state.status();
        } else {
          std::span<const uint8_t> raw = c.bytes(rows * rowBytes, "raw data");
          if (!c.ok()) return state.status();
          std::copy(raw.begin(), raw.end(), out);
        }
        finishPsdPlane(planes[k], info.depth, scratch);
      }
      return planes;
    }
    // ZIP: one stream over all channels (as psd-tools reads it): decode tall, then split.
    PsdPlane tall;
    tall.rect = PixelRect{0, 0, int32_t(info.width), int32_t(tallRows)};  // <= 300000 x 56
    PsdByteCursor payload(file.bytes(), c.offset(), info.fileSize, state);
    if (!decodePsdChannelPayload(payload, compression, info.depth, info.psb(), tall)) {
      return state.status();
    }
    const size_t count = size_t(info.width) * rows;
    for (size_t k = 0; k < planes.size(); ++k) {
      auto slice = [&](const auto& from, auto& to) {
        if (!from.empty()) to.assign(from.begin() + ptrdiff_t(k * count),
                                     from.begin() + ptrdiff_t((k + 1) * count));
      };
      planes[k].depth = tall.depth;
      slice(tall.u8, planes[k].u8);
      slice(tall.u16, planes[k].u16);
      slice(tall.f32, planes[k].f32);
    }
    return planes;
  } catch (const std::bad_alloc&) {
    return outOfMemory(info, "the composite");
  }
}

}  // namespace slabfarm
