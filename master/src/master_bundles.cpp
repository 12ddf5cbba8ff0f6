// MasterServer::Impl: scene bundles (master_loop.h; docs/bundles.md, docs/master.md "The socket
// loop"). As manifests and blobs: a client's manifest checked and kept, answered with the blobs
// the master lacks; those blobs' chunks stored; blob chunks served to workers that ask; a
// manifest job's blobs checked at submit. As whole archives (older peers): chunks uploaded by
// older clients, chunks served to older workers — packed from the manifest's blobs when the
// archive asked for is a manifest job's.
#include <algorithm>
#include <functional>
#include <memory>
#include <set>
#include <span>

#include "master_loop.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/sha256.h"

namespace slabfarm::master {
namespace {

constexpr uint32_t kMaxChunk = 1u << 20;

std::string bytesOf(const Sha256& h) { return std::string(h.begin(), h.end()); }

// What a worker's chunk request is answered with: up to 1 MiB of a stored file, and its size.
struct ServedChunk {
  std::vector<uint8_t> bytes;
  uint64_t total = 0;
};
Result<ServedChunk> readServedChunk(const ContentStore& store, const Sha256& hash, uint64_t offset, uint32_t length) {
  Result<std::vector<uint8_t>> bytes = store.readChunk(hash, offset, std::min(length, kMaxChunk));
  if (!bytes.ok()) return bytes.status();
  Result<uint64_t> total = store.size(hash);
  if (!total.ok()) return total.status();
  return ServedChunk{std::move(bytes).value(), total.value()};
}

// On the lane: one uploaded chunk into `store`; `beforeVerify` (tests) runs before the chunk
// that completes the file, whose whole hash putChunk checks then.
Result<bool> putUploadedChunk(ContentStore& store, const Sha256& hash, uint64_t offset, uint64_t total,
                              const zmq::message_t& data, const std::function<void()>& beforeVerify) {
  if (beforeVerify && offset + data.size() == total) beforeVerify();
  return store.putChunk(hash, offset, total, data.data(), data.size());
}

// What an offered manifest asks for: the entries whose blobs the master lacks (each blob once).
struct OfferAnswer {
  size_t files = 0;
  std::vector<std::pair<uint32_t, ManifestFile>> wanted;  // entry index, its file
};

// On the lane: an offered manifest checked (its hash, its rules) and stored, and the blobs it
// lists that the store lacks. A manifest is at most maxManifestBytes (about 4 MiB: the loop
// checked the size), so this is milliseconds; it runs here for the manifest's fsynced store and
// to keep the offer in order with the client's chunks and submits.
Result<OfferAnswer> checkOffer(ContentStore& blobs, const Sha256& hash, std::span<const uint8_t> bytes,
                                const BundleLimits& limits) {
  if (const Sha256 actual = sha256Of(bytes); actual != hash)
    return Status::invalidArgument("the manifest hashes to " + shortHex(actual) + ".., not " + shortHex(hash) + "..");
  // A scene over --max-bundle-bytes is refused here, before any of its blobs is asked for.
  Result<BundleManifest> manifest = decodeManifest(bytes, limits);
  if (!manifest.ok()) return manifest.status();
  if (Result<bool> st = blobs.putChunk(hash, 0, bytes.size(), bytes.data(), bytes.size()); !st.ok()) return st.status();
  OfferAnswer answer;
  const std::vector<ManifestFile>& files = manifest.value().files;
  answer.files = files.size();
  std::set<Sha256> listed;
  for (size_t i = 0; i < files.size(); ++i)
    if (listed.insert(files[i].sha256).second && !blobs.has(files[i].sha256)) answer.wanted.emplace_back(uint32_t(i), files[i]);
  return answer;
}

}  // namespace

// ---- archives (older clients and workers)

void MasterServer::Impl::onBundleRequest(const std::string& route, const v1::BundleChunkRequest& r, uint64_t request) {
  const std::optional<Sha256> hash = sha256FromBytes(r.sha256());
  if (hash && !bundles->has(*hash)) {
    // An older worker, a manifest job: the archive its BundleRef names, packed once on the lane;
    // the request is answered when it is there.
    for (const auto& [id, job] : jobs) {
      const std::optional<Sha256> manifest = sha256FromBytes(job.bundle.manifest_sha256());
      if (job.bundle.sha256() != r.sha256() || !manifest) continue;
      return startPacking(*hash, *manifest, ArchiveRequest{route, r, request});
    }
  }
  serveBundleChunk(route, r, request);
}

// Requests for the same archive while it is packed wait for the one packing.
void MasterServer::Impl::startPacking(const Sha256& archive, const Sha256& manifest, ArchiveRequest&& waiting) {
  std::vector<ArchiveRequest>& waiters = archivesPacking[archive];
  waiters.push_back(std::move(waiting));
  if (waiters.size() > 1) return;
  const bool queued = lane.submit([this, archive, manifest]() -> OffLoopLane::Then {
    if (options.beforeArchivePack) options.beforeArchivePack();
    const Status packed = packArchive(archive, manifest);
    return [this, archive, packed] {
      std::vector<ArchiveRequest> answered = std::move(archivesPacking[archive]);
      archivesPacking.erase(archive);
      for (const ArchiveRequest& a : answered) {
        if (!packed.isOk()) log("bundle request from " + proto::routingIdText(a.route) + ": " + packed.message());
        serveBundleChunk(a.route, a.request, a.requestId);  // refused there when the pack failed
      }
    };
  });
  if (!queued) {  // stopping
    archivesPacking.erase(archive);
    log("bundle " + shortHex(archive) + "..: not packed: the master is stopping");
  }
}

// A chunk of a stored archive (1 MiB at most: read on the loop, see docs/master.md "What runs where").
void MasterServer::Impl::serveBundleChunk(const std::string& route, const v1::BundleChunkRequest& r, uint64_t request) {
  const std::optional<Sha256> hash = sha256FromBytes(r.sha256());
  if (!hash || !bundles->has(*hash)) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, "bundle request for a bundle this master does not have", request);
    return;
  }
  Result<ServedChunk> chunk = readServedChunk(*bundles, *hash, r.offset(), r.length());
  if (!chunk.ok()) return sendError(route, v1::ErrorReply::BAD_MESSAGE, chunk.status().message(), request);
  proto::WireMessage m;
  m.envelope.set_request_id(request);
  v1::BundleChunk* c = m.envelope.mutable_bundle_chunk();
  c->set_sha256(r.sha256());
  c->set_offset(r.offset());
  c->set_total_size(chunk.value().total);
  m.payload.emplace_back(chunk.value().bytes.data(), chunk.value().bytes.size());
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
  // The write (and the last chunk's hash of the whole file) on the lane; the frames (move-only)
  // travel behind a pointer, as std::function needs a copyable closure.
  auto message = std::make_shared<proto::WireMessage>(std::move(m));
  (void)lane.submit([this, route, hash = *hash, message]() -> OffLoopLane::Then {
    const v1::BundleChunk& chunk = message->envelope.bundle_chunk();
    const Status st = putUploadedChunk(*bundles, hash, chunk.offset(), chunk.total_size(), message->payload.at(0),
                                       options.beforeBlobVerify).status();  // the codec checked the layout
    return [this, route, st, request = message->envelope.request_id()] {
      if (st.isOk()) return;
      log("bundle upload from " + proto::routingIdText(route) + ": " + st.message());
      sendError(route, v1::ErrorReply::BAD_MESSAGE, st.message(), request);
    };
  });
}

Status MasterServer::Impl::packArchive(const Sha256& archive, const Sha256& manifestHash) {
  Result<std::vector<uint8_t>> bytes = blobs->readAll(manifestHash, maxManifestBytes());
  if (!bytes.ok()) return bytes.status();
  Result<BundleManifest> manifest = decodeManifest(bytes.value());
  if (!manifest.ok()) return manifest.status();
  const uint64_t total = manifestArchiveSize(manifest.value());
  uint64_t offset = 0;
  auto put = [&](const std::vector<uint8_t>& piece) -> Status {
    Result<bool> st = bundles->putChunk(archive, offset, total, piece.data(), piece.size());
    offset += piece.size();
    return st.status();
  };
  if (Status s = put(bundleHeaderBytes(uint32_t(manifest.value().files.size()))); !s.isOk()) return s;
  for (const ManifestFile& f : manifest.value().files) {
    if (Status s = put(bundleEntryHeaderBytes(f.name, f.size)); !s.isOk()) return s;
    for (uint64_t at = 0; at < f.size; at += kMaxChunk) {
      Result<std::vector<uint8_t>> piece = blobs->readChunk(f.sha256, at, kMaxChunk);
      if (!piece.ok()) return piece.status();
      if (Status s = put(piece.value()); !s.isOk()) return s;
    }
  }
  log("bundle " + shortHex(archive) + "..: packed from manifest " + shortHex(manifestHash) + ".. for an older worker");
  return Status::ok();
}

// ---- manifests and blobs

void MasterServer::Impl::onBundleOffer(const std::string& route, proto::WireMessage&& m) {
  const uint64_t request = m.envelope.request_id();
  auto refuse = [&](const std::string& why) {
    log("bundle offer from " + proto::routingIdText(route) + ": " + why);
    sendError(route, v1::ErrorReply::BAD_MESSAGE, "bundle offer: " + why, request);
  };
  const std::optional<Sha256> hash = sha256FromBytes(m.envelope.bundle_offer().manifest_sha256());
  if (!hash) return refuse("manifest_sha256 is not 32 bytes");
  if (m.payload.at(0).size() > maxManifestBytes())  // the codec checked the layout
    return refuse("a manifest of " + std::to_string(m.payload.at(0).size()) + " bytes, above the limit");
  auto message = std::make_shared<proto::WireMessage>(std::move(m));
  (void)lane.submit([this, route, request, hash = *hash, message]() -> OffLoopLane::Then {
    const zmq::message_t& frame = message->payload.at(0);
    auto answer = std::make_shared<Result<OfferAnswer>>(
        checkOffer(*blobs, hash, std::span<const uint8_t>(static_cast<const uint8_t*>(frame.data()), frame.size()),
                   BundleLimits{.maxBytes = options.limits.maxBundleBytes}));
    return [this, route, request, hash, answer] {
      if (!answer->ok()) {
        log("bundle offer from " + proto::routingIdText(route) + ": " + answer->status().message());
        return sendError(route, v1::ErrorReply::BAD_MESSAGE, "bundle offer: " + answer->status().message(), request);
      }
      // Wanted from now on: the client's chunks come after this reply.
      proto::WireMessage reply;
      reply.envelope.set_request_id(request);
      v1::BlobsWanted* w = reply.envelope.mutable_blobs_wanted();
      w->set_manifest_sha256(bytesOf(hash));
      uint64_t wantedBytes = 0;
      for (const auto& [entry, file] : answer->value().wanted) {
        wantedBlobs[file.sha256] = file.size;
        w->add_entries(entry);
        wantedBytes += file.size;
      }
      log("manifest " + shortHex(hash) + "..: " + std::to_string(answer->value().files) + " files, " +
          std::to_string(w->entries_size()) + " blobs (" + std::to_string(wantedBytes) + " bytes) wanted");
      send(route, std::move(reply));
    };
  });
}

// The master answers chunks only when it refuses one.
void MasterServer::Impl::onBlobChunk(const std::string& route, proto::WireMessage&& m) {
  const v1::BlobChunk& c = m.envelope.blob_chunk();
  const uint64_t request = m.envelope.request_id();
  auto refuse = [&](const std::string& why) {
    log("blob upload from " + proto::routingIdText(route) + ": " + why);
    sendError(route, v1::ErrorReply::BAD_MESSAGE, why, request);
  };
  const std::optional<Sha256> hash = sha256FromBytes(c.sha256());
  if (!hash) return refuse("blob chunk: sha256 is not 32 bytes");
  if (blobs->has(*hash)) return;  // uploaded meanwhile by another client: content-addressed
  const auto wanted = wantedBlobs.find(*hash);
  if (wanted == wantedBlobs.end()) return refuse("blob " + shortHex(*hash) + "..: no offered manifest lists it");
  if (wanted->second != c.total_size())
    return refuse("blob " + shortHex(*hash) + "..: total_size " + std::to_string(c.total_size()) +
                  ", its manifest says " + std::to_string(wanted->second));
  // The write (and the last chunk's hash of the whole blob) on the lane, as for archives.
  auto message = std::make_shared<proto::WireMessage>(std::move(m));
  (void)lane.submit([this, route, request, hash = *hash, message]() -> OffLoopLane::Then {
    const v1::BlobChunk& chunk = message->envelope.blob_chunk();
    auto stored = std::make_shared<Result<bool>>(
        putUploadedChunk(*blobs, hash, chunk.offset(), chunk.total_size(), message->payload.at(0), options.beforeBlobVerify));
    return [this, route, request, hash, stored, total = chunk.total_size()] {
      if (!stored->ok()) {
        log("blob upload from " + proto::routingIdText(route) + ": " + stored->status().message());
        return sendError(route, v1::ErrorReply::BAD_MESSAGE, stored->status().message(), request);
      }
      if (!stored->value() || !wantedBlobs.erase(hash)) return;
      log("blob " + shortHex(hash) + "..: stored, " + std::to_string(total) + " bytes");
    };
  });
}

void MasterServer::Impl::onBlobRequest(const std::string& route, const v1::BlobChunkRequest& r, uint64_t request) {
  const std::optional<Sha256> hash = sha256FromBytes(r.sha256());
  if (!hash || !blobs->has(*hash)) {
    sendError(route, v1::ErrorReply::BAD_MESSAGE, "blob request for a blob this master does not have", request);
    return;
  }
  Result<ServedChunk> chunk = readServedChunk(*blobs, *hash, r.offset(), r.length());
  if (!chunk.ok()) return sendError(route, v1::ErrorReply::BAD_MESSAGE, chunk.status().message(), request);
  proto::WireMessage m;
  m.envelope.set_request_id(request);
  v1::BlobChunk* c = m.envelope.mutable_blob_chunk();
  c->set_sha256(r.sha256());
  c->set_offset(r.offset());
  c->set_total_size(chunk.value().total);
  m.payload.emplace_back(chunk.value().bytes.data(), chunk.value().bytes.size());
  send(route, std::move(m));
}

Result<std::vector<SceneFileBlob>> MasterServer::Impl::checkManifestBundle(const v1::BundleRef& ref) const {
  const std::optional<Sha256> hash = sha256FromBytes(ref.manifest_sha256());
  const std::optional<Sha256> archive = sha256FromBytes(ref.sha256());
  if (!hash || !archive) return Status::invalidArgument("submit: the bundle's manifest_sha256 or sha256 is not 32 bytes");
  if (!blobs->has(*hash)) return Status::invalidArgument("submit: the bundle's manifest was not offered (send bundle_offer first)");
  Result<std::vector<uint8_t>> bytes = blobs->readAll(*hash, maxManifestBytes());
  if (!bytes.ok()) return bytes.status().withContext("submit");
  if (bytes.value().size() != ref.manifest_size())
    return Status::invalidArgument("submit: manifest_size " + std::to_string(ref.manifest_size()) + ", the manifest has " +
                                   std::to_string(bytes.value().size()) + " bytes");
  Result<BundleManifest> manifest = decodeManifest(bytes.value());
  if (!manifest.ok()) return manifest.status().withContext("submit");
  const std::vector<ManifestFile>& files = manifest.value().files;
  if (ref.scene_path() != files.front().name)
    return Status::invalidArgument("submit: scene_path is not the manifest's first entry");
  if (ref.size() != manifestArchiveSize(manifest.value()))
    return Status::invalidArgument("submit: the bundle's size is not its manifest's archive size");
  size_t missing = 0;
  for (const ManifestFile& f : files) missing += blobs->has(f.sha256) ? 0 : 1;
  if (missing > 0)
    return Status::invalidArgument("submit: " + std::to_string(missing) + " of the manifest's " +
                                   std::to_string(files.size()) + " blobs were not uploaded");
  std::vector<SceneFileBlob> sceneFiles;
  for (const ManifestFile& f : files) sceneFiles.push_back({f.name, blobs->path(f.sha256)});
  return sceneFiles;
}

}  // namespace slabfarm::master
