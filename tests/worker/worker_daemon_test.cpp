// The worker daemon against a fake master written here (a ROUTER on tcp://127.0.0.1:* speaking
// the codec): hello and work_request on connecting; an assignment whose bundle is fetched in
// 1 MiB chunks with four requests outstanding, whose result rows equal a direct
// FrameRenderer::renderSlab byte for byte and carry idfile's PGM; a second slab from the cache;
// heartbeats while a slow slab renders; a cancel that stops a slab (no result); refusals and
// failures with their one-line texts; a silent master making the worker reconnect with a
// doubling back-off and hello again; garbage dropped while the worker keeps serving; bad
// options. Every wait has a deadline; the binary stays well under 20 s.
#include "worker_daemon.h"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "bundle_cache.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/scene_bundle.h"
#include "shader_inventory.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/scene.h"
#include "slabfarm/version.h"
#include "worker_test_support.h"

namespace slabfarm::worker {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using proto::WireMessage;

constexpr const char* kWorkerId = "w-test";

std::string bytesOf(const Sha256& h) { return std::string(h.begin(), h.end()); }
std::string bytesOf(const zmq::message_t& m) { return std::string(static_cast<const char*>(m.data()), m.size()); }
std::string bytesOf(const std::vector<uint8_t>& v) { return std::string(v.begin(), v.end()); }

// What the fake master received, with when.
struct Got {
  Clock::time_point at;
  std::string routingId;
  WireMessage message;
};

// The master's side: one ROUTER; answers bundle requests from the bundle it serves (holding
// them ~20 ms so that the worker's window shows), sends heartbeats while it waits, records
// every message.
class FakeMaster {
 public:
  FakeMaster() {
    EXPECT_TRUE(proto::configureSocket(router_).ok());
    router_.bind("tcp://127.0.0.1:*");
    endpoint_ = router_.get(zmq::sockopt::last_endpoint);
  }
  const std::string& endpoint() const { return endpoint_; }

  void serveBundle(const SceneBundle& b) {
    bundle_ = b.bytes;
    bundleHash_ = b.sha256;
  }
  // Blobs answered to blob_request at once, by hash (docs/bundles.md).
  void serveBlob(const Sha256& hash, std::string bytes) { blobs_[bytesOf(hash)] = std::move(bytes); }
  bool heartbeats = true;  // every heartbeatInterval, to the worker last heard from
  milliseconds heartbeatInterval{100};

  // The next message for which `want` holds, within `timeout` (others are recorded and, for
  // bundle requests, answered).
  std::optional<Got> next(const std::function<bool(const Got&)>& want, milliseconds timeout) {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      pump();
      zmq::pollitem_t item{router_.handle(), 0, ZMQ_POLLIN, 0};
      zmq::poll(&item, 1, milliseconds(5));
      std::optional<proto::Received> r = proto::recvFrom(router_, {}, zmq::recv_flags::dontwait);
      if (!r) continue;
      if (!r->message.ok()) {
        ADD_FAILURE() << "the worker sent a bad message: " << r->message.error().message;
        continue;
      }
      Got got{Clock::now(), r->routingId, std::move(r->message).value()};
      route_ = got.routingId;
      const v1::Envelope& e = got.message.envelope;
      bodies_.push_back(e.body_case());
      if (e.has_heartbeat()) heartbeatTimes_.push_back(got.at);
      if (e.has_hello()) helloTimes_.push_back(got.at);
      if (e.has_bundle_request()) {
        ++bundleRequests_;
        pending_.push_back({got.at, e.request_id(), e.bundle_request()});
        maxPending_ = std::max(maxPending_, pending_.size());
      }
      if (e.has_blob_request()) answerBlobRequest(e.request_id(), e.blob_request());
      if (want(got)) return got;
    }
    return std::nullopt;
  }
  std::optional<Got> nextBody(v1::Envelope::BodyCase body, milliseconds timeout) {
    return next([body](const Got& g) { return g.message.envelope.body_case() == body; }, timeout);
  }

  void send(WireMessage&& m) {
    ASSERT_FALSE(route_.empty()) << "no worker has spoken yet";
    proto::WireStatus st = proto::sendTo(router_, route_, std::move(m));
    ASSERT_TRUE(st.ok()) << st.error().message;
  }
  // Frames as they are, past the codec (garbage, other protocol versions).
  void sendRaw(std::vector<std::string> frames) {
    router_.send(zmq::buffer(route_), zmq::send_flags::sndmore);
    for (size_t i = 0; i < frames.size(); ++i)
      router_.send(zmq::buffer(frames[i]), i + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }

  size_t bundleRequests() const { return bundleRequests_; }
  size_t blobRequests() const { return blobRequests_; }
  size_t maxPending() const { return maxPending_; }
  const std::vector<Clock::time_point>& heartbeatTimes() const { return heartbeatTimes_; }
  const std::vector<Clock::time_point>& helloTimes() const { return helloTimes_; }
  const std::string& route() const { return route_; }
  size_t count(v1::Envelope::BodyCase body) const { return size_t(std::count(bodies_.begin(), bodies_.end(), body)); }

 private:
  struct Pending {
    Clock::time_point at;
    uint64_t requestId;
    v1::BundleChunkRequest request;
  };
  void answerBlobRequest(uint64_t id, const v1::BlobChunkRequest& r) {
    ++blobRequests_;
    const auto blob = blobs_.find(r.sha256());
    ASSERT_NE(blob, blobs_.end()) << "a blob request for a blob not served";
    ASSERT_LE(r.offset() + r.length(), blob->second.size());
    WireMessage m;
    m.envelope.set_request_id(id);
    v1::BlobChunk* c = m.envelope.mutable_blob_chunk();
    c->set_sha256(r.sha256());
    c->set_offset(r.offset());
    c->set_total_size(blob->second.size());
    m.payload.emplace_back(blob->second.data() + r.offset(), r.length());
    ASSERT_TRUE(proto::sendTo(router_, route_, std::move(m)).ok());
  }
  void pump() {
    const Clock::time_point now = Clock::now();
    if (heartbeats && !route_.empty() && now - lastHeartbeat_ >= heartbeatInterval) {
      lastHeartbeat_ = now;
      WireMessage m;
      m.envelope.mutable_heartbeat();
      (void)proto::sendTo(router_, route_, std::move(m));
    }
    while (!pending_.empty() && now - pending_.front().at >= milliseconds(20)) {
      const Pending p = pending_.front();
      pending_.erase(pending_.begin());
      EXPECT_EQ(p.request.sha256(), bytesOf(bundleHash_));
      EXPECT_LE(p.request.length(), 1u << 20);
      ASSERT_LE(p.request.offset() + p.request.length(), bundle_.size());
      WireMessage m;
      m.envelope.set_request_id(p.requestId);
      v1::BundleChunk* c = m.envelope.mutable_bundle_chunk();
      c->set_sha256(p.request.sha256());
      c->set_offset(p.request.offset());
      c->set_total_size(bundle_.size());
      m.payload.emplace_back(bundle_.data() + p.request.offset(), p.request.length());
      ASSERT_TRUE(proto::sendTo(router_, route_, std::move(m)).ok());
    }
  }

  zmq::context_t context_;
  zmq::socket_t router_{context_, zmq::socket_type::router};
  std::string endpoint_, route_;
  std::vector<uint8_t> bundle_;
  Sha256 bundleHash_{};
  std::vector<Pending> pending_;
  size_t maxPending_ = 0, bundleRequests_ = 0, blobRequests_ = 0;
  std::map<std::string, std::string> blobs_;
  std::vector<v1::Envelope::BodyCase> bodies_;
  std::vector<Clock::time_point> heartbeatTimes_, helloTimes_;
  Clock::time_point lastHeartbeat_{};
};

// runWorkerDaemon on its own thread, its log kept; stopped and joined on destruction.
class RunningWorker {
 public:
  explicit RunningWorker(WorkerDaemonOptions options) {
    options.log = [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(line);
    };
    thread_ = std::thread([this, options] { status_ = runWorkerDaemon(options, stop_); });
  }
  ~RunningWorker() {
    stop_ = true;
    thread_.join();
    EXPECT_TRUE(status_.isOk()) << status_.message();
  }
  bool logged(const std::string& part) const {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::any_of(lines_.begin(), lines_.end(), [&](const std::string& l) { return l.find(part) != std::string::npos; });
  }
  std::string log() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string all;
    for (const std::string& l : lines_) all += l + "\n";
    return all;
  }

 private:
  std::atomic<bool> stop_{false};
  std::thread thread_;
  Status status_;
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

class WorkerDaemonTest : public testing_support::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ::unsetenv("SLABFARM_SHADER_PATH");
    // The two-quad scene plus an unused 5 MiB + 17 bytes buffer, so that its bundle takes six
    // chunks (glTF loaders read every buffer, so it travels).
    scene_ = testing_support::writeTwoQuadGltf(dir_ / "src");
    nlohmann::json d = nlohmann::json::parse(testing_support::readFile(scene_));
    const size_t padBytes = (size_t{5} << 20) + 17;
    d["buffers"].push_back({{"byteLength", padBytes}, {"uri", "pad.bin"}});
    std::string pad(padBytes, '\0');
    for (size_t i = 0; i < pad.size(); ++i) pad[i] = char((i * 2654435761u) >> 13);
    testing_support::writeFile(scene_.parent_path() / "pad.bin", pad);
    testing_support::writeFile(scene_, d.dump(1));
    Result<SceneBundle> bundle = makeSceneBundle(scene_);
    ASSERT_TRUE(bundle.ok()) << bundle.status().message();
    bundle_ = std::move(bundle).value();
    ASSERT_GT(bundle_.bytes.size(), size_t{5} << 20);
    master_.serveBundle(bundle_);

    settings_.width = 32;
    settings_.height = 24;
    settings_.subpixels = 2;
    settings_.slabRows = 8;
    settings_.threads = 2;
    settings_.shaders = {{"idfile", {}}};
    Result<std::vector<ShaderIdentity>> builtIn = shaderIdentities({});
    ASSERT_TRUE(builtIn.ok()) << builtIn.status().message();
    for (const ShaderIdentity& s : builtIn.value()) available_[s.name] = s.sha256;
    ASSERT_EQ(available_.count("idfile"), 1u);
  }

  WorkerDaemonOptions options() const {
    WorkerDaemonOptions o;
    o.master = master_.endpoint();
    o.workerId = kWorkerId;
    o.cacheDir = dir_ / "cache";
    o.stagingDir = dir_ / "staging";
    o.threads = 2;
    o.heartbeat = milliseconds(100);
    o.deadAfter = milliseconds(1000);
    o.backoffMin = milliseconds(100);
    o.backoffMax = milliseconds(400);
    return o;
  }

  // An assignment of rows [y0, y1) of frame 0 with settings_ (every setting as text, the shaders
  // with the hashes in available_, or `hashes` where given).
  WireMessage assignment(uint32_t slab, uint32_t y0, uint32_t y1, const RenderSettings& s) const {
    WireMessage m;
    v1::SlabAssignment* a = m.envelope.mutable_assignment();
    a->set_job_id("job-1");
    a->set_frame(0);
    a->set_slab_index(slab);
    a->set_y0(y0);
    a->set_y1(y1);
    a->set_attempt(2);
    a->mutable_bundle()->set_sha256(bytesOf(bundle_.sha256));
    a->mutable_bundle()->set_size(bundle_.bytes.size());
    a->mutable_bundle()->set_scene_path(bundle_.sceneName);
    a->set_output_name("shot_0000.psd");
    for (const std::string& name : renderSettingNames()) {
      v1::KeyValue* kv = a->mutable_settings()->add_settings();
      kv->set_key(name);
      kv->set_value(renderSettingText(s, name));
    }
    for (const ShaderSpec& spec : s.shaders) {
      v1::ShaderUse* use = a->mutable_settings()->add_shaders();
      use->set_name(spec.nameOrPath);
      for (const auto& [k, v] : spec.params) {
        v1::KeyValue* kv = use->add_params();
        kv->set_key(k);
        kv->set_value(v);
      }
      auto it = available_.find(spec.nameOrPath);
      use->set_sha256(it == available_.end() ? std::string(32, '\x5a') : bytesOf(it->second));
    }
    return m;
  }

  // Hello and the first work request of a fresh connection.
  void expectHelloAndWorkRequest() {
    std::optional<Got> hello = master_.nextBody(v1::Envelope::kHello, milliseconds(5000));
    ASSERT_TRUE(hello) << "no hello";
    EXPECT_EQ(hello->routingId, kWorkerId);
    std::optional<Got> request = master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000));
    ASSERT_TRUE(request) << "no work request";
    EXPECT_EQ(request->message.envelope.work_request().credits(), 1u);
  }

  // The settings of a slab that takes about a second and a half: the probe plug-in sleeps in
  // every FillLayers call (and logs what it saw into a file of its own, which it insists on).
  RenderSettings slowSettings(const fs::path& shaderDir) {
    RenderSettings s = settings_;
    s.threads = 1;
    s.shaders = {{"fill_test_shader",
                  {{"mode", "setshade"}, {"sleep_us", "1500"}, {"out", (dir_ / "probe.log").string()}}}};
    Result<Sha256> sha = sha256OfFile(shaderDir / "fill_test_shader.so");
    EXPECT_TRUE(sha.ok()) << sha.status().message();
    if (sha.ok()) available_["fill_test_shader"] = sha.value();
    return s;
  }

  FakeMaster master_;
  fs::path scene_;
  SceneBundle bundle_;
  RenderSettings settings_;
  std::map<std::string, Sha256> available_;
};

void expectChannel(const v1::EncodedChannel& header, const zmq::message_t& frame, const EncodedRows& direct,
                   const std::string& what) {
  EXPECT_EQ(header.compression(), uint32_t(direct.compression)) << what;
  // Rows all of one length travel as uniform_row_length, other PackBits rows as their decoded
  // size (docs/protocol.md, "Row lengths"; farmlib's tests walk them back to the lengths).
  const bool uniform = std::all_of(direct.rowLengths.begin(), direct.rowLengths.end(),
                                   [&](uint32_t n) { return n == direct.rowLengths[0]; });
  EXPECT_EQ(header.has_uniform_row_length(), uniform) << what;
  if (header.has_packbits_row_bytes()) {
    EXPECT_EQ(direct.compression, PsdCompression::kRle) << what;
    EXPECT_EQ(header.row_lengths_size(), 0) << what;
  } else {
    const std::vector<uint32_t> lengths =
        header.has_uniform_row_length() ? std::vector<uint32_t>(direct.rowLengths.size(), header.uniform_row_length())
                                        : std::vector<uint32_t>(header.row_lengths().begin(), header.row_lengths().end());
    EXPECT_EQ(lengths, direct.rowLengths) << what;
  }
  EXPECT_TRUE(bytesOf(frame) == bytesOf(direct.bytes)) << what << ": rows differ";
}

// Checks a result's layers and composite against a direct render; returns the next frame index.
size_t expectSameLayers(const Got& result, const SlabResult& direct, const LayerRegistry& registry) {
  const v1::SlabResultHeader& h = result.message.envelope.result();
  const std::vector<zmq::message_t>& frames = result.message.payload;
  std::vector<uint32_t> expectedIndices;
  for (size_t i = 0; i < registry.layers().size(); ++i)
    if (slabCarriesLayer(registry.layers()[i])) expectedIndices.push_back(uint32_t(i));
  std::vector<uint32_t> indices;
  size_t next = 0;
  for (const v1::EncodedLayer& l : h.layers()) {
    indices.push_back(l.registry_index());
    EXPECT_EQ(l.channels_size(), 4);
    if (l.channels_size() != 4 || next + 4 > frames.size() || l.registry_index() >= direct.layers.size()) return frames.size();
    const EncodedLayerChannels& d = direct.layers[l.registry_index()];
    const std::string what = "layer " + std::to_string(l.registry_index());
    expectChannel(l.channels(0), frames[next++], d.alpha, what + " alpha");
    expectChannel(l.channels(1), frames[next++], d.red, what + " red");
    expectChannel(l.channels(2), frames[next++], d.green, what + " green");
    expectChannel(l.channels(3), frames[next++], d.blue, what + " blue");
  }
  EXPECT_EQ(indices, expectedIndices);
  EXPECT_FALSE(indices.empty());
  EXPECT_TRUE(h.has_composite());
  EXPECT_EQ(h.composite().channels_size(), 4);
  if (h.composite().channels_size() != 4 || next + 4 > frames.size()) return frames.size();
  expectChannel(h.composite().channels(0), frames[next++], direct.composite.alpha, "composite alpha");
  expectChannel(h.composite().channels(1), frames[next++], direct.composite.red, "composite red");
  expectChannel(h.composite().channels(2), frames[next++], direct.composite.green, "composite green");
  expectChannel(h.composite().channels(3), frames[next++], direct.composite.blue, "composite blue");
  return next;
}

TEST_F(WorkerDaemonTest, FetchesTheBundleRendersAndReturnsTheDirectRendersBytes) {
  RunningWorker worker(options());
  std::optional<Got> hello = master_.nextBody(v1::Envelope::kHello, milliseconds(5000));
  ASSERT_TRUE(hello) << "no hello";
  const v1::WorkerHello& h = hello->message.envelope.hello();
  EXPECT_EQ(hello->routingId, kWorkerId);
  EXPECT_EQ(h.worker_id(), kWorkerId);
  EXPECT_EQ(h.threads(), 2u);
  EXPECT_GT(h.memory_bytes(), 0u);
  EXPECT_FALSE(h.isa().empty()) << "Embree's kernels (avx2, sse4.2, ...)";
  EXPECT_EQ(h.version(), slabfarmVersion());
  EXPECT_EQ(h.git_commit(), slabfarmGitCommit());
  EXPECT_FALSE(h.git_commit().empty()) << "a commit or \"unknown\"";
  EXPECT_EQ(h.build_id(), "slabfarm " + slabfarmVersion() + " (" + slabfarmGitCommit() + ")");
  EXPECT_EQ(h.max_slabs_in_flight(), 1u);
  bool idfile = false;
  for (const v1::ShaderIdentity& s : h.shaders())
    if (s.name() == "idfile") idfile = s.sha256() == bytesOf(available_["idfile"]);
  EXPECT_TRUE(idfile) << "the hello lists idfile with its sha256";
  std::optional<Got> request = master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000));
  ASSERT_TRUE(request);
  EXPECT_EQ(request->message.envelope.work_request().credits(), 1u);

  master_.send(assignment(1, 8, 16, settings_));
  std::optional<Got> result = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(result) << "no result\n" << worker.log();
  // Six chunks, four asked for at once, none twice.
  EXPECT_EQ(master_.bundleRequests(), (bundle_.bytes.size() + (1u << 20) - 1) >> 20);
  EXPECT_EQ(master_.maxPending(), 4u);
  const v1::SlabResultHeader& r = result->message.envelope.result();
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r.job_id(), "job-1");
  EXPECT_EQ(r.frame(), 0);
  EXPECT_EQ(r.slab_index(), 1u);
  EXPECT_EQ(r.y0(), 8u);
  EXPECT_EQ(r.y1(), 16u);
  EXPECT_EQ(r.attempt(), 2u);
  EXPECT_FALSE(r.refused());
  EXPECT_TRUE(r.perspective());  // the scene has no camera: the default one is perspective
  EXPECT_EQ(r.statistics().rays_size(), kRenderRayKinds);

  // The same rows straight through core, beside a real output path.
  Result<Scene> scene = loadScene(scene_);
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  Result<std::unique_ptr<FrameRenderer>> direct = FrameRenderer::create(scene.value(), settings_);
  ASSERT_TRUE(direct.ok()) << direct.status().message();
  fs::create_directories(dir_ / "direct");
  direct.value()->setOutputPath((dir_ / "direct/shot_0000.psd").string());
  Result<SlabResult> slab = direct.value()->renderSlab(8, 16);
  ASSERT_TRUE(slab.ok()) << slab.status().message();
  size_t next = expectSameLayers(*result, slab.value(), direct.value()->layers());
  ASSERT_EQ(r.files_size(), 1);
  EXPECT_EQ(r.files(0).relative_name(), "shot_0000.ids.00008.pgm");
  ASSERT_EQ(next + 1, result->message.payload.size());
  EXPECT_EQ(bytesOf(result->message.payload[next]), testing_support::readFile(dir_ / "direct/shot_0000.ids.00008.pgm"));
  EXPECT_TRUE(direct.value()->finishShaders().isOk());

  // Ready again; the next slab of the job renders from the cache: no bundle request.
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000)));
  EXPECT_TRUE(fs::exists(dir_ / "cache" / toHex(bundle_.sha256) / "manifest"));
  const size_t requestsBefore = master_.bundleRequests();
  master_.send(assignment(2, 16, 24, settings_));
  std::optional<Got> second = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(second) << worker.log();
  EXPECT_TRUE(second->message.envelope.result().ok()) << second->message.envelope.result().error();
  EXPECT_EQ(second->message.envelope.result().files(0).relative_name(), "shot_0000.ids.00016.pgm");
  EXPECT_EQ(master_.bundleRequests(), requestsBefore);
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000)));
  EXPECT_TRUE(!fs::exists(dir_ / "staging") || fs::is_empty(dir_ / "staging"));
  EXPECT_EQ(master_.count(v1::Envelope::kHello), 1u);  // heartbeats kept it connected
}

// A manifest bundle (docs/bundles.md): the worker fetches the manifest and its blobs; a blob
// whose bytes are not its hash fails the slab in one line and the worker goes on; served right,
// the slab renders; the next slab of the scene asks for nothing.
TEST_F(WorkerDaemonTest, AManifestsBlobsAreFetchedVerifiedAndKept) {
  Result<SceneManifest> made = makeSceneManifest(scene_);
  ASSERT_TRUE(made.ok()) << made.status().message();
  const SceneManifest& m = made.value();
  master_.serveBlob(m.sha256, bytesOf(m.bytes));
  size_t pad = m.manifest.files.size();
  for (size_t i = 0; i < m.manifest.files.size(); ++i) {
    std::string bytes = testing_support::readFile(m.paths[i]);
    if (m.manifest.files[i].name == "shot/pad.bin") {
      pad = i;
      bytes[12345] ^= 1;  // the master's copy is damaged
    }
    master_.serveBlob(m.manifest.files[i].sha256, bytes);
  }
  ASSERT_LT(pad, m.manifest.files.size());
  auto manifestAssignment = [&](uint32_t slab, uint32_t y0, uint32_t y1) {
    WireMessage a = assignment(slab, y0, y1, settings_);
    a.envelope.mutable_assignment()->mutable_bundle()->set_manifest_sha256(bytesOf(m.sha256));
    a.envelope.mutable_assignment()->mutable_bundle()->set_manifest_size(m.bytes.size());
    return a;
  };
  RunningWorker worker(options());
  expectHelloAndWorkRequest();
  master_.send(manifestAssignment(0, 0, 8));
  std::optional<Got> failed = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(failed) << worker.log();
  const v1::SlabResultHeader& f = failed->message.envelope.result();
  EXPECT_FALSE(f.ok());
  EXPECT_FALSE(f.refused());
  testing_support::expectOneLine(f.error(), "blob " + shortHex(m.manifest.files[pad].sha256), "the bytes received hash to");
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000))) << "the worker goes on";

  master_.serveBlob(m.manifest.files[pad].sha256, testing_support::readFile(m.paths[pad]));
  master_.send(manifestAssignment(1, 8, 16));
  std::optional<Got> result = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(result) << worker.log();
  ASSERT_TRUE(result->message.envelope.result().ok()) << result->message.envelope.result().error();
  EXPECT_EQ(master_.bundleRequests(), 0u);
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000)));
  const size_t blobRequests = master_.blobRequests();
  master_.send(manifestAssignment(2, 16, 24));
  std::optional<Got> cached = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(cached) << worker.log();
  EXPECT_TRUE(cached->message.envelope.result().ok()) << cached->message.envelope.result().error();
  EXPECT_EQ(master_.blobRequests(), blobRequests) << "all of the scene was in the blob cache";
  EXPECT_TRUE(fs::exists(dir_ / "cache/scenes" / toHex(m.sha256) / "shot/pad.bin"));
}

TEST_F(WorkerDaemonTest, HeartbeatsKeepComingWhileASlabRenders) {
  WorkerDaemonOptions o = options();
  o.shaderPath = {SLABFARM_TEST_SHADER_DIR};
  o.threads = 1;
  const RenderSettings slow = slowSettings(SLABFARM_TEST_SHADER_DIR);
  RunningWorker worker(o);
  expectHelloAndWorkRequest();
  master_.send(assignment(1, 8, 16, slow));
  // Wait for the bundle, so that what follows is the render alone.
  ASSERT_TRUE(master_.next([&](const Got&) { return master_.bundleRequests() >= 6; }, milliseconds(5000)));
  const Clock::time_point renderFrom = Clock::now() + milliseconds(200);
  const size_t heartbeatsBefore = master_.heartbeatTimes().size();
  std::optional<Got> result = master_.nextBody(v1::Envelope::kResult, milliseconds(15000));
  ASSERT_TRUE(result) << worker.log();
  ASSERT_TRUE(result->message.envelope.result().ok()) << result->message.envelope.result().error();
  const Clock::time_point renderTo = result->at;
  ASSERT_GT(renderTo - renderFrom, milliseconds(800)) << "the slab rendered too fast for this test to mean anything";
  std::vector<Clock::time_point> during;
  for (size_t i = heartbeatsBefore; i < master_.heartbeatTimes().size(); ++i)
    if (master_.heartbeatTimes()[i] >= renderFrom && master_.heartbeatTimes()[i] <= renderTo)
      during.push_back(master_.heartbeatTimes()[i]);
  // Every 100 ms: allow a loaded machine three times that between two.
  ASSERT_GE(during.size(), 3u);
  EXPECT_LT(during.front() - renderFrom, milliseconds(300));
  for (size_t i = 1; i < during.size(); ++i) EXPECT_LT(during[i] - during[i - 1], milliseconds(300)) << "gap " << i;
  EXPECT_LT(renderTo - during.back(), milliseconds(300));
}

TEST_F(WorkerDaemonTest, HeartbeatsNameTheSlabInProgress) {
  WorkerDaemonOptions o = options();
  o.shaderPath = {SLABFARM_TEST_SHADER_DIR};
  const RenderSettings slow = slowSettings(SLABFARM_TEST_SHADER_DIR);
  RunningWorker worker(o);
  expectHelloAndWorkRequest();
  master_.send(assignment(3, 8, 16, slow));
  std::optional<Got> beat = master_.next(
      [](const Got& g) { return g.message.envelope.has_heartbeat() && g.message.envelope.heartbeat().slabs_size() == 1; },
      milliseconds(5000));
  ASSERT_TRUE(beat) << worker.log();
  const v1::Heartbeat& h = beat->message.envelope.heartbeat();
  EXPECT_EQ(h.worker_id(), kWorkerId);
  EXPECT_EQ(h.slabs(0).job_id(), "job-1");
  EXPECT_EQ(h.slabs(0).frame(), 0);
  EXPECT_EQ(h.slabs(0).slab_index(), 3u);
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kResult, milliseconds(15000))) << worker.log();
  // Once the result is out, heartbeats name no slab.
  std::optional<Got> idle = master_.nextBody(v1::Envelope::kHeartbeat, milliseconds(2000));
  ASSERT_TRUE(idle);
  EXPECT_EQ(idle->message.envelope.heartbeat().slabs_size(), 0);
}

TEST_F(WorkerDaemonTest, ACancelStopsTheSlabAndNoResultIsSent) {
  WorkerDaemonOptions o = options();
  o.shaderPath = {SLABFARM_TEST_SHADER_DIR};
  const RenderSettings slow = slowSettings(SLABFARM_TEST_SHADER_DIR);
  RunningWorker worker(o);
  expectHelloAndWorkRequest();
  master_.send(assignment(1, 8, 16, slow));
  ASSERT_TRUE(master_.next([&](const Got&) { return master_.bundleRequests() >= 6; }, milliseconds(5000)));
  // Rendering now: let it get going, then cancel.
  ASSERT_FALSE(master_.nextBody(v1::Envelope::kResult, milliseconds(400))) << "the slab ended before the cancel";
  WireMessage cancel;
  cancel.envelope.mutable_cancel()->set_job_id("job-1");
  cancel.envelope.mutable_cancel()->set_frame(0);
  cancel.envelope.mutable_cancel()->set_slab_index(1);
  master_.send(std::move(cancel));
  // The worker asks for work again once the slab in progress has ended; no result before it.
  std::optional<Got> next = master_.next(
      [](const Got& g) { return g.message.envelope.has_work_request() || g.message.envelope.has_result(); },
      milliseconds(10000));
  ASSERT_TRUE(next) << worker.log();
  EXPECT_TRUE(next->message.envelope.has_work_request()) << "a result of a cancelled slab was sent";
  EXPECT_FALSE(master_.nextBody(v1::Envelope::kResult, milliseconds(300)));
  EXPECT_TRUE(worker.logged("job job-1 frame 0 slab 1 (rows 8-16): cancelled by the master")) << worker.log();
  EXPECT_TRUE(!fs::exists(dir_ / "staging") || fs::is_empty(dir_ / "staging")) << [&] {
    std::string left;
    for (const auto& e : fs::recursive_directory_iterator(dir_ / "staging")) left += e.path().string() + "\n";
    return left;
  }();

  // A cancel of another slab changes nothing: the next slab renders and is sent.
  master_.send(assignment(2, 16, 24, settings_));
  WireMessage other;
  other.envelope.mutable_cancel()->set_job_id("job-1");
  other.envelope.mutable_cancel()->set_slab_index(7);
  master_.send(std::move(other));
  std::optional<Got> result = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(result) << worker.log();
  EXPECT_TRUE(result->message.envelope.result().ok());
}

TEST_F(WorkerDaemonTest, MissingOrDifferentShadersAreRefusalsBadSettingsFailures) {
  RunningWorker worker(options());
  expectHelloAndWorkRequest();
  RenderSettings s = settings_;
  s.shaders = {{"sparkle", {}}};
  master_.send(assignment(1, 8, 16, s));
  std::optional<Got> missing = master_.nextBody(v1::Envelope::kResult, milliseconds(5000));
  ASSERT_TRUE(missing);
  const v1::SlabResultHeader& m = missing->message.envelope.result();
  EXPECT_FALSE(m.ok());
  EXPECT_TRUE(m.refused());
  EXPECT_EQ(m.error(), "shader 'sparkle': this worker has no sparkle.so");
  EXPECT_EQ(m.slab_index(), 1u);
  EXPECT_EQ(m.attempt(), 2u);
  EXPECT_EQ(missing->message.payload.size(), 0u);
  EXPECT_EQ(master_.bundleRequests(), 0u);  // refused before fetching anything
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000)));

  WireMessage differs = assignment(2, 8, 16, settings_);
  Sha256 other = available_["idfile"];
  other[0] ^= 1;
  differs.envelope.mutable_assignment()->mutable_settings()->mutable_shaders(0)->set_sha256(bytesOf(other));
  master_.send(std::move(differs));
  std::optional<Got> different = master_.nextBody(v1::Envelope::kResult, milliseconds(5000));
  ASSERT_TRUE(different);
  EXPECT_TRUE(different->message.envelope.result().refused());
  EXPECT_EQ(different->message.envelope.result().error(),
            "shader 'idfile': this worker's idfile.so differs (sha256 " + shortHex(other) + ".. vs " +
                shortHex(available_["idfile"]) + "..)");
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000)));

  // A bad setting fails the slab (another worker would fail it too; not a refusal).
  WireMessage bad = assignment(3, 8, 16, settings_);
  for (v1::KeyValue& kv : *bad.envelope.mutable_assignment()->mutable_settings()->mutable_settings())
    if (kv.key() == "subpixels") kv.set_value("9");
  master_.send(std::move(bad));
  std::optional<Got> failed = master_.nextBody(v1::Envelope::kResult, milliseconds(5000));
  ASSERT_TRUE(failed);
  EXPECT_FALSE(failed->message.envelope.result().ok());
  EXPECT_FALSE(failed->message.envelope.result().refused());
  EXPECT_EQ(failed->message.envelope.result().error(), "setting 'subpixels' = '9': must be 1..8");
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000)));

  // Rows past the image: the slab runner's one line, with the slab's place.
  master_.send(assignment(4, 16, 30, settings_));
  std::optional<Got> rows = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(rows);
  EXPECT_FALSE(rows->message.envelope.result().ok());
  testing_support::expectOneLine(rows->message.envelope.result().error(), "job job-1, frame 0, rows 16..30: ",
                                 "rows must satisfy y0 < y1 <= height 24");
}

TEST_F(WorkerDaemonTest, ASilentMasterMeansReconnectingWithADoublingBackOff) {
  WorkerDaemonOptions o = options();
  o.deadAfter = milliseconds(300);
  o.backoffMin = milliseconds(100);
  o.backoffMax = milliseconds(1600);
  master_.heartbeats = false;
  RunningWorker worker(o);
  // Hellos at t0, then after 300 + 100, 300 + 200, 300 + 400 ms of silence (and back-off).
  for (int i = 0; i < 4; ++i)
    ASSERT_TRUE(master_.nextBody(v1::Envelope::kHello, milliseconds(5000))) << "hello " << i << "\n" << worker.log();
  const std::vector<Clock::time_point>& t = master_.helloTimes();
  const milliseconds expected[] = {milliseconds(400), milliseconds(500), milliseconds(700)};
  for (int i = 0; i < 3; ++i) {
    const auto gap = std::chrono::duration_cast<milliseconds>(t[i + 1] - t[i]);
    EXPECT_GE(gap, expected[i] - milliseconds(20)) << "gap " << i;
    EXPECT_LT(gap, expected[i] + milliseconds(600)) << "gap " << i;
  }
  EXPECT_EQ(master_.route(), kWorkerId);  // the same routing id on every connection
  EXPECT_TRUE(worker.logged("silent for 300 ms: reconnecting in 400 ms")) << worker.log();

  // Heard from again: it stays connected, and its back-off starts from the minimum again.
  master_.heartbeats = true;
  EXPECT_FALSE(master_.nextBody(v1::Envelope::kHello, milliseconds(1000))) << worker.log();
  master_.heartbeats = false;
  const Clock::time_point silentFrom = Clock::now();
  std::optional<Got> again = master_.nextBody(v1::Envelope::kHello, milliseconds(5000));
  ASSERT_TRUE(again);
  EXPECT_LT(again->at - silentFrom, milliseconds(1200)) << "the back-off did not start again at 100 ms";
  std::optional<Got> request = master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(2000));
  ASSERT_TRUE(request);
}

TEST_F(WorkerDaemonTest, GarbageFromTheMasterIsDroppedAndTheWorkerKeepsServing) {
  RunningWorker worker(options());
  expectHelloAndWorkRequest();
  master_.sendRaw({"not an envelope"});
  master_.sendRaw({""});
  v1::Envelope wrongVersion;
  wrongVersion.set_protocol_version(7);
  wrongVersion.mutable_heartbeat();
  master_.sendRaw({wrongVersion.SerializeAsString()});
  WireMessage notForWorkers;
  notForWorkers.envelope.mutable_submitted()->set_job_id("j1");
  master_.send(std::move(notForWorkers));
  WireMessage chunk;
  chunk.envelope.mutable_bundle_chunk()->set_sha256(std::string(32, '\x01'));
  chunk.envelope.mutable_bundle_chunk()->set_total_size(3);
  chunk.payload.emplace_back("abc", 3);
  master_.send(std::move(chunk));
  WireMessage cancelUnknown;
  cancelUnknown.envelope.mutable_cancel()->set_job_id("nobody");
  cancelUnknown.envelope.mutable_cancel()->set_whole_job(true);
  master_.send(std::move(cancelUnknown));
  WireMessage error;
  error.envelope.mutable_error()->set_code(v1::ErrorReply::BAD_MESSAGE);
  error.envelope.mutable_error()->set_message("line one\nline two");
  master_.send(std::move(error));
  WireMessage noHash = assignment(9, 0, 8, settings_);
  noHash.envelope.mutable_assignment()->mutable_bundle()->set_sha256("short");
  master_.send(std::move(noHash));
  std::optional<Got> refused = master_.nextBody(v1::Envelope::kResult, milliseconds(5000));
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->message.envelope.result().error(), "bundle sha256: 5 bytes, expected 32");
  ASSERT_TRUE(master_.nextBody(v1::Envelope::kWorkRequest, milliseconds(5000)));

  // Still serving: a real slab renders.
  master_.send(assignment(1, 0, 8, settings_));
  std::optional<Got> result = master_.nextBody(v1::Envelope::kResult, milliseconds(10000));
  ASSERT_TRUE(result) << worker.log();
  EXPECT_TRUE(result->message.envelope.result().ok()) << result->message.envelope.result().error();
  EXPECT_EQ(master_.count(v1::Envelope::kHello), 1u);
  for (const char* line : {"dropped a message: header frame (15 bytes) is not a slabfarm.v1.Envelope",
                           "dropped a message: empty header frame", "dropped a message: protocol version 7, this build speaks 1",
                           "dropped a submitted message: not one a worker takes",
                           "dropped a bundle chunk this worker is not fetching", "error BAD_MESSAGE: 'line one'"})
    EXPECT_TRUE(worker.logged(line)) << line << "\n" << worker.log();
}

TEST(WorkerDaemonOptionsTest, BadOptionsAreErrors) {
  std::atomic<bool> stop{true};
  WorkerDaemonOptions o;
  o.cacheDir = ::testing::TempDir() + "/worker-daemon-options-cache";
  o.stagingDir = ::testing::TempDir() + "/worker-daemon-options-staging";
  auto error = [&](WorkerDaemonOptions bad) { return runWorkerDaemon(bad, stop).message(); };
  WorkerDaemonOptions x = o;
  x.cacheDir.clear();
  EXPECT_EQ(error(x), "worker: no bundle cache folder");
  x = o;
  x.heartbeat = milliseconds(3000);
  EXPECT_EQ(error(x), "worker: dead after 3000 ms: must be longer than the heartbeat 3000 ms");
  x = o;
  x.backoffMax = milliseconds(10);
  EXPECT_EQ(error(x), "worker: back-off 1000 ms to 10 ms: must satisfy 0 < min <= max");
  x = o;
  x.workerId = std::string("a\nb");
  EXPECT_EQ(error(x), "worker id 'a?b': control characters");
  x = o;
  x.master = "nonsense";
  EXPECT_EQ(error(x).rfind("worker: master nonsense: ", 0), 0u) << error(x);
  // Good options and `stop` already set: it connects, says hello into the void and returns.
  EXPECT_TRUE(runWorkerDaemon(o, stop).isOk());
}

}  // namespace
}  // namespace slabfarm::worker
