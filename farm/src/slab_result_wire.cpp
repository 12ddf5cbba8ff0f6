// The slab-result layout, both ways (slabfarm/slab_result_wire.h).
#include "slabfarm/slab_result_wire.h"

#include <algorithm>
#include <atomic>
#include <limits>
#include <numeric>
#include <optional>
#include <memory>
#include <utility>

#include "slabfarm/relative_name.h"
#include "slabfarm/text.h"

namespace slabfarm {
namespace {

// ---- encoding (the worker)

// A frame owning the vector's buffer: ZeroMQ calls the free function when it has sent it, on
// its I/O thread. ZeroMQ orders that call after the send through lock-free pipes of its own,
// which ThreadSanitizer cannot see; the release/acquire pair on `handedOver` states the same
// order where it can (docs/testing.md).
struct OwnedBytes {
  std::vector<uint8_t> bytes;
  std::atomic<bool> handedOver{false};
};

// The end of the PackBits row at p, which decodes to exactly rowBytes bytes, within [p, end);
// nullptr when it is not exactly that (cut short, or a run past the row's end).
const uint8_t* packBitsRowEnd(const uint8_t* p, const uint8_t* end, uint64_t rowBytes) {
  uint64_t out = 0;
  while (out < rowBytes) {
    if (p == end) return nullptr;
    const int n = int(int8_t(*p++));
    if (n >= 0) {  // n + 1 literal bytes
      if (uint64_t(end - p) < uint64_t(n) + 1) return nullptr;
      p += n + 1;
      out += uint64_t(n) + 1;
    } else if (n != -128) {  // one byte, 1 - n times
      if (p == end) return nullptr;
      ++p;
      out += uint64_t(1 - n);
    }
  }
  return out == rowBytes ? p : nullptr;
}

// The decoded size of every row when the rows are PackBits rows that all decode to one size
// and walking them finds exactly their lengths; nullopt otherwise (the lengths travel as a table).
std::optional<uint32_t> packBitsRowBytes(const EncodedRows& rows) {
  if (rows.compression != PsdCompression::kRle || rows.rowLengths.empty()) return std::nullopt;
  // The first row's decoded size: walk its codes to its length.
  const size_t first = std::min<size_t>(rows.rowLengths[0], rows.bytes.size());
  uint64_t decoded = 0;
  for (size_t i = 0; i < first;) {
    const int n = int(int8_t(rows.bytes[i++]));
    if (n >= 0) i += size_t(n) + 1, decoded += uint64_t(n) + 1;
    else if (n != -128) ++i, decoded += uint64_t(1 - n);
    if (i > first) return std::nullopt;
  }
  if (decoded == 0 || decoded > std::numeric_limits<uint32_t>::max()) return std::nullopt;
  const uint8_t* p = rows.bytes.data();
  const uint8_t* end = p + rows.bytes.size();
  for (uint32_t length : rows.rowLengths) {
    const uint8_t* next = packBitsRowEnd(p, end, decoded);
    if (next != p + length) return std::nullopt;
    p = next;
  }
  if (p != end) return std::nullopt;
  return uint32_t(decoded);
}

zmq::message_t frameOf(std::vector<uint8_t>&& bytes) {
  if (bytes.empty()) return zmq::message_t();
  auto* owned = new OwnedBytes{std::move(bytes)};
  auto release = [](void*, void* hint) {
    auto* o = static_cast<OwnedBytes*>(hint);
    (void)o->handedOver.load(std::memory_order_acquire);
    delete o;
  };
  zmq::message_t frame(owned->bytes.data(), owned->bytes.size(), release, owned);
  owned->handedOver.store(true, std::memory_order_release);  // this thread's last touch
  return frame;
}

void addChannel(v1::EncodedLayer& layer, EncodedRows&& rows, std::vector<zmq::message_t>& payload) {
  v1::EncodedChannel* c = layer.add_channels();
  c->set_compression(uint32_t(rows.compression));
  // Row lengths in the fewest bytes that say them exactly (docs/protocol.md, "Row lengths"):
  // one length for rows that all have it (raw rows, RLE of flat areas), the decoded row size
  // for PackBits rows (the master walks them), a varint per row otherwise.
  const std::vector<uint32_t>& lengths = rows.rowLengths;
  if (!lengths.empty() && std::all_of(lengths.begin(), lengths.end(), [&](uint32_t n) { return n == lengths[0]; }))
    c->set_uniform_row_length(lengths[0]);
  else if (std::optional<uint32_t> rowBytes = packBitsRowBytes(rows))
    c->set_packbits_row_bytes(*rowBytes);
  else
    for (uint32_t length : lengths) c->add_row_lengths(length);
  payload.push_back(frameOf(std::move(rows.bytes)));
}

// The record order of a PSD layer's channels: alpha (-1), red, green, blue.
void addChannels(v1::EncodedLayer& layer, EncodedLayerChannels&& channels, std::vector<zmq::message_t>& payload) {
  addChannel(layer, std::move(channels.alpha), payload);
  addChannel(layer, std::move(channels.red), payload);
  addChannel(layer, std::move(channels.green), payload);
  addChannel(layer, std::move(channels.blue), payload);
}

// The header naming the slab `a` names: an assignment, or the header of a result already made
// (both have the same six fields).
template <class SlabNamer>
v1::SlabResultHeader& headerFor(proto::WireMessage& m, const SlabNamer& a) {
  v1::SlabResultHeader& h = *m.envelope.mutable_result();
  h.set_job_id(a.job_id());
  h.set_frame(a.frame());
  h.set_slab_index(a.slab_index());
  h.set_y0(a.y0());
  h.set_y1(a.y1());
  h.set_attempt(a.attempt());
  return h;
}

void addStatistics(v1::SlabResultHeader& h, const RenderStatistics& s) {
  v1::SlabStatistics* stats = h.mutable_statistics();
  for (uint64_t rays : s.rays) stats->add_rays(rays);
  stats->set_trace_seconds(s.traceSeconds);
  stats->set_resolve_seconds(s.resolveSeconds);
  stats->set_encode_seconds(s.encodeSeconds);
}

template <class SlabNamer>
proto::WireMessage failureFor(const SlabNamer& slab, std::string_view error, bool refused) {
  proto::WireMessage m;
  v1::SlabResultHeader& h = headerFor(m, slab);
  h.set_ok(false);
  h.set_refused(refused);
  h.set_error(firstLine(error));
  return m;
}

// ---- decoding (the master)

// One encoded channel from its description and frame (the codec checked the frame's size
// against the row lengths' sum, or uniform_row_length x the header's rows, which the caller
// checked are the assigned ones).
Result<EncodedRows> channelFrom(const v1::EncodedChannel& c, const zmq::message_t& frame, uint32_t rows,
                                const std::string& what) {
  const int forms = int(c.row_lengths_size() != 0) + int(c.has_uniform_row_length()) + int(c.has_packbits_row_bytes());
  if (forms > 1) return Status::invalidArgument(what + ": more than one of row_lengths, uniform_row_length, packbits_row_bytes");
  if (forms == 0 || (c.row_lengths_size() != 0 && uint32_t(c.row_lengths_size()) != rows))
    return Status::invalidArgument(what + ": " + std::to_string(c.row_lengths_size()) + " rows, expected " +
                                   std::to_string(rows));
  if (c.compression() > uint32_t(PsdCompression::kRle))
    return Status::invalidArgument(what + ": compression " + std::to_string(c.compression()) + " unknown");
  if (c.has_packbits_row_bytes() && c.compression() != uint32_t(PsdCompression::kRle))
    return Status::invalidArgument(what + ": packbits_row_bytes on rows that are not RLE");
  EncodedRows out;
  out.compression = PsdCompression(c.compression());
  const auto* p = static_cast<const uint8_t*>(frame.data());
  if (c.has_uniform_row_length()) {
    out.rowLengths.assign(rows, c.uniform_row_length());
  } else if (c.has_packbits_row_bytes()) {
    // Each row's end found by walking its codes: exactly packbits_row_bytes decoded, in order.
    const uint8_t* at = p;
    const uint8_t* end = p + frame.size();
    out.rowLengths.reserve(rows);
    for (uint32_t r = 0; r < rows; ++r) {
      const uint8_t* next = packBitsRowEnd(at, end, c.packbits_row_bytes());
      if (!next)
        return Status::invalidArgument(what + ": row " + std::to_string(r) + " is not one PackBits row of " +
                                       std::to_string(c.packbits_row_bytes()) + " bytes");
      out.rowLengths.push_back(uint32_t(next - at));
      at = next;
    }
  } else {
    out.rowLengths.assign(c.row_lengths().begin(), c.row_lengths().end());
  }
  // The codec checked this for messages; a result read back from the spool did not pass it.
  const uint64_t bytes = std::accumulate(out.rowLengths.begin(), out.rowLengths.end(), uint64_t(0));
  if (frame.size() != bytes)
    return Status::invalidArgument(what + ": " + std::to_string(frame.size()) + " bytes, its row lengths say " +
                                   std::to_string(bytes));
  out.bytes.assign(p, p + frame.size());
  return out;
}

Result<EncodedLayerChannels> layerFrom(const v1::EncodedLayer& l, const std::vector<zmq::message_t>& payload,
                                       size_t& next, uint32_t rows, const std::string& what) {
  if (l.channels_size() != 4)
    return Status::invalidArgument(what + ": " + std::to_string(l.channels_size()) + " channels, expected 4");
  if (next + 4 > payload.size()) return Status::invalidArgument(what + ": payload frames missing");
  EncodedLayerChannels out;
  EncodedRows* channels[4] = {&out.alpha, &out.red, &out.green, &out.blue};
  for (int c = 0; c < 4; ++c) {
    Result<EncodedRows> r = channelFrom(l.channels(c), payload[next++], rows, what + " channel " + std::to_string(c));
    if (!r.ok()) return r.status();
    *channels[c] = std::move(r).value();
  }
  return out;
}

// Every layer the job's slabs carry, once each, then the composite.
Status layersFrom(const v1::SlabResultHeader& h, const std::vector<zmq::message_t>& payload, size_t& next,
                  const LayerRegistry& registry, uint32_t rows, const std::string& where, SlabResult& out) {
  const auto& layers = registry.layers();
  out.layers.resize(layers.size());
  std::vector<char> seen(layers.size(), 0);
  for (const v1::EncodedLayer& l : h.layers()) {
    const uint32_t li = l.registry_index();
    if (li >= layers.size() || !slabCarriesLayer(layers[li]) || seen[li])
      return Status::invalidArgument(where + ": layer index " + std::to_string(li) +
                                     " is not one of the job's slab layers (or repeated)");
    seen[li] = 1;
    Result<EncodedLayerChannels> c = layerFrom(l, payload, next, rows, where + " layer '" + layers[li].description.name + "'");
    if (!c.ok()) return c.status();
    out.layers[li] = std::move(c).value();
  }
  for (size_t li = 0; li < layers.size(); ++li)
    if (slabCarriesLayer(layers[li]) && !seen[li])
      return Status::invalidArgument(where + ": layer '" + layers[li].description.name + "' missing");
  if (!h.has_composite()) return Status::invalidArgument(where + ": no composite");
  Result<EncodedLayerChannels> comp = layerFrom(h.composite(), payload, next, rows, where + " composite");
  if (!comp.ok()) return comp.status();
  out.composite = std::move(comp).value();
  return Status::ok();
}

// The shader files: plain names only, since shaders write beside the PSD (no folders, no "..",
// not absolute), and within the limits.
Status filesFrom(const v1::SlabResultHeader& h, const std::vector<zmq::message_t>& payload, size_t& next,
                 const SlabFileLimits& limits, const std::string& where, std::vector<SlabFile>& out) {
  if (uint32_t(h.files_size()) > limits.maxFiles)
    return Status::invalidArgument(where + ": " + std::to_string(h.files_size()) + " shader files, at most " +
                                   std::to_string(limits.maxFiles));
  for (const v1::ShaderFile& f : h.files()) {
    const std::string file = where + ": shader file " + quotedName(f.relative_name());
    if (Status st = checkRelativeName(f.relative_name()); !st.isOk())
      return Status::invalidArgument(file + ": " + st.message());
    if (f.relative_name().find('/') != std::string::npos)
      return Status::invalidArgument(file + ": must lie beside the PSD (no folders)");
    if (f.size() > limits.maxFileBytes) return Status::invalidArgument(file + ": too large");
    if (next >= payload.size()) return Status::invalidArgument(where + ": payload frames missing");
    const zmq::message_t& m = payload[next++];
    const auto* p = static_cast<const uint8_t*>(m.data());
    out.push_back({f.relative_name(), std::vector<uint8_t>(p, p + m.size())});
  }
  return Status::ok();
}

}  // namespace

proto::WireMessage encodeSlabResult(const v1::SlabAssignment& assignment, SlabDelivery&& slab,
                                    const std::vector<uint32_t>& carriedLayers) {
  proto::WireMessage m;
  v1::SlabResultHeader& h = headerFor(m, assignment);
  h.set_ok(true);
  h.set_perspective(slab.perspective);
  SlabResult& result = slab.result;
  for (uint32_t index : carriedLayers) {
    if (index >= result.layers.size()) continue;  // the caller lists only layers the slab has
    v1::EncodedLayer* layer = h.add_layers();
    layer->set_registry_index(index);
    addChannels(*layer, std::move(result.layers[index]), m.payload);
  }
  addChannels(*h.mutable_composite(), std::move(result.composite), m.payload);
  for (SlabFile& f : slab.files) {
    v1::ShaderFile* file = h.add_files();
    file->set_relative_name(f.name);
    file->set_size(f.bytes.size());
    m.payload.push_back(frameOf(std::move(f.bytes)));
  }
  addStatistics(h, result.statistics);
  return m;
}



proto::WireMessage encodeSlabFailure(const v1::SlabAssignment& assignment, std::string_view error, bool refused) {
  return failureFor(assignment, error, refused);
}

proto::WireMessage encodeSlabFailure(const v1::SlabResultHeader& of, std::string_view error, bool refused) {
  return failureFor(of, error, refused);
}

Result<SlabDelivery> decodeSlabResult(const v1::SlabResultHeader& h, const std::vector<zmq::message_t>& payload,
                                      const LayerRegistry& registry, uint32_t expectedY0, uint32_t expectedY1,
                                      const SlabFileLimits& limits) {
  const std::string where = "job " + h.job_id() + " frame " + std::to_string(h.frame()) + " slab " +
                            std::to_string(h.slab_index());
  if (h.y0() != expectedY0 || h.y1() != expectedY1)
    return Status::invalidArgument(where + ": rows " + std::to_string(h.y0()) + "-" + std::to_string(h.y1()) +
                                   ", assigned " + std::to_string(expectedY0) + "-" + std::to_string(expectedY1));
  SlabDelivery out;
  out.frame = h.frame();
  out.slabIndex = h.slab_index();
  out.perspective = h.perspective();
  out.result.frame = h.frame();
  out.result.y0 = h.y0();
  out.result.y1 = h.y1();
  size_t next = 0;
  if (Status st = layersFrom(h, payload, next, registry, expectedY1 - expectedY0, where, out.result); !st.isOk())
    return st;
  if (Status st = filesFrom(h, payload, next, limits, where, out.files); !st.isOk()) return st;
  if (next != payload.size())
    return Status::invalidArgument(where + ": " + std::to_string(payload.size() - next) + " extra payload frames");
  return out;
}

// The frames are in the order decodeSlabResult read them: the header's layers, four channels
// each, then the composite's four.
void streamSlabRowsFrom(SlabDelivery& slab, const v1::SlabResultHeader& header, const std::vector<uint64_t>& frameOffsets,
                        const std::shared_ptr<const EncodedBytesSource>& file) {
  size_t next = 0;
  auto refer = [&](EncodedRows& rows) {
    rows.source = file;
    rows.sourceOffset = frameOffsets.at(next++);
    rows.sourceSize = rows.bytes.size();
    std::vector<uint8_t>().swap(rows.bytes);
  };
  auto referLayer = [&](EncodedLayerChannels& c) {
    for (EncodedRows* rows : {&c.alpha, &c.red, &c.green, &c.blue}) refer(*rows);
  };
  for (const v1::EncodedLayer& l : header.layers()) referLayer(slab.result.layers.at(l.registry_index()));
  referLayer(slab.result.composite);
}

}  // namespace slabfarm
