// Nothing heavy on the master's socket thread (docs/master.md, "What runs where"): a submit's
// check, a blob's verification and an archive's packing for an older worker each run on the
// off-loop lane (off_loop_lane.h). With each held there (MasterOptions::beforeSubmitCheck,
// beforeBlobVerify, beforeArchivePack), `status` is answered and the master's heartbeats go on;
// a submit that arrives while its last blob is verified waits for it and is accepted; the
// answers (the job's id, the archive's bytes) come once released.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "held_hooks.h"
#include "running_master.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/render_job.h"
#include "slabfarm/scene_bundle.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;
using proto::WireMessage;

std::string bytesOf(const Sha256& h) { return std::string(h.begin(), h.end()); }

// A one-triangle OBJ scene in `dir`, as a client's manifest.
SceneManifest triangleScene(const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream(dir / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  Result<SceneManifest> m = makeSceneManifest(dir / "tri.obj");
  EXPECT_TRUE(m.ok()) << m.status().message();
  return std::move(m).value();
}

// The manifest offered; every blob is wanted (a fresh spool).
void offer(Peer& client, const SceneManifest& scene) {
  WireMessage m;
  m.envelope.set_request_id(3);
  m.envelope.mutable_bundle_offer()->set_manifest_sha256(bytesOf(scene.sha256));
  m.payload.emplace_back(scene.bytes.data(), scene.bytes.size());
  client.send(std::move(m));
  std::optional<WireMessage> wanted = client.next(v1::Envelope::kBlobsWanted);
  ASSERT_TRUE(wanted) << "no blobs_wanted";
  ASSERT_EQ(size_t(wanted->envelope.blobs_wanted().entries_size()), scene.manifest.files.size());
}

// Each blob as one chunk (the files are small).
void sendBlobs(Peer& client, const SceneManifest& scene) {
  for (size_t i = 0; i < scene.paths.size(); ++i) {
    const std::string bytes = readFile(scene.paths[i]);
    WireMessage m;
    m.envelope.set_request_id(4);
    v1::BlobChunk* c = m.envelope.mutable_blob_chunk();
    c->set_sha256(bytesOf(scene.manifest.files[i].sha256));
    c->set_offset(0);
    c->set_total_size(bytes.size());
    m.payload.emplace_back(bytes.data(), bytes.size());
    client.send(std::move(m));
  }
}

void sendSubmit(Peer& client, const SceneManifest& scene, const fs::path& out) {
  WireMessage m;
  m.envelope.set_request_id(7);
  v1::JobSubmit* s = m.envelope.mutable_submit();
  setJobSubmitSettings(
      *s, parseRenderJob("[render]\nsize = \"16x8\"\nsubpixels = 1\nlayers = \"default\"\nthreads = 1\n", "job").value().settings);
  s->mutable_bundle()->set_sha256(bytesOf(scene.archiveSha256));
  s->mutable_bundle()->set_size(scene.archiveSize);
  s->mutable_bundle()->set_scene_path(scene.sceneName);
  s->mutable_bundle()->set_manifest_sha256(bytesOf(scene.sha256));
  s->mutable_bundle()->set_manifest_size(scene.bytes.size());
  s->set_output_pattern(out.string());
  client.send(std::move(m));
}

// The submit's answer: the job's id, "error: ..." when refused, empty when none came in time.
std::string submitAnswer(Peer& client) {
  for (int i = 0; i < 200; ++i) {
    std::optional<proto::Received> r = proto::recvFrom(client.socket);
    if (!r) return "";
    if (!r->message.ok()) continue;
    const v1::Envelope& e = r->message.value().envelope;
    if (e.body_case() == v1::Envelope::kSubmitted) return e.submitted().job_id();
    if (e.body_case() == v1::Envelope::kError) return "error: " + e.error().message();
  }
  return "";
}

// A master with one lane step held (`which`, MasterOptions) and a 100 ms heartbeat, a client,
// and a worker that said hello; the scene uploaded by upload(). Members in order: the hold is
// released before the master stops, whatever assertion ended the test.
struct HeldFarm {
  HeldFarm(const std::string& name, std::function<void()> MasterOptions::*which)
      : dir(scratch(name)),
        scene(triangleScene(dir / "scene")),
        master(dir / "spool",
               [this, which](MasterOptions& o) {
                 held.hookLane(o, which);
                 o.heartbeat = 100ms;
               }),
        client(master.endpoint(), "client"),
        worker(master.endpoint(), "worker") {
    client.socket.set(zmq::sockopt::rcvtimeo, 1000);
    worker.socket.set(zmq::sockopt::rcvtimeo, 1000);
    WireMessage hello;
    hello.envelope.mutable_hello()->set_worker_id("fake");
    hello.envelope.mutable_hello()->set_threads(1);
    hello.envelope.mutable_hello()->set_max_slabs_in_flight(1);
    worker.send(std::move(hello));
  }
  void upload() {
    offer(client, scene);
    sendBlobs(client, scene);
  }

  const fs::path dir;
  const SceneManifest scene;
  HeldWrites held;
  RunningMaster master;
  ReleaseAtEnd releaser{held};
  Peer client, worker;
};

TEST(OffLoop, AnswersWhileASubmitIsCheckedAndGivesItsIdOnlyAfter) {
  HeldFarm farm("offloop_submit", &MasterOptions::beforeSubmitCheck);
  farm.upload();
  sendSubmit(farm.client, farm.scene, farm.dir / "out.psd");
  ASSERT_TRUE(farm.held.waitEntered(10s)) << "the submit's check never started";
  expectServingWhileHeld(farm.client, farm.worker, "a submit is checked");
  farm.client.socket.set(zmq::sockopt::rcvtimeo, 300);
  EXPECT_EQ(submitAnswer(farm.client), "") << "answered before its check ran";
  farm.held.release();
  farm.client.socket.set(zmq::sockopt::rcvtimeo, 10000);
  EXPECT_EQ(submitAnswer(farm.client), "j1");
}

TEST(OffLoop, ASubmitRacingItsLastBlobWaitsForItAndIsAccepted) {
  HeldFarm farm("offloop_blob", &MasterOptions::beforeBlobVerify);
  farm.upload();
  ASSERT_TRUE(farm.held.waitEntered(10s)) << "the blob's verification never started";
  sendSubmit(farm.client, farm.scene, farm.dir / "out.psd");
  // The same client's status requests are answered: the loop has read the submit behind them.
  expectServingWhileHeld(farm.client, farm.worker, "a blob is verified");
  farm.client.socket.set(zmq::sockopt::rcvtimeo, 300);
  EXPECT_EQ(submitAnswer(farm.client), "") << "the submit was answered before its blob was stored";
  EXPECT_EQ(farm.held.logged(": stored, "), -1);
  farm.held.release();
  farm.client.socket.set(zmq::sockopt::rcvtimeo, 10000);
  EXPECT_EQ(submitAnswer(farm.client), "j1");
  EXPECT_LT(farm.held.logged(": stored, "), farm.held.logged("job j1 submitted"));
}

TEST(OffLoop, AnswersWhileAnArchiveIsPackedForAnOlderWorkerThenServesIt) {
  HeldFarm farm("offloop_pack", &MasterOptions::beforeArchivePack);
  farm.upload();
  sendSubmit(farm.client, farm.scene, farm.dir / "out.psd");
  farm.client.socket.set(zmq::sockopt::rcvtimeo, 10000);
  ASSERT_EQ(submitAnswer(farm.client), "j1");
  farm.client.socket.set(zmq::sockopt::rcvtimeo, 1000);
  Peer old(farm.master.endpoint(), "old-worker");
  auto ask = [&](uint64_t offset) {
    WireMessage m;
    m.envelope.mutable_bundle_request()->set_sha256(bytesOf(farm.scene.archiveSha256));
    m.envelope.mutable_bundle_request()->set_offset(offset);
    m.envelope.mutable_bundle_request()->set_length(1u << 20);
    old.send(std::move(m));
  };
  ask(0);
  ASSERT_TRUE(farm.held.waitEntered(10s)) << "the archive's packing never started";
  expectServingWhileHeld(farm.client, farm.worker, "an archive is packed");
  old.socket.set(zmq::sockopt::rcvtimeo, 300);
  EXPECT_FALSE(old.next(v1::Envelope::kBundleChunk)) << "a chunk of an archive not packed yet";
  farm.held.release();
  old.socket.set(zmq::sockopt::rcvtimeo, 10000);
  std::string bytes;
  for (;;) {
    std::optional<WireMessage> chunk = old.next(v1::Envelope::kBundleChunk);
    ASSERT_TRUE(chunk) << "no chunk at " << bytes.size();
    bytes.append(static_cast<const char*>(chunk->payload.at(0).data()), chunk->payload.at(0).size());
    if (bytes.size() >= chunk->envelope.bundle_chunk().total_size()) break;
    ask(bytes.size());
  }
  Result<SceneBundle> packed = makeSceneBundle(farm.scene.paths.front());
  ASSERT_TRUE(packed.ok()) << packed.status().message();
  EXPECT_EQ(bytes, std::string(packed.value().bytes.begin(), packed.value().bytes.end()));
}

}  // namespace
}  // namespace slabfarm::master
