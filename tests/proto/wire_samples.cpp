// Sample messages for the proto tests (see wire_samples.h).
#include "wire_samples.h"

#include <cstring>
#include <random>

namespace slabfarm::proto::testing {
namespace {

v1::WorkerHello hello() {
  v1::WorkerHello h;
  h.set_worker_id("render07/0");
  h.set_hostname("render07");
  h.set_threads(32);
  h.set_memory_bytes(uint64_t{128} << 30);
  h.set_isa("avx2");
  h.set_build_id("slabfarm 0.1.0 e11a7b5");
  v1::ShaderIdentity* shader = h.add_shaders();
  shader->set_name("glow");
  shader->set_sha256(std::string(32, '\x5a'));
  h.set_max_slabs_in_flight(2);
  return h;
}

v1::BundleRef bundleRef() {
  v1::BundleRef b;
  b.set_sha256(std::string(32, '\x11'));
  b.set_size(123456789);
  b.set_scene_path("shot/scene.gltf");
  b.set_manifest_sha256(std::string(32, '\x22'));
  b.set_manifest_size(300);
  return b;
}

WireMessage withBody(int fieldNumber) {
  WireMessage m;
  v1::Envelope& e = m.envelope;
  e.set_request_id(1000 + static_cast<uint64_t>(fieldNumber));
  switch (fieldNumber) {
    case v1::Envelope::kHello: *e.mutable_hello() = hello(); break;
    case v1::Envelope::kWorkRequest: e.mutable_work_request()->set_credits(3); break;
    case v1::Envelope::kAssignment: {
      v1::SlabAssignment* a = e.mutable_assignment();
      a->set_job_id("job-42");
      a->set_frame(7);
      a->set_slab_index(3);
      a->set_y0(96);
      a->set_y1(128);
      a->set_attempt(1);
      *a->mutable_bundle() = bundleRef();
      v1::KeyValue* kv = a->mutable_settings()->add_settings();
      kv->set_key("render.subpixels");
      kv->set_value("4");
      v1::ShaderUse* use = a->mutable_settings()->add_shaders();
      use->set_name("glow");
      v1::KeyValue* param = use->add_params();
      param->set_key("radius");
      param->set_value("3.5");
      use->set_sha256(std::string(32, '\x5a'));
      break;
    }
    case v1::Envelope::kResult: return sampleResult(2, 5, 2, 7);
    case v1::Envelope::kBundleRequest: {
      v1::BundleChunkRequest* r = e.mutable_bundle_request();
      r->set_sha256(std::string(32, '\x11'));
      r->set_offset(262144);
      r->set_length(262144);
      break;
    }
    case v1::Envelope::kBundleChunk: return sampleBundleChunk(4096, 8192, 20000);
    case v1::Envelope::kBundleOffer: {
      e.mutable_bundle_offer()->set_manifest_sha256(std::string(32, '\x22'));
      m.payload.push_back(patternFrame(300, 4));
      break;
    }
    case v1::Envelope::kBlobsWanted: {
      e.mutable_blobs_wanted()->set_manifest_sha256(std::string(32, '\x22'));
      for (uint32_t i : {0u, 2u, 3u}) e.mutable_blobs_wanted()->add_entries(i);
      break;
    }
    case v1::Envelope::kBlobChunk: {
      v1::BlobChunk* c = e.mutable_blob_chunk();
      c->set_sha256(std::string(32, '\x33'));
      c->set_offset(1024);
      c->set_total_size(5000);
      m.payload.push_back(patternFrame(2048, 5));
      break;
    }
    case v1::Envelope::kBlobRequest: {
      v1::BlobChunkRequest* r = e.mutable_blob_request();
      r->set_sha256(std::string(32, '\x33'));
      r->set_offset(0);
      r->set_length(4096);
      break;
    }
    case v1::Envelope::kHeartbeat: {
      v1::Heartbeat* h = e.mutable_heartbeat();
      h->set_worker_id("render07/0");
      v1::Heartbeat::SlabProgress* p = h->add_slabs();
      p->set_job_id("job-42");
      p->set_frame(7);
      p->set_slab_index(3);
      p->set_fraction(0.25f);
      break;
    }
    case v1::Envelope::kCancel: {
      v1::Cancel* c = e.mutable_cancel();
      c->set_job_id("job-42");
      c->set_frame(7);
      c->set_slab_index(3);
      break;
    }
    case v1::Envelope::kError:
      e.mutable_error()->set_code(v1::ErrorReply::REFUSED);
      e.mutable_error()->set_message("shader 'glow': not in this worker's shader path");
      break;
    case v1::Envelope::kSubmit: {
      v1::JobSubmit* s = e.mutable_submit();
      v1::KeyValue* kv = s->mutable_settings()->add_settings();
      kv->set_key("subpixels");
      kv->set_value("4");
      s->mutable_settings()->add_shaders()->set_name("glow");
      *s->mutable_bundle() = bundleRef();
      s->set_output_pattern("/srv/out/shot_####.psd");
      s->set_priority(5);
      break;
    }
    case v1::Envelope::kSubmitted: e.mutable_submitted()->set_job_id("job-42"); break;
    case v1::Envelope::kStatusRequest: e.mutable_status_request()->set_job_id("job-42"); break;
    case v1::Envelope::kStatus: {
      v1::JobStatus* s = e.mutable_status()->add_jobs();
      s->set_job_id("job-42");
      s->set_state(v1::JobStatus::RUNNING);
      s->set_frames_done(1);
      s->set_frames_total(10);
      s->set_slabs_done(40);
      s->set_slabs_total(400);
      s->add_outputs("/srv/out/shot_0001.psd");
      break;
    }
    case v1::Envelope::kJobCancel: e.mutable_job_cancel()->set_job_id("job-42"); break;
    case v1::Envelope::kListWorkers: e.mutable_list_workers(); break;
    case v1::Envelope::kWorkers: {
      v1::WorkerStatus* w = e.mutable_workers()->add_workers();
      *w->mutable_hello() = hello();
      w->set_alive(true);
      w->set_slabs_in_flight(2);
      w->set_milliseconds_since_heartbeat(250);
      break;
    }
    case v1::Envelope::kWatch: e.mutable_watch()->set_job_id("job-42"); break;
    case v1::Envelope::kProgress: {
      v1::ProgressEvent* p = e.mutable_progress();
      p->set_job_id("job-42");
      p->set_frame(7);
      p->set_slabs_done(41);
      p->set_slabs_total(400);
      p->set_slabs_per_second(3.5);
      p->set_eta_seconds(102.0);
      p->set_message("frame 7: slab 3 done");
      break;
    }
    default: break;  // a body this file does not know yet: left unset, the coverage test fails
  }
  return m;
}

}  // namespace

std::vector<WireMessage> sampleMessages() {
  std::vector<WireMessage> messages;
  const auto* body = v1::Envelope::descriptor()->FindOneofByName("body");
  for (int i = 0; i < body->field_count(); ++i) {
    messages.push_back(withBody(body->field(i)->number()));
  }
  return messages;
}

WireMessage sampleResult(int layers, int rows, int files, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_int_distribution<uint32_t> rowLength(0, 300);
  WireMessage m;
  v1::SlabResultHeader* r = m.envelope.mutable_result();
  r->set_job_id("job-42");
  r->set_frame(7);
  r->set_slab_index(3);
  r->set_y0(96);
  r->set_y1(96 + static_cast<uint32_t>(rows));
  r->set_attempt(2);
  r->set_ok(true);
  auto addLayer = [&](v1::EncodedLayer* layer, int channels) {
    for (int c = 0; c < channels; ++c) {
      v1::EncodedChannel* channel = layer->add_channels();
      channel->set_compression(1);
      size_t bytes = 0;
      for (int y = 0; y < rows; ++y) {
        const uint32_t length = rowLength(random);
        channel->add_row_lengths(length);
        bytes += length;
      }
      m.payload.push_back(patternFrame(bytes, static_cast<unsigned>(m.payload.size())));
    }
  };
  for (int i = 0; i < layers; ++i) {
    v1::EncodedLayer* layer = r->add_layers();
    layer->set_registry_index(static_cast<uint32_t>(i));
    addLayer(layer, 4);
  }
  addLayer(r->mutable_composite(), 3);
  for (int i = 0; i < files; ++i) {
    v1::ShaderFile* file = r->add_files();
    file->set_relative_name("glow/mask_" + std::to_string(i) + ".raw");
    const size_t bytes = 10 + 100 * static_cast<size_t>(i);
    file->set_size(bytes);
    m.payload.push_back(patternFrame(bytes, static_cast<unsigned>(m.payload.size())));
  }
  r->mutable_statistics()->add_rays(1000);
  r->mutable_statistics()->add_rays(500);
  r->mutable_statistics()->set_trace_seconds(1.5);
  return m;
}

WireMessage sampleBundleChunk(size_t bytes, uint64_t offset, uint64_t total) {
  WireMessage m;
  v1::BundleChunk* c = m.envelope.mutable_bundle_chunk();
  c->set_sha256(std::string(32, '\x11'));
  c->set_offset(offset);
  c->set_total_size(total);
  m.payload.push_back(patternFrame(bytes, 0));
  return m;
}

zmq::message_t patternFrame(size_t size, unsigned salt) {
  zmq::message_t frame(size);
  auto* bytes = static_cast<uint8_t*>(frame.data());
  for (size_t i = 0; i < size; ++i) bytes[i] = static_cast<uint8_t>((i * 31 + salt) & 255);
  return frame;
}

bool isPatternFrame(const zmq::message_t& frame, unsigned salt) {
  const auto* bytes = static_cast<const uint8_t*>(frame.data());
  for (size_t i = 0; i < frame.size(); ++i) {
    if (bytes[i] != static_cast<uint8_t>((i * 31 + salt) & 255)) return false;
  }
  return true;
}

std::vector<zmq::message_t> rawFrames(const v1::Envelope& envelope,
                                      const std::vector<std::string>& payload) {
  std::vector<zmq::message_t> frames;
  frames.emplace_back(envelope.SerializeAsString());
  for (const std::string& p : payload) frames.emplace_back(p);
  return frames;
}

std::vector<zmq::message_t> copyFrames(const std::vector<zmq::message_t>& frames) {
  std::vector<zmq::message_t> copy;
  for (const zmq::message_t& f : frames) copy.emplace_back(f.data(), f.size());
  return copy;
}

}  // namespace slabfarm::proto::testing
