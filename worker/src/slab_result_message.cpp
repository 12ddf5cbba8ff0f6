// A slab's result message (slab_result_message.h).
#include "slab_result_message.h"

#include <memory>
#include <utility>
#include <vector>

namespace slabfarm::worker {

namespace {

// A frame owning the vector's buffer: ZeroMQ calls the free function when it has sent it.
zmq::message_t frameOf(std::vector<uint8_t>&& bytes) {
  if (bytes.empty()) return zmq::message_t();
  auto* owned = new std::vector<uint8_t>(std::move(bytes));
  return zmq::message_t(owned->data(), owned->size(),
                        [](void*, void* hint) { delete static_cast<std::vector<uint8_t>*>(hint); }, owned);
}

void addChannel(v1::EncodedLayer& layer, EncodedRows&& rows, std::vector<zmq::message_t>& payload) {
  v1::EncodedChannel* c = layer.add_channels();
  c->set_compression(uint32_t(rows.compression));
  for (uint32_t length : rows.rowLengths) c->add_row_lengths(length);
  payload.push_back(frameOf(std::move(rows.bytes)));
}

// The record order of a PSD layer's channels: alpha (-1), red, green, blue.
void addChannels(v1::EncodedLayer& layer, EncodedLayerChannels&& channels, std::vector<zmq::message_t>& payload) {
  addChannel(layer, std::move(channels.alpha), payload);
  addChannel(layer, std::move(channels.red), payload);
  addChannel(layer, std::move(channels.green), payload);
  addChannel(layer, std::move(channels.blue), payload);
}

v1::SlabResultHeader& headerFor(proto::WireMessage& m, const v1::SlabAssignment& a) {
  v1::SlabResultHeader& h = *m.envelope.mutable_result();
  h.set_job_id(a.job_id());
  h.set_frame(a.frame());
  h.set_slab_index(a.slab_index());
  h.set_y0(a.y0());
  h.set_y1(a.y1());
  h.set_attempt(a.attempt());
  return h;
}

}  // namespace

std::string firstLine(const std::string& text) {
  std::string line = text.substr(0, text.find_first_of("\r\n"));
  if (line.size() > 1000) line.resize(1000);
  return line;
}

proto::WireMessage slabResultMessage(const v1::SlabAssignment& assignment, SlabOutput&& output) {
  proto::WireMessage m;
  v1::SlabResultHeader& h = headerFor(m, assignment);
  h.set_ok(true);
  h.set_perspective(output.perspective);
  SlabResult& slab = output.slab;
  for (uint32_t index : output.carriedLayers) {
    if (index >= slab.layers.size()) continue;  // SlabRunner lists only layers the slab has
    v1::EncodedLayer* layer = h.add_layers();
    layer->set_registry_index(index);
    addChannels(*layer, std::move(slab.layers[index]), m.payload);
  }
  addChannels(*h.mutable_composite(), std::move(slab.composite), m.payload);
  for (StagedFile& f : output.files) {
    v1::ShaderFile* file = h.add_files();
    file->set_relative_name(f.relativeName);
    file->set_size(f.bytes.size());
    m.payload.push_back(frameOf(std::move(f.bytes)));
  }
  v1::SlabStatistics* stats = h.mutable_statistics();
  for (uint64_t rays : slab.statistics.rays) stats->add_rays(rays);
  stats->set_trace_seconds(slab.statistics.traceSeconds);
  stats->set_resolve_seconds(slab.statistics.resolveSeconds);
  stats->set_encode_seconds(slab.statistics.encodeSeconds);
  return m;
}

proto::WireMessage slabFailureMessage(const v1::SlabAssignment& assignment, const std::string& error, bool refused) {
  proto::WireMessage m;
  v1::SlabResultHeader& h = headerFor(m, assignment);
  h.set_ok(false);
  h.set_refused(refused);
  h.set_error(firstLine(error));
  return m;
}

}  // namespace slabfarm::worker
