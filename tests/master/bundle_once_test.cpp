// Bundles sent once (docs/bundles.md), through the public entry points: FarmClient submitting to
// a MasterServer on loopback. The first submit of a scene uploads every file; the second of the
// same scene uploads no scene bytes (also after a master restart on the same spool: the blobs
// are durable); changing one file uploads that file alone. An older worker asking for the
// archive gets the bytes makeSceneBundle packs. Bad manifests and blobs are refused in one line
// and the master goes on serving.
#include <gtest/gtest.h>

#include <mutex>

#include "farm_client.h"
#include "running_master.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/render_job.h"
#include "slabfarm/sha256.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;
using proto::WireMessage;
using namespace std::chrono_literals;

// The master's log lines, kept for the test.
struct LogLines {
  std::mutex mutex;
  std::vector<std::string> lines;
  std::function<void(MasterOptions&)> capture() {
    return [this](MasterOptions& o) {
      o.log = [this](const std::string& l) {
        std::lock_guard<std::mutex> lock(mutex);
        lines.push_back(l);
      };
    };
  }
  size_t count(const std::string& part) {
    std::lock_guard<std::mutex> lock(mutex);
    return size_t(std::count_if(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(part) != std::string::npos; }));
  }
};

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// A one-triangle OBJ and its .mtl, padded past two 1 MiB chunks.
fs::path writeScene(const fs::path& dir, const std::string& mtlNote) {
  fs::create_directories(dir);
  std::string mtl = "newmtl white\nKd 1 1 1\n# " + mtlNote + "\n";
  while (mtl.size() < (2u << 20) + 1000) mtl += "# padding to make the file span three chunks\n";
  writeText(dir / "tri.mtl", mtl);
  writeText(dir / "tri.obj", "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl white\nf 1 2 3\n");
  return dir / "tri.obj";
}

RenderJob smallJob() {
  return parseRenderJob("[render]\nsize = \"16x8\"\nsubpixels = 1\nlayers = \"default\"\nthreads = 1\n", "job").value();
}

client::Submitted submit(const std::string& endpoint, const fs::path& scene, const fs::path& out) {
  Result<client::FarmClient> c = client::FarmClient::connect(endpoint, 10s);
  EXPECT_TRUE(c.ok()) << c.status().message();
  Result<client::Submitted> s = c.value().submit(smallJob(), scene, out.string());
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? s.value() : client::Submitted{};
}

TEST(BundlesSentOnce, TheSecondSubmitOfASceneSendsNoSceneBytesAndAChangedFileOnlyItself) {
  const fs::path dir = scratch("bundle_once");
  const fs::path scene = writeScene(dir / "scene", "first");
  const uint64_t objBytes = fs::file_size(dir / "scene/tri.obj"), mtlBytes = fs::file_size(dir / "scene/tri.mtl");
  LogLines log;
  {
    RunningMaster master(dir / "spool", log.capture());
    const client::Submitted first = submit(master.endpoint(), scene, dir / "a.psd");
    EXPECT_EQ(first.jobId, "j1");
    EXPECT_EQ(first.files, 2u);
    EXPECT_EQ(first.blobsUploaded, 2u);
    EXPECT_EQ(first.bytesUploaded, objBytes + mtlBytes);
    EXPECT_EQ(log.count(": stored, "), 2u);  // the master's own count of blobs it received

    const client::Submitted second = submit(master.endpoint(), scene, dir / "b.psd");
    EXPECT_EQ(second.jobId, "j2");
    EXPECT_EQ(second.blobsUploaded, 0u);
    EXPECT_EQ(second.bytesUploaded, 0u);
    EXPECT_EQ(second.manifestSha256Hex, first.manifestSha256Hex);
    EXPECT_EQ(log.count(": stored, "), 2u);

    writeScene(dir / "scene", "second");  // the .mtl changes, the .obj does not
    const client::Submitted third = submit(master.endpoint(), scene, dir / "c.psd");
    EXPECT_EQ(third.jobId, "j3");
    EXPECT_EQ(third.blobsUploaded, 1u);
    EXPECT_EQ(third.bytesUploaded, fs::file_size(dir / "scene/tri.mtl"));
    EXPECT_NE(third.manifestSha256Hex, first.manifestSha256Hex);
    EXPECT_EQ(log.count(": stored, "), 3u);
  }
  // Started again on the same spool: the blobs are still there.
  RunningMaster master(dir / "spool", log.capture());
  const client::Submitted again = submit(master.endpoint(), scene, dir / "d.psd");
  EXPECT_EQ(again.jobId, "j4");
  EXPECT_EQ(again.blobsUploaded, 0u);
  EXPECT_EQ(again.bytesUploaded, 0u);
}

// A worker from before manifests fetches the archive its assignment's BundleRef names: the
// master packs it from the blobs, the same bytes makeSceneBundle makes.
TEST(BundlesSentOnce, AnOlderWorkerGetsTheArchivePackedFromTheBlobs) {
  const fs::path dir = scratch("bundle_archive");
  const fs::path scene = writeScene(dir / "scene", "archive");
  RunningMaster master(dir / "spool");
  const client::Submitted s = submit(master.endpoint(), scene, dir / "a.psd");
  ASSERT_EQ(s.jobId, "j1");
  const std::optional<Sha256> archive = sha256FromHex(s.bundleSha256Hex);
  ASSERT_TRUE(archive);
  Peer worker(master.endpoint(), "old-worker");
  std::string bytes;
  while (bytes.size() < s.bundleBytes) {
    WireMessage ask;
    ask.envelope.mutable_bundle_request()->set_sha256(std::string(archive->begin(), archive->end()));
    ask.envelope.mutable_bundle_request()->set_offset(bytes.size());
    ask.envelope.mutable_bundle_request()->set_length(1u << 20);
    worker.send(std::move(ask));
    std::optional<WireMessage> chunk = worker.next(v1::Envelope::kBundleChunk);
    ASSERT_TRUE(chunk) << "no chunk at " << bytes.size();
    ASSERT_EQ(chunk->envelope.bundle_chunk().total_size(), s.bundleBytes);
    bytes.append(static_cast<const char*>(chunk->payload.at(0).data()), chunk->payload.at(0).size());
  }
  Result<SceneBundle> packed = makeSceneBundle(scene);
  ASSERT_TRUE(packed.ok());
  EXPECT_EQ(bytes, std::string(packed.value().bytes.begin(), packed.value().bytes.end()));
}

std::string bytesOf(const Sha256& h) { return std::string(h.begin(), h.end()); }

// The one-line error the master answers `m` with.
std::string refusal(Peer& client, WireMessage&& m) {
  m.envelope.set_request_id(99);
  client.send(std::move(m));
  std::optional<WireMessage> e = client.next(v1::Envelope::kError);
  EXPECT_TRUE(e) << "no error reply";
  return e ? e->envelope.error().message() : std::string();
}

WireMessage offer(const Sha256& claimed, const std::vector<uint8_t>& manifest) {
  WireMessage m;
  m.envelope.mutable_bundle_offer()->set_manifest_sha256(bytesOf(claimed));
  m.payload.emplace_back(manifest.data(), manifest.size());
  return m;
}

WireMessage blobChunk(const Sha256& hash, const std::string& bytes, uint64_t total) {
  WireMessage m;
  m.envelope.mutable_blob_chunk()->set_sha256(bytesOf(hash));
  m.envelope.mutable_blob_chunk()->set_offset(0);
  m.envelope.mutable_blob_chunk()->set_total_size(total);
  m.payload.emplace_back(bytes.data(), bytes.size());
  return m;
}

TEST(BundlesSentOnce, BadManifestsAndBlobsAreRefusedInOneLineAndTheMasterGoesOn) {
  const fs::path dir = scratch("bundle_refusals");
  RunningMaster master(dir / "spool");
  Peer client(master.endpoint(), "client");
  const std::string real = "v 0 0 0\n";
  BundleManifest manifest;
  manifest.files.push_back({"a.obj", real.size(), sha256Of(std::span(reinterpret_cast<const uint8_t*>(real.data()), real.size()))});
  const std::vector<uint8_t> bytes = encodeManifest(manifest);
  const Sha256 hash = sha256Of(bytes);

  const std::vector<uint8_t> garbage = {'n', 'o', 't', ' ', 'a', ' ', 'm', 'a', 'n', 'i', 'f', 'e', 's', 't', '!', '!'};
  EXPECT_EQ(refusal(client, offer(sha256Of(garbage), garbage)),
            "bundle offer: manifest: not a slabfarm bundle manifest (no SFMANIFT header)");
  EXPECT_EQ(refusal(client, offer(sha256Of(garbage), bytes)),
            "bundle offer: the manifest hashes to " + shortHex(hash) + ".., not " + shortHex(sha256Of(garbage)) + "..");
  const Sha256 stranger = sha256Of(garbage);
  EXPECT_EQ(refusal(client, blobChunk(stranger, "x", 1)), "blob " + shortHex(stranger) + "..: no offered manifest lists it");

  // A good offer: the master wants the one blob; the wrong bytes under its hash are refused.
  WireMessage good = offer(hash, bytes);
  good.envelope.set_request_id(5);
  client.send(std::move(good));
  std::optional<WireMessage> wanted = client.next(v1::Envelope::kBlobsWanted);
  ASSERT_TRUE(wanted);
  ASSERT_EQ(wanted->envelope.blobs_wanted().entries_size(), 1);
  const Sha256 blob = manifest.files[0].sha256;
  const std::string forged(real.size(), 'z');
  const std::string hashed = refusal(client, blobChunk(blob, forged, forged.size()));
  const Sha256 forgedHash = sha256Of(std::span(reinterpret_cast<const uint8_t*>(forged.data()), forged.size()));
  EXPECT_EQ(hashed, "blob " + shortHex(blob) + "..: the uploaded bytes hash to " + shortHex(forgedHash) + "..");
  EXPECT_EQ(refusal(client, blobChunk(blob, real, real.size() + 1)),
            "blob " + shortHex(blob) + "..: total_size 9, its manifest says 8");

  // A submit before the blob is there.
  WireMessage submit;
  v1::JobSubmit* s = submit.envelope.mutable_submit();
  s->mutable_bundle()->set_sha256(bytesOf(blob));
  s->mutable_bundle()->set_size(manifestArchiveSize(manifest));
  s->mutable_bundle()->set_scene_path("a.obj");
  s->mutable_bundle()->set_manifest_sha256(bytesOf(hash));
  s->mutable_bundle()->set_manifest_size(bytes.size());
  s->set_output_pattern((dir / "x.psd").string());
  EXPECT_EQ(refusal(client, std::move(submit)), "submit: 1 of the manifest's 1 blobs were not uploaded");

  // Still serving.
  WireMessage ask;
  ask.envelope.mutable_status_request();
  client.send(std::move(ask));
  EXPECT_TRUE(client.next(v1::Envelope::kStatus));
}

}  // namespace
}  // namespace slabfarm::master
