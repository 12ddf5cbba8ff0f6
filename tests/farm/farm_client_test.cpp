// FarmClient against a fake master: the manifest offer, the blobs' upload and the submit, replies turned into
// plain values, the master's errors, stale replies skipped, timeouts, and wait().
#include "farm_client.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <future>
#include <thread>
#include <random>

#include "fake_master.h"
#include "slabfarm/bundle_manifest.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/render_job.h"
#include "slabfarm/sha256.h"

namespace slabfarm::client {
namespace {

using testing::FakeMaster;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("slabfarm-client-test-" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

// A one-triangle OBJ whose .mtl is padded past two bundle chunks with comment lines.
std::filesystem::path writeScene(const TempDir& dir) {
  std::string mtl = "newmtl white\nKd 1 1 1\n";
  while (mtl.size() < 2 * kBundleChunkBytes + 1000) mtl += "# padding to make the bundle span three chunks\n";
  writeFile(dir.path() / "tri.mtl", mtl);
  writeFile(dir.path() / "tri.obj", "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl white\nf 1 2 3\n");
  return dir.path() / "tri.obj";
}

proto::WireMessage statusReply(const std::string& job, v1::JobStatus::State state, uint64_t slabsDone = 0) {
  proto::WireMessage m;
  v1::JobStatus* s = m.envelope.mutable_status()->add_jobs();
  s->set_job_id(job);
  s->set_state(state);
  s->set_slabs_done(slabsDone);
  s->set_slabs_total(4);
  s->set_frames_total(1);
  s->set_frames_done(state == v1::JobStatus::DONE ? 1 : 0);
  if (state == v1::JobStatus::DONE) s->add_outputs("/out/shot_0000.psd");
  if (state == v1::JobStatus::FAILED) s->set_error("frame 0 slab 1 (rows 8-16) failed on 3 workers: boom");
  return m;
}

proto::WireMessage errorReply(const std::string& text) {
  proto::WireMessage m;
  m.envelope.mutable_error()->set_code(v1::ErrorReply::UNKNOWN_JOB);
  m.envelope.mutable_error()->set_message(text);
  return m;
}

FarmClient connected(const std::string& endpoint, std::chrono::milliseconds timeout = 5s) {
  Result<FarmClient> c = FarmClient::connect(endpoint, timeout);
  EXPECT_TRUE(c.ok()) << c.status().message();
  return std::move(c).value();
}

// A fake master's answer to a bundle_offer: it lacks the manifest's entries `wanted`.
proto::WireMessage blobsWanted(const proto::WireMessage& offer, const std::vector<uint32_t>& wanted) {
  proto::WireMessage r;
  r.envelope.mutable_blobs_wanted()->set_manifest_sha256(offer.envelope.bundle_offer().manifest_sha256());
  for (uint32_t i : wanted) r.envelope.mutable_blobs_wanted()->add_entries(i);
  return r;
}

TEST(FarmClient, SubmitOffersTheManifestUploadsTheWantedBlobsInOrderThenTheJob) {
  TempDir dir;
  const std::filesystem::path scene = writeScene(dir);
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_bundle_offer()) out.push_back(blobsWanted(m, {1}));  // the .mtl only
    if (m.envelope.has_submit()) {
      proto::WireMessage r;
      r.envelope.mutable_submitted()->set_job_id("j1");
      out.push_back(std::move(r));
    }
    return out;
  });
  FarmClient client = connected(master.endpoint());
  RenderJob job;
  ASSERT_TRUE(applyRenderSetting(job.settings, "subpixels", "2").isOk());
  job.settings.shaders.push_back(ShaderSpec{"idfile", {}});
  Result<Submitted> s = client.submit(job, scene, "/farm/out/shot_####.psd", 5);
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s.value().jobId, "j1");

  std::vector<testing::Recorded> got = master.received();
  ASSERT_EQ(got.size(), 6u) << "the check, the offer, the .mtl's three chunks and the submit";
  // First the settings alone, checked against the master's limits before the scene is read.
  ASSERT_TRUE(got[0].envelope.has_submit());
  EXPECT_TRUE(got[0].envelope.submit().check_only());
  EXPECT_FALSE(got[0].envelope.submit().has_bundle());
  got.erase(got.begin());
  ASSERT_TRUE(got[0].envelope.has_bundle_offer());
  ASSERT_EQ(got[0].payload.size(), 1u);
  const std::string& manifestBytes = got[0].payload[0];
  const auto manifestSpan = std::span(reinterpret_cast<const uint8_t*>(manifestBytes.data()), manifestBytes.size());
  const Sha256 manifestHash = sha256Of(manifestSpan);
  EXPECT_EQ(got[0].envelope.bundle_offer().manifest_sha256(), std::string(reinterpret_cast<const char*>(manifestHash.data()), 32));
  Result<BundleManifest> manifest = decodeManifest(manifestSpan);
  ASSERT_TRUE(manifest.ok()) << manifest.status().message();
  ASSERT_EQ(manifest.value().files.size(), 2u);
  EXPECT_EQ(manifest.value().files[0].name, "tri.obj");
  EXPECT_EQ(manifest.value().files[1].name, "tri.mtl");
  std::string blob;
  for (size_t i = 1; i < 4; ++i) {
    ASSERT_TRUE(got[i].envelope.has_blob_chunk()) << i;
    const v1::BlobChunk& c = got[i].envelope.blob_chunk();
    EXPECT_EQ(c.offset(), blob.size());
    ASSERT_EQ(got[i].payload.size(), 1u);
    EXPECT_LE(got[i].payload[0].size(), kBundleChunkBytes);
    blob += got[i].payload[0];
    EXPECT_EQ(c.total_size(), manifest.value().files[1].size);
    EXPECT_EQ(c.sha256(), std::string(reinterpret_cast<const char*>(manifest.value().files[1].sha256.data()), 32));
  }
  EXPECT_EQ(sha256Of({reinterpret_cast<const uint8_t*>(blob.data()), blob.size()}), manifest.value().files[1].sha256);
  EXPECT_EQ(s.value().blobsUploaded, 1u);
  EXPECT_EQ(s.value().bytesUploaded, blob.size());
  EXPECT_EQ(s.value().files, 2u);

  ASSERT_TRUE(got[4].envelope.has_submit());
  const v1::JobSubmit& sub = got[4].envelope.submit();
  EXPECT_EQ(sub.bundle().manifest_sha256(), got[0].envelope.bundle_offer().manifest_sha256());
  EXPECT_EQ(sub.bundle().manifest_size(), manifestBytes.size());
  // The archive the files pack into, for older workers: what makeSceneBundle makes.
  Result<SceneBundle> archive = makeSceneBundle(scene);
  ASSERT_TRUE(archive.ok());
  EXPECT_EQ(sub.bundle().sha256(), std::string(reinterpret_cast<const char*>(archive.value().sha256.data()), 32));
  EXPECT_EQ(sub.bundle().size(), archive.value().bytes.size());
  EXPECT_EQ(s.value().bundleSha256Hex, toHex(archive.value().sha256));
  EXPECT_EQ(sub.bundle().scene_path(), "tri.obj");
  EXPECT_EQ(sub.output_pattern(), "/farm/out/shot_####.psd");
  EXPECT_EQ(sub.priority(), 5);
  ASSERT_TRUE(sub.has_settings()) << "the settings travel as JobSettings";
  Result<RenderSettings> back = jobSubmitSettings(sub);  // what the master reads
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back.value().subpixels, 2);
  ASSERT_EQ(back.value().shaders.size(), 1u);
  EXPECT_EQ(back.value().shaders[0].nameOrPath, "idfile");
}

// A relative output is the master's to resolve (under its first output root,
// docs/output-roots.md); an empty one is refused here.
TEST(FarmClient, SubmitRefusesAnEmptyOutputAndAnUnreadableScene) {
  TempDir dir;
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out(m.envelope.has_submit() ? 1 : 0);
    if (!out.empty()) out[0].envelope.mutable_submitted();  // the check passes
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<Submitted> empty = client.submit(RenderJob{}, writeScene(dir), "");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().message(), "output: empty (give a path under the master's output roots)");
  Result<Submitted> missing = client.submit(RenderJob{}, dir.path() / "nope.gltf", "/out/a.psd");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("nope.gltf"), std::string::npos) << missing.status().message();
  const std::vector<testing::Recorded> got = master.received();
  ASSERT_EQ(got.size(), 1u) << "only the check is sent for a job refused here";
  EXPECT_TRUE(got[0].envelope.submit().check_only());
}

// The check's answers (docs/limits.md): LIMIT_EXCEEDED ends the submit before the scene is read
// or offered; any other refusal (an older master reading it as a submit without its bundle)
// lets the submit go on.
TEST(FarmClient, ACheckOverTheMastersLimitsEndsTheSubmitBeforeTheSceneIsOffered) {
  TempDir dir;
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_submit()) {
      proto::WireMessage r;
      r.envelope.mutable_error()->set_code(v1::ErrorReply::LIMIT_EXCEEDED);
      r.envelope.mutable_error()->set_message("size 300000x300000: a frame exceeds max-frame-bytes (8 GiB)");
      out.push_back(std::move(r));
    }
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<Submitted> s = client.submit(RenderJob{}, writeScene(dir), "/out/a.psd");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message(),
            "master " + master.endpoint() + ": size 300000x300000: a frame exceeds max-frame-bytes (8 GiB)");
  EXPECT_EQ(master.received().size(), 1u) << "the check only: no offer, no blob";
}

TEST(FarmClient, AnOlderMastersRefusalOfTheCheckLetsTheSubmitGoOn) {
  TempDir dir;
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_bundle_offer()) out.push_back(blobsWanted(m, {}));
    if (m.envelope.has_submit()) {
      proto::WireMessage r;
      if (m.envelope.submit().check_only()) {  // what a master before the field answers
        r.envelope.mutable_error()->set_code(v1::ErrorReply::REFUSED);
        r.envelope.mutable_error()->set_message("submit: the scene bundle was not uploaded");
      } else {
        r.envelope.mutable_submitted()->set_job_id("j7");
      }
      out.push_back(std::move(r));
    }
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<Submitted> s = client.submit(RenderJob{}, writeScene(dir), "/out/a.psd");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s.value().jobId, "j7");
}

TEST(FarmClient, AChunkRefusedByTheMasterFailsTheSubmit) {
  TempDir dir;
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_submit() && m.envelope.submit().check_only()) out.emplace_back().envelope.mutable_submitted();
    if (m.envelope.has_bundle_offer()) out.push_back(blobsWanted(m, {0, 1}));
    if (m.envelope.has_blob_chunk() && m.envelope.blob_chunk().offset() > 0)
      out.push_back(errorReply("bundle 1a2b3c4d: chunk at 1048576: disk full"));
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<Submitted> s = client.submit(RenderJob{}, writeScene(dir), "/out/a.psd");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message(), "master " + master.endpoint() + ": bundle 1a2b3c4d: chunk at 1048576: disk full");
}

TEST(FarmClient, StatusCancelAndWorkersBecomePlainValues) {
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_status_request()) {
      proto::WireMessage r = statusReply("j1", v1::JobStatus::DONE, 4);
      *r.envelope.mutable_status()->add_jobs() = statusReply("j2", v1::JobStatus::FAILED).envelope.status().jobs(0);
      out.push_back(std::move(r));
    } else if (m.envelope.has_job_cancel()) {
      out.push_back(statusReply(m.envelope.job_cancel().job_id(), v1::JobStatus::CANCELLED));
    } else if (m.envelope.has_list_workers()) {
      proto::WireMessage r;
      v1::WorkerStatus* w = r.envelope.mutable_workers()->add_workers();
      w->set_alive(true);
      w->set_slabs_in_flight(1);
      w->set_milliseconds_since_heartbeat(420);
      v1::WorkerHello* h = w->mutable_hello();
      h->set_worker_id("box-12");
      h->set_hostname("box");
      h->set_threads(8);
      h->set_memory_bytes(uint64_t(16) << 30);
      h->set_isa("avx2");
      h->set_build_id("slabfarm 0.1.0");
      h->set_max_slabs_in_flight(1);
      v1::ShaderIdentity* s = h->add_shaders();
      s->set_name("glow");
      s->set_sha256(std::string(32, '\xab'));
      out.push_back(std::move(r));
    }
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<std::vector<FarmJobStatus>> jobs = client.status();
  ASSERT_TRUE(jobs.ok()) << jobs.status().message();
  ASSERT_EQ(jobs.value().size(), 2u);
  EXPECT_EQ(jobs.value()[0].jobId, "j1");
  EXPECT_EQ(jobs.value()[0].state, JobState::kDone);
  EXPECT_EQ(jobs.value()[0].slabsDone, 4u);
  EXPECT_EQ(jobs.value()[0].outputs, std::vector<std::string>{"/out/shot_0000.psd"});
  EXPECT_EQ(jobs.value()[1].state, JobState::kFailed);
  EXPECT_EQ(jobs.value()[1].error, "frame 0 slab 1 (rows 8-16) failed on 3 workers: boom");

  Result<FarmJobStatus> cancelled = client.cancel("j7");
  ASSERT_TRUE(cancelled.ok()) << cancelled.status().message();
  EXPECT_EQ(cancelled.value().jobId, "j7");
  EXPECT_EQ(cancelled.value().state, JobState::kCancelled);

  Result<std::vector<FarmWorkerStatus>> workers = client.workers();
  ASSERT_TRUE(workers.ok()) << workers.status().message();
  ASSERT_EQ(workers.value().size(), 1u);
  const FarmWorkerStatus& w = workers.value()[0];
  EXPECT_EQ(w.workerId, "box-12");
  EXPECT_EQ(w.hostname, "box");
  EXPECT_EQ(w.threads, 8u);
  EXPECT_EQ(w.memoryBytes, uint64_t(16) << 30);
  EXPECT_EQ(w.isa, "avx2");
  EXPECT_TRUE(w.alive);
  EXPECT_EQ(w.slabsInFlight, 1u);
  EXPECT_EQ(w.millisecondsSinceHeartbeat, 420u);
  ASSERT_EQ(w.shaders.size(), 1u);
  EXPECT_EQ(w.shaders[0].name, "glow");
  std::string hex;
  for (int i = 0; i < 32; ++i) hex += "ab";
  EXPECT_EQ(w.shaders[0].sha256Hex, hex);
}


TEST(FarmClient, TheMastersErrorIsOneLineAfterItsEndpoint) {
  FakeMaster master([](const proto::WireMessage&) {
    std::vector<proto::WireMessage> out;
    out.push_back(errorReply("job j9: unknown job"));
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<FarmJobStatus> r = client.cancel("j9");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "master " + master.endpoint() + ": job j9: unknown job");
}

TEST(FarmClient, RepliesToOtherRequestsAreSkipped) {
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    proto::WireMessage stale = statusReply("stale", v1::JobStatus::RUNNING);
    stale.envelope.set_request_id(m.envelope.request_id() + 1000);
    out.push_back(std::move(stale));
    proto::WireMessage otherError = errorReply("not for you");
    otherError.envelope.set_request_id(m.envelope.request_id() + 1001);
    out.push_back(std::move(otherError));
    out.push_back(statusReply("j1", v1::JobStatus::RUNNING));
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<std::vector<FarmJobStatus>> jobs = client.status("j1");
  ASSERT_TRUE(jobs.ok()) << jobs.status().message();
  ASSERT_EQ(jobs.value().size(), 1u);
  EXPECT_EQ(jobs.value()[0].jobId, "j1");
}

TEST(FarmClient, NoAnswerInTheTimeoutIsAnError) {
  FakeMaster master([](const proto::WireMessage&) { return std::vector<proto::WireMessage>{}; });
  FarmClient client = connected(master.endpoint(), 300ms);
  const Clock::time_point t0 = Clock::now();
  Result<std::vector<FarmWorkerStatus>> r = client.workers();
  const auto took = Clock::now() - t0;
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "master " + master.endpoint() + ": no answer in 0.3 s");
  EXPECT_GE(took, 290ms);
  EXPECT_LT(took, 2s);
}

TEST(FarmClient, NobodyListeningIsNoAnswerAndABadEndpointFailsAtOnce) {
  FarmClient client = connected("tcp://127.0.0.1:1", 200ms);
  Result<std::vector<FarmJobStatus>> r = client.status();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "master tcp://127.0.0.1:1: no answer in 0.2 s");
  Result<FarmClient> bad = FarmClient::connect("localhost:7450");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().message(),
            "master localhost:7450: not an endpoint ZeroMQ can connect to (Invalid argument); write tcp://HOST:PORT");
}

// The job runs for three status polls, then is done; the watch gets one progress event.
TEST(FarmClient, WaitFollowsTheJobToItsEnd) {
  std::atomic<int> asked{0};
  FakeMaster master([&asked](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_watch()) {
      proto::WireMessage p;
      p.envelope.mutable_progress()->set_job_id("j1");
      p.envelope.mutable_progress()->set_message("frame 0: slab 0 done");
      out.push_back(std::move(p));
    } else if (m.envelope.has_status_request()) {
      const int n = asked++;
      out.push_back(statusReply("j1", n < 3 ? v1::JobStatus::RUNNING : v1::JobStatus::DONE, uint64_t(std::min(n, 3)) + 1));
    }
    return out;
  });
  FarmClient client = connected(master.endpoint());
  std::vector<FarmProgress> seen;
  Result<FarmJobStatus> done = client.wait("j1", [&](const FarmProgress& p) { seen.push_back(p); }, {}, WaitOptions{20ms, 0ms});
  ASSERT_TRUE(done.ok()) << done.status().message();
  EXPECT_EQ(done.value().state, JobState::kDone);
  EXPECT_EQ(done.value().outputs, std::vector<std::string>{"/out/shot_0000.psd"});
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().status.state, JobState::kDone);
  uint64_t previous = 0;
  int messages = 0;
  for (const FarmProgress& p : seen) {
    EXPECT_GE(p.status.slabsDone, previous);
    previous = p.status.slabsDone;
    messages += p.message == "frame 0: slab 0 done";
  }
  EXPECT_LE(messages, 1);  // shown once the first status is known (it may come before it)
  // Four polls; a poll unanswered for 0.1 s on a loaded machine is sent again (one more).
  EXPECT_GE(asked.load(), 4);
}

// The master's watch: the status now (echoing the watch), progress events and, unasked, the
// final status; status requests go unanswered, so only the watch can end the wait.
TEST(FarmClient, WaitEndsOnTheWatchsFinalStatus) {
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (!m.envelope.has_watch()) return out;
    out.push_back(statusReply("j1", v1::JobStatus::RUNNING, 1));
    proto::WireMessage p;
    p.envelope.set_request_id(testing::kUnasked);
    p.envelope.mutable_progress()->set_job_id("j1");
    p.envelope.mutable_progress()->set_slabs_done(3);
    p.envelope.mutable_progress()->set_slabs_total(4);
    p.envelope.mutable_progress()->set_message("wrote /out/shot_0000.psd");
    out.push_back(std::move(p));
    proto::WireMessage done = statusReply("j1", v1::JobStatus::DONE, 4);
    done.envelope.set_request_id(testing::kUnasked);
    out.push_back(std::move(done));
    return out;
  });
  FarmClient client = connected(master.endpoint());
  std::vector<FarmProgress> seen;
  Result<FarmJobStatus> done = client.wait("j1", [&](const FarmProgress& p) { seen.push_back(p); }, {}, WaitOptions{10s, 0ms});
  ASSERT_TRUE(done.ok()) << done.status().message();
  EXPECT_EQ(done.value().state, JobState::kDone);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0].status.slabsDone, 1u);
  EXPECT_EQ(seen[1].status.slabsDone, 3u);
  EXPECT_EQ(seen[1].message, "wrote /out/shot_0000.psd");
  EXPECT_EQ(seen[2].status.state, JobState::kDone);
}

TEST(FarmClient, WaitEndsWhenTheMasterStopsAnswering) {
  std::atomic<int> asked{0};
  FakeMaster master([&asked](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_status_request() && asked++ == 0) out.push_back(statusReply("j1", v1::JobStatus::RUNNING));
    return out;
  });
  FarmClient client = connected(master.endpoint(), 300ms);
  Result<FarmJobStatus> r = client.wait("j1", {}, {}, WaitOptions{20ms, 0ms});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "master " + master.endpoint() + ": no answer in 0.3 s");
  const Clock::time_point t0 = Clock::now();
  Result<FarmJobStatus> longer = client.wait("j1", {}, {}, WaitOptions{20ms, 600ms});
  ASSERT_FALSE(longer.ok());
  EXPECT_EQ(longer.status().message(), "master " + master.endpoint() + ": no answer in 0.6 s");
  EXPECT_GE(Clock::now() - t0, 590ms);
}

TEST(FarmClient, WaitForAnUnknownJobFails) {
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_watch()) out.push_back(errorReply("job j5: unknown job"));
    return out;
  });
  FarmClient client = connected(master.endpoint());
  Result<FarmJobStatus> r = client.wait("j5");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "master " + master.endpoint() + ": job j5: unknown job");
}

TEST(FarmClient, WaitStopsWhenInterrupted) {
  FakeMaster master([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_status_request()) out.push_back(statusReply("j1", v1::JobStatus::RUNNING));
    return out;
  });
  FarmClient client = connected(master.endpoint());
  int updates = 0;
  Result<FarmJobStatus> r = client.wait("j1", [&](const FarmProgress&) { ++updates; },
                                        [&] { return updates > 0; }, WaitOptions{20ms, 0ms});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(updates, 1) << "the same status twice is not an update";
}

// Following across a master's restart (docs/client-reconnect.md).

proto::WireMessage statusOfRun(v1::JobStatus::State state, uint64_t run) {
  proto::WireMessage m = statusReply("j1", state, 1);
  m.envelope.mutable_status()->mutable_jobs(0)->set_master_run(run);
  return m;
}

int countOf(const std::vector<testing::Recorded>& got, v1::Envelope::BodyCase body) {
  return int(std::count_if(got.begin(), got.end(), [&](const testing::Recorded& r) { return r.envelope.body_case() == body; }));
}

// The master lost the first request (killed before it answered): the client sends it again
// after 0.1 s and takes the answer to the copy.
TEST(FarmClient, AStatusRequestLostIsSentAgain) {
  std::atomic<int> asked{0};
  FakeMaster master([&asked](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_status_request() && asked++ > 0) out.push_back(statusReply("j1", v1::JobStatus::RUNNING));
    return out;
  });
  FarmClient client = connected(master.endpoint(), 3s);
  const Clock::time_point t0 = Clock::now();
  Result<std::vector<FarmJobStatus>> jobs = client.status("j1");
  ASSERT_TRUE(jobs.ok()) << jobs.status().message();
  EXPECT_EQ(jobs.value().at(0).jobId, "j1");
  EXPECT_GE(Clock::now() - t0, 100ms);
  const std::vector<testing::Recorded> got = master.received();
  ASSERT_GE(countOf(got, v1::Envelope::kStatusRequest), 2);  // 3 if the copy's answer took over 0.2 s
  EXPECT_NE(got[0].envelope.request_id(), got[1].envelope.request_id());
}

// A status from another master run (JobStatus.master_run) means the watch went with the old
// master: the client watches again, says so once, and follows the job to its end.
TEST(FarmClient, WaitWatchesAgainWhenAnotherMasterRunAnswers) {
  std::atomic<int> watches{0};
  FakeMaster master([&watches](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_watch()) out.push_back(statusOfRun(v1::JobStatus::RUNNING, watches++ == 0 ? 1 : 2));
    if (m.envelope.has_status_request())
      out.push_back(statusOfRun(watches.load() < 2 ? v1::JobStatus::RUNNING : v1::JobStatus::DONE, 2));
    return out;
  });
  FarmClient client = connected(master.endpoint());
  std::vector<std::string> notes;
  Result<FarmJobStatus> done = client.wait(
      "j1", [&](const FarmProgress& p) { if (!p.message.empty()) notes.push_back(p.message); }, {}, WaitOptions{20ms, 0ms});
  ASSERT_TRUE(done.ok()) << done.status().message();
  EXPECT_EQ(done.value().state, JobState::kDone);
  EXPECT_EQ(countOf(master.received(), v1::Envelope::kWatch), 2);
  EXPECT_EQ(notes, std::vector<std::string>{"the master was restarted: watching j1 again"});
}

// The real thing on a socket: the master goes away in the middle of a wait and another binds
// the same endpoint 0.4 s later; the client redials, asks again, watches the new one, and the
// wait ends with the job done.
TEST(FarmClient, WaitFollowsTheJobAcrossAMasterStartedAgainOnItsEndpoint) {
  auto first = std::make_unique<FakeMaster>([](const proto::WireMessage& m) {
    std::vector<proto::WireMessage> out;
    if (m.envelope.has_watch() || m.envelope.has_status_request()) out.push_back(statusOfRun(v1::JobStatus::RUNNING, 1));
    return out;
  });
  const std::string endpoint = first->endpoint();
  FarmClient client = connected(endpoint);
  std::future<Result<FarmJobStatus>> waiting =
      std::async(std::launch::async, [&] { return client.wait("j1", {}, {}, WaitOptions{50ms, 10s}); });
  const Clock::time_point end = Clock::now() + 5s;
  while (countOf(first->received(), v1::Envelope::kStatusRequest) < 2 && Clock::now() < end) std::this_thread::sleep_for(10ms);
  ASSERT_GE(countOf(first->received(), v1::Envelope::kStatusRequest), 2);
  first.reset();
  std::this_thread::sleep_for(400ms);
  std::atomic<bool> watched{false};
  FakeMaster second(
      [&watched](const proto::WireMessage& m) {
        std::vector<proto::WireMessage> out;
        if (m.envelope.has_watch()) watched = true;
        if (m.envelope.has_watch() || m.envelope.has_status_request())
          out.push_back(statusOfRun(watched ? v1::JobStatus::DONE : v1::JobStatus::RUNNING, 2));
        return out;
      },
      endpoint);
  ASSERT_EQ(waiting.wait_for(10s), std::future_status::ready);
  Result<FarmJobStatus> done = waiting.get();
  ASSERT_TRUE(done.ok()) << done.status().message();
  EXPECT_EQ(done.value().state, JobState::kDone);
  EXPECT_TRUE(watched.load());
}

}  // namespace
}  // namespace slabfarm::client
