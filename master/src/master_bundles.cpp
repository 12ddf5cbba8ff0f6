// MasterServer::Impl: scene bundles (master_loop.h; docs/master.md, "The socket loop"): chunks
// served to workers that ask (at most 1 MiB each), chunks uploaded by clients into the store.
#include <algorithm>

#include "master_loop.h"
#include "slabfarm/sha256.h"

namespace slabfarm::master {
namespace {

constexpr uint32_t kMaxChunk = 1u << 20;

}  // namespace

void MasterServer::Impl::onBundleRequest(const std::string& route, const v1::BundleChunkRequest& r, uint64_t request) {
  const std::optional<Sha256> hash = sha256FromBytes(r.sha256());
  if (!hash || !bundles->has(*hash)) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, "bundle request for a bundle this master does not have", request);
    return;
  }
  Result<std::vector<uint8_t>> bytes = bundles->readChunk(*hash, r.offset(), std::min(r.length(), kMaxChunk));
  Result<uint64_t> total = bundles->size(*hash);
  if (!bytes.ok() || !total.ok()) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, bytes.ok() ? total.status().message() : bytes.status().message(), request);
    return;
  }
  proto::WireMessage m;
  m.envelope.set_request_id(request);
  v1::BundleChunk* c = m.envelope.mutable_bundle_chunk();
  c->set_sha256(r.sha256());
  c->set_offset(r.offset());
  c->set_total_size(total.value());
  m.payload.emplace_back(bytes.value().data(), bytes.value().size());
  send(route, std::move(m));
}

// The master answers chunks only when it refuses one.
void MasterServer::Impl::onBundleChunk(const std::string& route, proto::WireMessage&& m) {
  const v1::BundleChunk& c = m.envelope.bundle_chunk();
  const std::optional<Sha256> hash = sha256FromBytes(c.sha256());
  if (!hash) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, "bundle chunk: sha256 is not 32 bytes", m.envelope.request_id());
    return;
  }
  const zmq::message_t& data = m.payload.at(0);  // the codec checked the layout
  if (Status st = bundles->putChunk(*hash, c.offset(), c.total_size(), data.data(), data.size()); !st.isOk()) {
    log("bundle upload from " + proto::routingIdText(route) + ": " + st.message());
    sendError(route, v1::ErrorReply::BAD_MESSAGE, st.message(), m.envelope.request_id());
  }
}

}  // namespace slabfarm::master
