// MasterServer over real loopback sockets: a client uploads a bundle and submits a job, a fake
// worker (this test, rendering with core directly) pulls and returns the slabs, and the master
// writes a PSD byte-identical to the in-process render; hostile input leaves it serving.
#include "master_server.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <functional>
#include <mutex>
#include <random>
#include <thread>

#include "slabfarm/demo_scene.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/in_process_render.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/render_job.h"
#include "slabfarm/scene.h"
#include "slabfarm/scene_bundle.h"
#include "slabfarm/sha256.h"
#include "held_hooks.h"
#include "running_master.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;
using proto::WireMessage;
using namespace std::chrono_literals;

const char* kJob =
    "demo = true\n[render]\nsize = \"24x14\"\nsubpixels = 2\nlayers = \"default\"\nshutter = 0\nthreads = 1\n";

RenderSettings jobSettings() { return parseRenderJob(kJob, "job").value().settings; }

// Uploads a bundle and submits kJob; `oldClient` sends it as a client before
// JobSubmit.settings did (job_toml only). The default bundle is bytes the master only stores
// and serves; a job cut by cost needs a real one (the master probes its scene).
std::string uploadAndSubmit(Peer& client, const fs::path& out, bool oldClient = false,
                            const RenderSettings& settings = jobSettings(),
                            const std::string& bundle = "a scene bundle the master only stores and serves") {
  const Sha256 hash = sha256Of(std::span(reinterpret_cast<const uint8_t*>(bundle.data()), bundle.size()));
  const std::string hashBytes(hash.begin(), hash.end());
  WireMessage chunk;
  chunk.envelope.mutable_bundle_chunk()->set_sha256(hashBytes);
  chunk.envelope.mutable_bundle_chunk()->set_offset(0);
  chunk.envelope.mutable_bundle_chunk()->set_total_size(bundle.size());
  chunk.payload.emplace_back(bundle.data(), bundle.size());
  client.send(std::move(chunk));
  WireMessage submit;
  submit.envelope.set_request_id(7);
  v1::JobSubmit* s = submit.envelope.mutable_submit();
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  if (oldClient) s->set_job_toml(kJob);
#pragma GCC diagnostic pop
  if (!oldClient) setJobSubmitSettings(*s, settings);
  s->mutable_bundle()->set_sha256(hashBytes);
  s->mutable_bundle()->set_size(bundle.size());
  s->set_output_pattern(out.string());
  client.send(std::move(submit));
  std::optional<WireMessage> reply = client.next(v1::Envelope::kSubmitted);
  EXPECT_TRUE(reply) << "no submitted reply";
  return reply ? reply->envelope.submitted().job_id() : std::string();
}

void addLayer(v1::EncodedLayer* l, const EncodedLayerChannels& c, std::vector<zmq::message_t>& payload) {
  for (const EncodedRows* rows : {&c.alpha, &c.red, &c.green, &c.blue}) {
    v1::EncodedChannel* ch = l->add_channels();
    ch->set_compression(uint32_t(rows->compression));
    for (uint32_t n : rows->rowLengths) ch->add_row_lengths(n);
    payload.emplace_back(rows->bytes.data(), rows->bytes.size());
  }
}

struct FakeFile {
  std::string name, bytes;
};

void sayHello(Peer& worker) {
  WireMessage hello;
  hello.envelope.mutable_hello()->set_worker_id("fake");
  hello.envelope.mutable_hello()->set_threads(1);
  hello.envelope.mutable_hello()->set_max_slabs_in_flight(1);
  worker.send(std::move(hello));
}

void askForWork(Peer& worker) {
  WireMessage ask;
  ask.envelope.mutable_work_request()->set_credits(1);
  worker.send(std::move(ask));
}

// The result of assignment `as` as a worker would send it: rendered with core (the renderer is
// of `scene`, made from the first assignment's settings), `files` attached.
WireMessage renderedResult(std::unique_ptr<FrameRenderer>& renderer, const v1::SlabAssignment& as,
                           const std::vector<FakeFile>& files = {}, const Scene& scene = makeDemoScene()) {
  if (!renderer) {
    Result<RenderSettings> read = jobSettingsFromWire(as.settings());
    EXPECT_TRUE(read.ok()) << read.status().message();
    renderer = FrameRenderer::create(scene, read.value()).value();
  }
  if (renderer->frame() != as.frame()) {
    EXPECT_TRUE(renderer->setFrame(as.frame()).isOk());
  }
  Result<SlabResult> r = renderer->renderSlab(as.y0(), as.y1());
  EXPECT_TRUE(r.ok()) << r.status().message();
  WireMessage result;
  v1::SlabResultHeader* h = result.envelope.mutable_result();
  h->set_job_id(as.job_id());
  h->set_frame(as.frame());
  h->set_slab_index(as.slab_index());
  h->set_y0(as.y0());
  h->set_y1(as.y1());
  h->set_attempt(as.attempt());
  h->set_ok(true);
  h->set_perspective(true);
  const auto& layers = renderer->layers().layers();
  for (size_t li = 0; li < layers.size(); ++li) {
    if (!slabCarriesLayer(layers[li])) continue;
    v1::EncodedLayer* l = h->add_layers();
    l->set_registry_index(uint32_t(li));
    addLayer(l, r.value().layers[li], result.payload);
  }
  addLayer(h->mutable_composite(), r.value().composite, result.payload);
  for (const FakeFile& f : files) {
    v1::ShaderFile* sf = h->add_files();
    sf->set_relative_name(f.name);
    sf->set_size(f.bytes.size());
    result.payload.emplace_back(f.bytes.data(), f.bytes.size());
  }
  return result;
}

// Serves assignments until `slabs` results were sent: renders each with core (the demo, or
// `scene`), as a worker would, attaching `files` to the first result; `assigned` gets each
// assignment.
void fakeWorker(Peer& worker, int slabs, const std::vector<FakeFile>& files = {}, const Scene& scene = makeDemoScene(),
                std::vector<v1::SlabAssignment>* assigned = nullptr) {
  sayHello(worker);
  std::unique_ptr<FrameRenderer> renderer;
  for (int k = 0; k < slabs; ++k) {
    askForWork(worker);
    std::optional<WireMessage> a = worker.next(v1::Envelope::kAssignment);
    ASSERT_TRUE(a) << "no assignment " << k;
    if (assigned) assigned->push_back(a->envelope.assignment());
    worker.send(renderedResult(renderer, a->envelope.assignment(), k == 0 ? files : std::vector<FakeFile>{}, scene));
  }
}

// The job's status once it is no longer queued or running (polls).
v1::JobStatus finalStatus(Peer& client, const std::string& job) {
  v1::JobStatus last;
  for (int i = 0; i < 500; ++i) {
    WireMessage ask;
    ask.envelope.mutable_status_request()->set_job_id(job);
    client.send(std::move(ask));
    std::optional<WireMessage> s = client.next(v1::Envelope::kStatus);
    if (s && s->envelope.status().jobs_size() == 1) {
      last = s->envelope.status().jobs(0);
      if (last.state() != v1::JobStatus::QUEUED && last.state() != v1::JobStatus::RUNNING) return last;
    }
    std::this_thread::sleep_for(20ms);
  }
  return last;
}

// The job's status as the master answers now.
v1::JobStatus statusNow(Peer& client, const std::string& job) {
  WireMessage ask;
  ask.envelope.mutable_status_request()->set_job_id(job);
  client.send(std::move(ask));
  std::optional<WireMessage> s = client.next(v1::Envelope::kStatus);
  return s && s->envelope.status().jobs_size() == 1 ? s->envelope.status().jobs(0) : v1::JobStatus();
}

// Polls until `done` holds of the job's status (10 s at most).
bool waitFor(Peer& client, const std::string& job, const std::function<bool(const v1::JobStatus&)>& done) {
  for (int i = 0; i < 500; ++i) {
    if (done(statusNow(client, job))) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// The journal (docs/master.md, "The journal"): a master stopped with frame 1 written and one
// slab of frame 2 accepted, then started again on the same spool, resumes j1: only frame 2's
// two missing slabs are rendered, frame 1 is not written again (same mtime), the crash's
// temporary file beside the outputs is removed, the outputs are the in-process render's bytes,
// and the next job is j2.
TEST(MasterServer, AMasterStartedAgainOnItsSpoolResumesTheJob) {
  const fs::path dir = scratch("resume");
  RenderSettings settings = jobSettings();
  settings.frameFirst = 1;
  settings.frameLast = 2;
  fs::file_time_type frame1Time;
  {
    RunningMaster master(dir / "spool");
    Peer client(master.endpoint(), "client");
    Peer worker(master.endpoint(), "worker");
    ASSERT_EQ(uploadAndSubmit(client, dir / "farm.psd", false, settings), "j1");
    fakeWorker(worker, 4);  // frame 1's 3 slabs, then one of frame 2
    ASSERT_TRUE(waitFor(client, "j1", [](const v1::JobStatus& s) { return s.frames_done() == 1 && s.slabs_done() == 4; }));
    frame1Time = fs::last_write_time(dir / "farm_0001.psd");
  }
  std::ofstream(dir / ".farm_0002.psd.tmp-AbC123") << "half a frame";
  std::this_thread::sleep_for(20ms);  // a rewrite of frame 1 would show in its mtime
  RunningMaster master(dir / "spool");
  Peer client(master.endpoint(), "client2");
  Peer worker(master.endpoint(), "worker2");
  const v1::JobStatus resumed = statusNow(client, "j1");
  EXPECT_EQ(resumed.state(), v1::JobStatus::RUNNING);
  EXPECT_EQ(resumed.frames_done(), 1u);
  EXPECT_EQ(resumed.slabs_done(), 4u);
  EXPECT_FALSE(fs::exists(dir / ".farm_0002.psd.tmp-AbC123"));
  fakeWorker(worker, 2);
  const v1::JobStatus end = finalStatus(client, "j1");
  EXPECT_EQ(end.state(), v1::JobStatus::DONE) << end.error();
  EXPECT_EQ(end.outputs_size(), 2);
  EXPECT_EQ(fs::last_write_time(dir / "farm_0001.psd"), frame1Time);
  ASSERT_TRUE(renderFramesInProcess(makeDemoScene(), settings, (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "farm_0001.psd"), readFile(dir / "local_0001.psd"));
  EXPECT_EQ(readFile(dir / "farm_0002.psd"), readFile(dir / "local_0002.psd"));
  EXPECT_EQ(uploadAndSubmit(client, dir / "again.psd"), "j2");
  std::vector<fs::path> strays;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) strays.push_back(e.path());
  EXPECT_TRUE(strays.empty()) << strays[0];
}

// Ended jobs are kept (docs/master.md, "The journal"): a master started again on its spool
// answers `status` for a job that finished before (done, its outputs and counters) and one
// that was cancelled, lists them with every job, answers a watch of the finished one with its
// final status, and tells its run apart (JobStatus.master_run) so clients watch again.
TEST(MasterServer, AMasterStartedAgainAnswersForTheJobsThatEnded) {
  const fs::path dir = scratch("endedkept");
  v1::JobStatus before;
  {
    RunningMaster master(dir / "spool");
    Peer client(master.endpoint(), "client");
    Peer worker(master.endpoint(), "worker");
    ASSERT_EQ(uploadAndSubmit(client, dir / "farm.psd"), "j1");
    fakeWorker(worker, 3);
    before = finalStatus(client, "j1");
    ASSERT_EQ(before.state(), v1::JobStatus::DONE) << before.error();
    ASSERT_EQ(uploadAndSubmit(client, dir / "other.psd"), "j2");
    WireMessage cancel;
    cancel.envelope.mutable_job_cancel()->set_job_id("j2");
    client.send(std::move(cancel));
    ASSERT_TRUE(client.next(v1::Envelope::kStatus));
    ASSERT_EQ(finalStatus(client, "j2").state(), v1::JobStatus::CANCELLED);
  }
  RunningMaster master(dir / "spool");
  Peer client(master.endpoint(), "client2");
  const v1::JobStatus after = statusNow(client, "j1");
  EXPECT_EQ(after.state(), v1::JobStatus::DONE);
  EXPECT_EQ(after.outputs_size(), 1);
  EXPECT_EQ(after.outputs(0), (dir / "farm.psd").string());
  EXPECT_EQ(after.frames_done(), before.frames_done());
  EXPECT_EQ(after.slabs_done(), before.slabs_done());
  EXPECT_EQ(after.slabs_total(), 3u);
  EXPECT_NE(after.master_run(), 0u);
  EXPECT_NE(after.master_run(), before.master_run());
  EXPECT_EQ(statusNow(client, "j2").state(), v1::JobStatus::CANCELLED);
  WireMessage all;
  all.envelope.mutable_status_request();
  client.send(std::move(all));
  std::optional<WireMessage> list = client.next(v1::Envelope::kStatus);
  ASSERT_TRUE(list && list->envelope.status().jobs_size() == 2);
  EXPECT_EQ(list->envelope.status().jobs(0).job_id(), "j1");
  EXPECT_EQ(list->envelope.status().jobs(1).job_id(), "j2");
  WireMessage watch;
  watch.envelope.set_request_id(11);
  watch.envelope.mutable_watch()->set_job_id("j1");
  client.send(std::move(watch));
  std::optional<WireMessage> watched = client.next(v1::Envelope::kStatus);
  ASSERT_TRUE(watched && watched->envelope.status().jobs_size() == 1);
  EXPECT_EQ(watched->envelope.request_id(), 11u);
  EXPECT_EQ(watched->envelope.status().jobs(0).state(), v1::JobStatus::DONE);
  EXPECT_EQ(uploadAndSubmit(client, dir / "again.psd"), "j3");
}

TEST(MasterServer, RendersAJobFromAWorkersSlabsIntoTheSamePsdAsInProcess) {
  const fs::path dir = scratch("job");
  RunningMaster master(dir / "spool");
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  const std::string job = uploadAndSubmit(client, dir / "farm.psd");
  ASSERT_EQ(job, "j1");
  fakeWorker(worker, 3);  // 14 rows in slabs of 5
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!fs::exists(dir / "farm.psd") && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(fs::exists(dir / "farm.psd"));
  ASSERT_TRUE(renderFramesInProcess(makeDemoScene(), jobSettings(), (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "farm.psd"), readFile(dir / "local.psd"));
  // The job's status says done, with its output.
  WireMessage ask;
  ask.envelope.mutable_status_request()->set_job_id(job);
  client.send(std::move(ask));
  std::optional<WireMessage> status = client.next(v1::Envelope::kStatus);
  ASSERT_TRUE(status && status->envelope.status().jobs_size() == 1);
  for (int i = 0; i < 50 && status->envelope.status().jobs(0).state() != v1::JobStatus::DONE; ++i) {
    std::this_thread::sleep_for(20ms);
    WireMessage again;
    again.envelope.mutable_status_request()->set_job_id(job);
    client.send(std::move(again));
    status = client.next(v1::Envelope::kStatus);
    ASSERT_TRUE(status);
  }
  EXPECT_EQ(status->envelope.status().jobs(0).state(), v1::JobStatus::DONE);
  EXPECT_EQ(status->envelope.status().jobs(0).outputs(0), (dir / "farm.psd").string());
}

// A client from before JobSubmit.settings sends the job file's text: the master still reads it,
// and the job renders the same bytes.
TEST(MasterServer, AnOldClientsJobTomlRendersTheSameJob) {
  const fs::path dir = scratch("oldclient");
  RunningMaster master(dir / "spool");
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  ASSERT_EQ(uploadAndSubmit(client, dir / "farm.psd", /*oldClient=*/true), "j1");
  fakeWorker(worker, 3);
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  while (!fs::exists(dir / "farm.psd") && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(fs::exists(dir / "farm.psd"));
  ASSERT_TRUE(renderFramesInProcess(makeDemoScene(), jobSettings(), (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "farm.psd"), readFile(dir / "local.psd"));
}

// Shader files travel only as plain names beside the PSD: "../x", an absolute name or a folder
// make the result count as the slab failing on that worker (nothing is written); a link planted
// beside the output is replaced by the file, never followed.
TEST(MasterServer, ShaderFilesWithBadNamesAreRefusedAndLinksAreNotFollowed) {
  for (const std::string bad : {"../x", "/tmp/slabfarm-master-test-absolute", "sub/x"}) {
    SCOPED_TRACE(bad);
    const fs::path dir = scratch("badname");
    fs::create_directories(dir / "out");
    RunningMaster master(dir / "spool");
    Peer client(master.endpoint(), "client");
    Peer worker(master.endpoint(), "worker");
    const std::string job = uploadAndSubmit(client, dir / "out" / "farm.psd");
    ASSERT_FALSE(job.empty());
    fakeWorker(worker, 1, {{bad, "evil"}});
    // The only worker failed it: the frame (and the job) fail, naming the file.
    const v1::JobStatus s = finalStatus(client, job);
    EXPECT_EQ(s.state(), v1::JobStatus::FAILED);
    EXPECT_NE(s.error().find("shader file"), std::string::npos) << s.error();
    EXPECT_FALSE(fs::exists(dir / "x"));
    EXPECT_FALSE(fs::exists(dir / "out" / "sub"));
    EXPECT_FALSE(fs::exists("/tmp/slabfarm-master-test-absolute"));
  }
  const fs::path dir = scratch("link");
  fs::create_directories(dir / "out");
  { std::ofstream(dir / "target.txt") << "untouched"; }
  fs::create_symlink(dir / "target.txt", dir / "out" / "farm.ids.txt");
  RunningMaster master(dir / "spool");
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  const std::string job = uploadAndSubmit(client, dir / "out" / "farm.psd");
  fakeWorker(worker, 3, {{"farm.ids.txt", "from the worker"}});
  EXPECT_EQ(finalStatus(client, job).state(), v1::JobStatus::DONE);
  EXPECT_EQ(readFile(dir / "target.txt"), "untouched");
  EXPECT_FALSE(fs::is_symlink(dir / "out" / "farm.ids.txt"));
  EXPECT_EQ(readFile(dir / "out" / "farm.ids.txt"), "from the worker");
}

// The job's output folder is held open from the submit (output_root.h): swapped for a symlink
// leading out of the root before its frame is written (MasterOptions::beforeFrameWrite), the
// PSD and the workers' shader file still land in the folder the submit resolved, nothing
// outside.
TEST(MasterServer, AnOutputFolderSwappedForASymlinkAfterTheSubmitRedirectsNoWrite) {
  const fs::path dir = scratch("swap");
  fs::create_directories(dir / "root" / "out");
  fs::create_directories(dir / "outside");
  RunningMaster master(dir / "spool", [&](MasterOptions& o) {
    o.outputRoots = {dir / "root"};
    o.beforeFrameWrite = [&](const std::string&, int32_t) {
      fs::rename(dir / "root" / "out", dir / "root" / "moved");
      fs::create_directory_symlink(dir / "outside", dir / "root" / "out");
    };
  });
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  const std::string job = uploadAndSubmit(client, "out/farm.psd");  // relative: under the root
  ASSERT_FALSE(job.empty());
  fakeWorker(worker, 3, {{"farm.ids.txt", "from the worker"}});
  const v1::JobStatus s = finalStatus(client, job);
  EXPECT_EQ(s.state(), v1::JobStatus::DONE) << s.error();
  EXPECT_TRUE(fs::is_empty(dir / "outside"));
  ASSERT_TRUE(renderFramesInProcess(makeDemoScene(), jobSettings(), (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "root" / "moved" / "farm.psd"), readFile(dir / "local.psd"));
  EXPECT_EQ(readFile(dir / "root" / "moved" / "farm.ids.txt"), "from the worker");
}

// A worker that cannot take the job (a shader missing) refuses it; with no other worker the job
// fails with the worker's one-line reason.
TEST(MasterServer, AWorkersRefusalIsReported) {
  const fs::path dir = scratch("refusal");
  RunningMaster master(dir / "spool");
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  const std::string job = uploadAndSubmit(client, dir / "farm.psd");
  WireMessage hello;
  hello.envelope.mutable_hello()->set_worker_id("lacking");
  hello.envelope.mutable_hello()->set_max_slabs_in_flight(1);
  worker.send(std::move(hello));
  WireMessage ask;
  ask.envelope.mutable_work_request()->set_credits(1);
  worker.send(std::move(ask));
  std::optional<WireMessage> a = worker.next(v1::Envelope::kAssignment);
  ASSERT_TRUE(a);
  WireMessage refusal;
  v1::SlabResultHeader* h = refusal.envelope.mutable_result();
  h->set_job_id(a->envelope.assignment().job_id());
  h->set_frame(a->envelope.assignment().frame());
  h->set_slab_index(a->envelope.assignment().slab_index());
  h->set_attempt(a->envelope.assignment().attempt());
  h->set_ok(false);
  h->set_refused(true);
  h->set_error("shader 'glow': this worker has no glow.so");
  worker.send(std::move(refusal));
  const v1::JobStatus s = finalStatus(client, job);
  // No alive worker can take the job: it waits (and says why) or fails naming the refusal.
  EXPECT_NE(s.error().find("this worker has no glow.so"), std::string::npos) << s.error();
}

// "Never deaf": while a frame is being written (held on the writer thread), status and workers
// requests are answered within 200 ms and the master keeps heartbeating the worker; once the
// write is released the job ends with the same PSD as in-process.
TEST(MasterServer, AnswersRequestsAndHeartbeatsWhileAFrameIsWritten) {
  const fs::path dir = scratch("deaf");
  HeldWrites held;
  RunningMaster master(dir / "spool", [&](MasterOptions& o) {
    held.hook(o);
    o.heartbeat = 100ms;
  });
  ReleaseAtEnd releaser{held};
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  client.socket.set(zmq::sockopt::rcvtimeo, 1000);
  worker.socket.set(zmq::sockopt::rcvtimeo, 1000);
  const std::string job = uploadAndSubmit(client, dir / "farm.psd");
  ASSERT_EQ(job, "j1");
  fakeWorker(worker, 3);
  ASSERT_TRUE(held.waitEntered(10s)) << "the frame write never started";
  for (int i = 0; i < 10; ++i) {
    SCOPED_TRACE(i);
    expectStatusAnsweredSoon(client, job, "the frame is written");
    WireMessage workers;
    workers.envelope.mutable_list_workers();
    const auto w = roundTrip(client, std::move(workers), v1::Envelope::kWorkers);
    EXPECT_GE(w.count(), 0) << "no workers reply while the frame is written";
    EXPECT_LE(w, 200ms);
    WireMessage beat;  // the worker's own heartbeat: it stays alive
    beat.envelope.mutable_heartbeat();
    worker.send(std::move(beat));
  }
  // The master's heartbeats reach the worker every ~100 ms meanwhile.
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  std::chrono::milliseconds longest{0};
  int beats = 0;
  while (std::chrono::steady_clock::now() - t0 < 800ms) {
    if (!worker.next(v1::Envelope::kHeartbeat)) break;
    const auto now = std::chrono::steady_clock::now();
    longest = std::max(longest, std::chrono::duration_cast<std::chrono::milliseconds>(now - last));
    last = now;
    ++beats;
  }
  EXPECT_GE(beats, 4);
  EXPECT_LE(longest, 300ms);
  EXPECT_FALSE(fs::exists(dir / "farm.psd")) << "the write was held";
  held.release();
  const v1::JobStatus s = finalStatus(client, job);
  EXPECT_EQ(s.state(), v1::JobStatus::DONE) << s.error();
  ASSERT_EQ(s.outputs_size(), 1);
  EXPECT_EQ(s.outputs(0), (dir / "farm.psd").string());
  ASSERT_TRUE(renderFramesInProcess(makeDemoScene(), jobSettings(), (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "farm.psd"), readFile(dir / "local.psd"));
}

// A job cancelled while one of its frames is written ends only when the write is back: its
// shaders are cleaned up and its watchers get the final status after the write, not before.
TEST(MasterServer, ACancelledJobEndsAfterItsFrameWriteInFlight) {
  const fs::path dir = scratch("cancelwrite");
  HeldWrites held;
  RunningMaster master(dir / "spool", [&](MasterOptions& o) { held.hook(o); });
  ReleaseAtEnd releaser{held};
  Peer client(master.endpoint(), "client");
  Peer watcher(master.endpoint(), "watcher");
  Peer worker(master.endpoint(), "worker");
  client.socket.set(zmq::sockopt::rcvtimeo, 1000);
  watcher.socket.set(zmq::sockopt::rcvtimeo, 300);
  const std::string job = uploadAndSubmit(client, dir / "farm.psd");
  ASSERT_EQ(job, "j1");
  WireMessage watch;
  watch.envelope.mutable_watch()->set_job_id(job);
  watcher.send(std::move(watch));
  ASSERT_TRUE(watcher.next(v1::Envelope::kStatus));  // where it stands now
  fakeWorker(worker, 3);
  ASSERT_TRUE(held.waitEntered(10s)) << "the frame write never started";
  WireMessage cancel;
  cancel.envelope.mutable_job_cancel()->set_job_id(job);
  client.send(std::move(cancel));
  std::optional<WireMessage> reply = client.next(v1::Envelope::kStatus);
  ASSERT_TRUE(reply && reply->envelope.status().jobs_size() == 1) << "no reply to the cancel while a frame is written";
  EXPECT_EQ(reply->envelope.status().jobs(0).state(), v1::JobStatus::CANCELLED);
  // Held: the job has not ended (no final status to the watcher, no traffic line).
  EXPECT_FALSE(watcher.next(v1::Envelope::kStatus)) << "the job ended with its frame write in flight";
  EXPECT_EQ(held.logged("job j1 traffic"), -1);
  EXPECT_GE(held.logged("job j1: ends once its frame writes are back (1 pending)"), 0);
  held.release();
  watcher.socket.set(zmq::sockopt::rcvtimeo, 5000);
  std::optional<WireMessage> last = watcher.next(v1::Envelope::kStatus);
  ASSERT_TRUE(last && last->envelope.status().jobs_size() == 1) << "no final status after the write";
  EXPECT_EQ(last->envelope.status().jobs(0).state(), v1::JobStatus::CANCELLED);
  // The write's end was handled before the job's end.
  const int traffic = held.logged("job j1 traffic");
  ASSERT_GE(traffic, 0);
  // Written, or failed because the Proc phase saw the cancel.
  const int wrote = std::max(held.logged("job j1: wrote"), held.logged("job j1: frame "));
  EXPECT_GE(wrote, 0);
  EXPECT_LT(wrote, traffic);
}

// A glTF scene whose bottom 40 % is a wall facing the camera, lit by six point lights (each
// a shadow ray per sub-pixel on the wall), and the rest empty sky: its rows cost very
// different amounts to render.
const char* kSkyAndWallGltf = R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_lights_punctual"],"extensions":{"KHR_lights_punctual":{"lights":[{"type":"point",
"intensity":2.0},{"type":"point","intensity":2.0},{"type":"point","intensity":2.0},{"type":"point",
"intensity":2.0},{"type":"point","intensity":2.0},{"type":"point","intensity":2.0}]}},
"scene":0,"scenes":[{"nodes":[0,1,2,3,4,5,6,7]}],"nodes":[{"mesh":0},{"camera":0},{"translation":[-3,
-1.0,-2.0],"extensions":{"KHR_lights_punctual":{"light":0}}},{"translation":[-2,-1.0,-2.0],
"extensions":{"KHR_lights_punctual":{"light":1}}},{"translation":[-1,-1.0,-2.0],"extensions":{"KHR_lights_punctual":{"light":2}}},
{"translation":[1,-1.0,-2.0],"extensions":{"KHR_lights_punctual":{"light":3}}},{"translation":[2,
-1.0,-2.0],"extensions":{"KHR_lights_punctual":{"light":4}}},{"translation":[3,-1.0,-2.0],
"extensions":{"KHR_lights_punctual":{"light":5}}}],"cameras":[{"type":"perspective","perspective":{"yfov":0.8,
"znear":0.1}}],"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"buffers":[{"byteLength":60,
"uri":"data:application/octet-stream;base64,AACgwQAAoMEAAKDAAACgQQAAoMEAAKDAAACgQc3MzL4AAKDAAACgwc3MzL4AAKDAAAABAAIAAAACAAMA"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,
"byteLength":12}],"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3",
"min":[-20,-20,-5],"max":[20,-0.4,-5]},{"bufferView":1,"componentType":5123,"count":6,
"type":"SCALAR"}]})";

// Hellos of two one-thread workers ("fake", which fakeWorker says it is, and "idle"), and true
// once the master lists both (peers' messages arrive in any order): a cut by cost then makes
// two slabs.
bool twoWorkersAlive(Peer& client, Peer& worker, Peer& idle) {
  for (auto [peer, id] : {std::pair{&worker, "fake"}, std::pair{&idle, "idle"}}) {
    WireMessage hello;
    hello.envelope.mutable_hello()->set_worker_id(id);
    hello.envelope.mutable_hello()->set_threads(1);
    hello.envelope.mutable_hello()->set_max_slabs_in_flight(1);
    peer->send(std::move(hello));
  }
  for (int i = 0; i < 100; ++i, std::this_thread::sleep_for(10ms)) {
    WireMessage ask;
    ask.envelope.mutable_list_workers();
    client.send(std::move(ask));
    std::optional<WireMessage> reply = client.next(v1::Envelope::kWorkers);
    if (reply && reply->envelope.workers().workers_size() == 2) return true;
  }
  return false;
}

// The sky-and-wall scene written to `dir`, bundled and loaded, and a 64x64 job of it.
struct SkyAndWallJob {
  std::string bundle;  // the archive, as uploadAndSubmit sends it
  Scene scene;
  RenderSettings settings;
};

SkyAndWallJob skyAndWallJob(const fs::path& dir) {
  std::ofstream(dir / "sky.gltf") << kSkyAndWallGltf;
  Result<SceneBundle> bundle = makeSceneBundle(dir / "sky.gltf");
  Result<Scene> scene = loadScene(dir / "sky.gltf");
  EXPECT_TRUE(bundle.ok() && scene.ok()) << (bundle.ok() ? scene.status() : bundle.status()).message();
  SkyAndWallJob job;
  if (bundle.ok()) job.bundle.assign(bundle.value().bytes.begin(), bundle.value().bytes.end());
  if (scene.ok()) job.scene = std::move(scene).value();
  job.settings = jobSettings();
  job.settings.width = job.settings.height = 64;
  return job;
}

// A master that cuts by cost (probe at 1/2 of each side), its log lines kept, a client, and two
// one-thread workers alive (the fake worker "fake" and an idle one), so a cut makes two slabs.
struct CostCutFarm {
  HeldWrites log;  // for its log lines: no write is held
  RunningMaster master;
  Peer client, worker, idle;
  bool alive = false;
  explicit CostCutFarm(const fs::path& spool, const std::function<void(MasterOptions&)>& adjust = {})
      : master(spool, [&](MasterOptions& o) {
          log.release();
          log.hook(o);
          o.defaultSlabRows = 0;
          o.probeScale = 2;
          if (adjust) adjust(o);
        }),
        client(master.endpoint(), "client"), worker(master.endpoint(), "worker"), idle(master.endpoint(), "idle") {
    alive = twoWorkersAlive(client, worker, idle);
  }
};

// Slabs cut by cost (docs/slab-planning.md): a job without slab_rows, submitted to a master
// without --slab-rows while two one-thread workers are alive, is probed and cut into two
// slabs of about equal cost — the expensive wall rows at the bottom make the lower slab the
// thinner one — and the PSD is still the in-process render's, byte for byte.
TEST(MasterServer, ASubmittedJobIsCutByCost) {
  const fs::path dir = scratch("by_cost");
  const SkyAndWallJob job = skyAndWallJob(dir);
  CostCutFarm farm(dir / "spool");
  ASSERT_TRUE(farm.alive);
  ASSERT_EQ(uploadAndSubmit(farm.client, dir / "farm.psd", false, job.settings, job.bundle), "j1");
  std::vector<v1::SlabAssignment> assigned;
  fakeWorker(farm.worker, 2, {}, job.scene, &assigned);
  ASSERT_EQ(assigned.size(), 2u);
  std::sort(assigned.begin(), assigned.end(), [](const auto& a, const auto& b) { return a.y0() < b.y0(); });
  EXPECT_EQ(assigned[0].y0(), 0u);
  EXPECT_EQ(assigned[0].y1(), assigned[1].y0());
  EXPECT_EQ(assigned[1].y1(), 64u);
  EXPECT_GT(assigned[0].y1(), 38u) << "the wall's rows cost more than the sky's: the lower slab is the thinner";
  EXPECT_GE(farm.log.logged("2 slabs, cut by cost (probe "), 0);
  EXPECT_EQ(finalStatus(farm.client, "j1").state(), v1::JobStatus::DONE);
  EXPECT_GE(farm.log.logged("frame 0: 2 slabs, wall "), 0);
  ASSERT_TRUE(renderFramesInProcess(job.scene, job.settings, (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "farm.psd"), readFile(dir / "local.psd"));
  EXPECT_FALSE(fs::exists(dir / "spool" / "planning" / "1"));  // the probe's scratch is gone
}

// A probe over its time (MasterOptions::probeSeconds: the client waits for the id meanwhile)
// stops, and the job goes on in equal 16-row stand-in slabs, said in the submit's log line.
TEST(MasterServer, AProbeOverItsTimeLeavesEqualSlabs) {
  const fs::path dir = scratch("probe_budget");
  const SkyAndWallJob job = skyAndWallJob(dir);
  CostCutFarm farm(dir / "spool", [](MasterOptions& o) { o.probeSeconds = 1e-9; });
  ASSERT_TRUE(farm.alive);
  ASSERT_EQ(uploadAndSubmit(farm.client, dir / "farm.psd", false, job.settings, job.bundle), "j1");
  EXPECT_GE(farm.log.logged("1 frames of 4 slabs, equal: not cut by cost: row cost probe: over its 1e-09 s after 1 of 32 rows"), 0);
  EXPECT_EQ(statusNow(farm.client, "j1").slabs_total(), 4u);
}

// The cut's slabs stay within MasterOptions::maxResultBytes of result each (the master holds
// results whole while it receives and spools them): a cap below one row's result gives
// one-row slabs, still cut by cost.
TEST(MasterServer, ACutByCostKeepsEachResultWithinItsCap) {
  const fs::path dir = scratch("result_cap");
  const SkyAndWallJob job = skyAndWallJob(dir);
  CostCutFarm farm(dir / "spool", [](MasterOptions& o) { o.maxResultBytes = 1; });
  ASSERT_TRUE(farm.alive);
  ASSERT_EQ(uploadAndSubmit(farm.client, dir / "farm.psd", false, job.settings, job.bundle), "j1");
  EXPECT_GE(farm.log.logged("1 frames of 64 slabs, cut by cost (probe "), 0);
  EXPECT_EQ(statusNow(farm.client, "j1").slabs_total(), 64u);
}

// A job cut by cost survives a restart with its cut (slab_cut_file.h): stopped with frame 1
// written and one slab of frame 2 accepted, the master started again on its spool (no worker
// alive, so a new probe could not cut the same way) asks for the one missing slab only, with
// the rows of the first run's cut, and the frames are the in-process render's.
TEST(MasterServer, AJobCutByCostIsResumedWithItsCut) {
  const fs::path dir = scratch("by_cost_resume");
  SkyAndWallJob job = skyAndWallJob(dir);
  job.settings.frameFirst = 1;
  job.settings.frameLast = 2;
  std::vector<v1::SlabAssignment> first, second;
  {
    CostCutFarm farm(dir / "spool");
    ASSERT_TRUE(farm.alive);
    ASSERT_EQ(uploadAndSubmit(farm.client, dir / "farm.psd", false, job.settings, job.bundle), "j1");
    fakeWorker(farm.worker, 3, {}, job.scene, &first);  // frame 1's two slabs, one of frame 2
    ASSERT_TRUE(waitFor(farm.client, "j1", [](const v1::JobStatus& s) { return s.frames_done() == 1 && s.slabs_done() == 3; }));
  }
  ASSERT_EQ(first.size(), 3u);
  RunningMaster master(dir / "spool", [](MasterOptions& o) { o.defaultSlabRows = 0; });
  Peer client(master.endpoint(), "client2");
  Peer worker(master.endpoint(), "worker2");
  EXPECT_EQ(statusNow(client, "j1").slabs_done(), 3u);  // the kept slab still fits the cut
  fakeWorker(worker, 1, {}, job.scene, &second);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].frame(), 2);
  // Frame 2's two slabs, between them, are frame 1's two: the same cut.
  std::vector<std::pair<uint32_t, uint32_t>> frame1, frame2{{first[2].y0(), first[2].y1()}, {second[0].y0(), second[0].y1()}};
  for (int i = 0; i < 2; ++i) frame1.push_back({first[size_t(i)].y0(), first[size_t(i)].y1()});
  std::sort(frame1.begin(), frame1.end());
  std::sort(frame2.begin(), frame2.end());
  EXPECT_EQ(frame1, frame2);
  EXPECT_EQ(finalStatus(client, "j1").state(), v1::JobStatus::DONE);
  ASSERT_TRUE(renderFramesInProcess(job.scene, job.settings, (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "farm_0001.psd"), readFile(dir / "local_0001.psd"));
  EXPECT_EQ(readFile(dir / "farm_0002.psd"), readFile(dir / "local_0002.psd"));
  EXPECT_FALSE(fs::exists(dir / "spool" / "results" / "j1"));  // the cut went with the job's results
}

// Submits kJob; then, as a worker, takes the first slab and sends its rendered result.
std::string submitAndSendTheFirstResult(Peer& client, Peer& worker, const fs::path& out,
                                        std::unique_ptr<FrameRenderer>& renderer) {
  const std::string job = uploadAndSubmit(client, out);
  sayHello(worker);
  askForWork(worker);
  std::optional<WireMessage> first = worker.next(v1::Envelope::kAssignment);
  EXPECT_TRUE(first) << "no first assignment";
  if (first) worker.send(renderedResult(renderer, first->envelope.assignment()));
  return job;
}

// Results off the loop: while a worker's result is decoded and written to the spool (held on
// the intake thread), status is answered within 200 ms, the result is not booked and the
// worker gets no more work (its next assignment is its acknowledgement); once released, the
// result's spool file exists, the slab counts, the next assignment comes, and the job ends with
// the in-process PSD.
TEST(MasterServer, AnswersWhileAResultIsSpooledAndAcknowledgesItOnlyAfter) {
  const fs::path dir = scratch("intake");
  HeldWrites held;
  RunningMaster master(dir / "spool", [&](MasterOptions& o) { held.hookIntake(o); });
  ReleaseAtEnd releaser{held};
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  client.socket.set(zmq::sockopt::rcvtimeo, 1000);
  std::unique_ptr<FrameRenderer> renderer;
  const std::string job = submitAndSendTheFirstResult(client, worker, dir / "farm.psd", renderer);
  ASSERT_EQ(job, "j1");
  askForWork(worker);
  ASSERT_TRUE(held.waitEntered(10s)) << "the result never reached the intake";
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    expectStatusAnsweredSoon(client, job, "a result is at the intake");
  }
  EXPECT_EQ(statusNow(client, job).slabs_done(), 0u) << "booked before its spool file was written";
  worker.socket.set(zmq::sockopt::rcvtimeo, 300);
  EXPECT_FALSE(worker.next(v1::Envelope::kAssignment)) << "more work before the result was spooled";
  held.release();
  worker.socket.set(zmq::sockopt::rcvtimeo, 10000);
  std::optional<WireMessage> second = worker.next(v1::Envelope::kAssignment);
  ASSERT_TRUE(second) << "no assignment after the result was booked";
  EXPECT_EQ(statusNow(client, job).slabs_done(), 1u);
  EXPECT_TRUE(fs::exists(dir / "spool" / "results" / "j1" / "0_0.a1.slab"));
  worker.send(renderedResult(renderer, second->envelope.assignment()));
  askForWork(worker);
  std::optional<WireMessage> third = worker.next(v1::Envelope::kAssignment);
  ASSERT_TRUE(third);
  worker.send(renderedResult(renderer, third->envelope.assignment()));
  const v1::JobStatus s = finalStatus(client, job);
  EXPECT_EQ(s.state(), v1::JobStatus::DONE) << s.error();
  ASSERT_TRUE(renderFramesInProcess(makeDemoScene(), jobSettings(), (dir / "local.psd").string()).ok());
  EXPECT_EQ(readFile(dir / "farm.psd"), readFile(dir / "local.psd"));
}

// Backpressure: with an intake of one result and that one held, the loop reads no message (a
// status request waits in ZeroMQ's queue) until the result is back; then it is answered.
TEST(MasterServer, AFullIntakeStopsTheLoopReadingUntilAResultIsBack) {
  const fs::path dir = scratch("intakefull");
  HeldWrites held;
  RunningMaster master(dir / "spool", [&](MasterOptions& o) {
    held.hookIntake(o);
    o.resultIntakeCapacity = 1;
  });
  ReleaseAtEnd releaser{held};
  Peer client(master.endpoint(), "client");
  Peer worker(master.endpoint(), "worker");
  std::unique_ptr<FrameRenderer> renderer;
  const std::string job = submitAndSendTheFirstResult(client, worker, dir / "farm.psd", renderer);
  ASSERT_EQ(job, "j1");
  ASSERT_TRUE(held.waitEntered(10s));
  client.socket.set(zmq::sockopt::rcvtimeo, 300);
  WireMessage ask;
  ask.envelope.mutable_status_request()->set_job_id(job);
  client.send(std::move(ask));
  EXPECT_FALSE(client.next(v1::Envelope::kStatus)) << "the loop read a message with its intake full";
  held.release();
  client.socket.set(zmq::sockopt::rcvtimeo, 5000);
  std::optional<WireMessage> late = client.next(v1::Envelope::kStatus);
  ASSERT_TRUE(late) << "the status request was not answered once the intake had room";
  ASSERT_EQ(late->envelope.status().jobs_size(), 1);
}

// The journal off the loop: while its writer thread holds the submit's row, status is answered
// within 200 ms and the client has no job id yet (a job a client was told of is journaled);
// once released, the id comes (and the log says the job was submitted).
TEST(MasterServer, AnswersWhileTheJournalCommitsAndRepliesToASubmitOnlyAfter) {
  const fs::path dir = scratch("journalheld");
  HeldWrites held;
  RunningMaster master(dir / "spool", [&](MasterOptions& o) { held.hookJournal(o); });
  ReleaseAtEnd releaser{held};
  Peer client(master.endpoint(), "client");
  Peer other(master.endpoint(), "other");
  other.socket.set(zmq::sockopt::rcvtimeo, 1000);
  std::string job;
  std::atomic<bool> answered{false};
  std::thread submitter([&] {
    job = uploadAndSubmit(client, dir / "farm.psd");
    answered = true;
  });
  ASSERT_TRUE(held.waitEntered(10s)) << "the submit's row never reached the journal's thread";
  for (int i = 0; i < 5; ++i) {
    SCOPED_TRACE(i);
    expectStatusAnsweredSoon(other, "j1", "the journal commits the submit");
  }
  EXPECT_FALSE(answered.load()) << "the client had its id before the row committed";
  EXPECT_EQ(held.logged("job j1 submitted"), -1);
  held.release();
  submitter.join();
  EXPECT_EQ(job, "j1");
  EXPECT_GE(held.logged("job j1 submitted"), 0);
}

TEST(MasterServer, HostileInputLeavesItServing) {
  const fs::path dir = scratch("hostile");
  RunningMaster master(dir / "spool");
  Peer attacker(master.endpoint(), "attacker");
  std::mt19937 rng(1234);
  for (int i = 0; i < 300; ++i) {
    std::vector<zmq::message_t> frames;
    const int n = 1 + int(rng() % 4);
    for (int f = 0; f < n; ++f) {
      std::string bytes(rng() % 200, '\0');
      for (char& c : bytes) c = char(rng());
      frames.emplace_back(bytes.data(), bytes.size());
    }
    for (size_t f = 0; f < frames.size(); ++f)
      (void)attacker.socket.send(frames[f], f + 1 < frames.size() ? zmq::send_flags::sndmore : zmq::send_flags::none);
  }
  // A wrong protocol version, a result without a hello, a submit without a bundle.
  v1::Envelope wrong;
  wrong.set_protocol_version(99);
  wrong.mutable_status_request();
  const std::string bytes = wrong.SerializeAsString();
  (void)attacker.socket.send(zmq::buffer(bytes));
  WireMessage result;
  result.envelope.mutable_result()->set_job_id("j9");
  attacker.send(std::move(result));
  // An oversized header (the codec's 64 KiB limit): dropped like the rest.
  v1::Envelope big;
  big.set_protocol_version(proto::kProtocolVersion);
  big.mutable_status_request()->set_job_id(std::string(100000, 'x'));
  const std::string bigBytes = big.SerializeAsString();
  (void)attacker.socket.send(zmq::buffer(bigBytes));
  WireMessage submit;
  setJobSubmitSettings(*submit.envelope.mutable_submit(), RenderSettings{});
  attacker.send(std::move(submit));
  std::optional<WireMessage> refused = attacker.next(v1::Envelope::kError);
  ASSERT_TRUE(refused);
  EXPECT_NE(refused->envelope.error().message().find("bundle was not uploaded"), std::string::npos);
  // Still serving: an honest client gets its answer.
  Peer client(master.endpoint(), "client");
  WireMessage ask;
  ask.envelope.mutable_list_workers();
  client.send(std::move(ask));
  EXPECT_TRUE(client.next(v1::Envelope::kWorkers));
  EXPECT_TRUE(master.status().isOk());
}

}  // namespace
}  // namespace slabfarm::master
