// runMasterLoad (master_load_run.h).
#include "master_load_run.h"

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <tuple>

#include <zmq.hpp>

#include "master_server.h"
#include "slab_replay.h"
#include "slabfarm/demo_scene.h"
#include "slabfarm/in_process_render.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/render_job.h"
#include "slabfarm/sha256.h"
#include "thread_cpu_time.h"

namespace slabfarm::master::load {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto seconds = [](const timeval& t) { return double(t.tv_sec) + double(t.tv_usec) * 1e-6; };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

Result<RenderSettings> scenarioSettings(const LoadScenario& s) {
  std::ostringstream job;
  job << "demo = true\n[render]\nsize = \"" << s.width << "x" << s.height
      << "\"\nsubpixels = 1\nlayers = \"default\"\nshutter = 0\nthreads = 1\nslab_rows = " << s.slabRows << "\n";
  Result<RenderJob> parsed = parseRenderJob(job.str(), "load job");
  if (!parsed.ok()) return parsed.status();
  RenderSettings settings = parsed.value().settings;
  settings.frameFirst = 1;
  settings.frameLast = s.framesPerJob;
  return settings;
}

// The master on a free loopback port, served by a thread until stop(); counts the workers it
// declares dead and measures its loop thread's CPU time.
class ServedMaster {
 public:
  static Result<std::unique_ptr<ServedMaster>> start(const LoadScenario& s) {
    auto served = std::unique_ptr<ServedMaster>(new ServedMaster);
    MasterOptions o;
    o.bind = "tcp://127.0.0.1:0";
    o.spool = s.dir / "spool";
    o.outputRoots = {s.dir};  // the frames go beside the spool
    o.heartbeat = s.heartbeat;
    ServedMaster* self = served.get();
    o.log = [self](const std::string& line) {
      if (line.find("is silent: dead") != std::string::npos) ++self->dead_;
    };
    Result<std::unique_ptr<MasterServer>> bound = MasterServer::bind(std::move(o));
    if (!bound.ok()) return bound.status();
    served->server_ = std::move(bound).value();
    served->thread_ = std::thread([self] {
      const double cpu0 = threadCpuSeconds();
      const Clock::time_point t0 = Clock::now();
      self->status_ = self->server_->run(self->stop_);
      self->loopCpu_ = threadCpuSeconds() - cpu0;
      self->lifetime_ = std::chrono::duration<double>(Clock::now() - t0).count();
    });
    return served;
  }
  ~ServedMaster() { stop(); }
  std::string endpoint() const { return server_->endpoint(); }
  int declaredDead() const { return dead_.load(); }
  // Stops the loop; its CPU time and how long it ran, once stopped.
  std::pair<double, double> stop() {
    if (thread_.joinable()) {
      stop_ = true;
      thread_.join();
    }
    return {loopCpu_, lifetime_};
  }

 private:
  ServedMaster() = default;
  std::unique_ptr<MasterServer> server_;
  std::atomic<bool> stop_{false};
  std::atomic<int> dead_{0};
  Status status_;
  double loopCpu_ = 0, lifetime_ = 0;
  std::thread thread_;
};

// The submitting client: uploads the bundle, submits jobs, watches them end.
class Submitter {
 public:
  explicit Submitter(const std::string& endpoint) {
    (void)proto::configureSocket(socket_);
    socket_.set(zmq::sockopt::rcvtimeo, 2000);
    socket_.connect(endpoint);
  }
  // The reply to `m` (the next message of that body with its request id), or nullopt.
  std::optional<proto::WireMessage> ask(proto::WireMessage&& m, v1::Envelope::BodyCase body) {
    const uint64_t id = next_++;
    m.envelope.set_request_id(id);
    if (!proto::send(socket_, std::move(m), zmq::send_flags::none).ok()) return std::nullopt;
    const Clock::time_point deadline = Clock::now() + 10s;
    while (Clock::now() < deadline) {
      std::optional<proto::Received> r = proto::recvFrom(socket_);
      if (!r) continue;
      if (!r->message.ok() || r->message.value().envelope.request_id() != id) continue;
      if (r->message.value().envelope.body_case() == body) return std::move(r->message).value();
      if (r->message.value().envelope.body_case() == v1::Envelope::kError) return std::nullopt;
    }
    return std::nullopt;
  }
  Result<std::string> submit(const RenderSettings& settings, const fs::path& output) {
    // The master only stores and serves the bundle: the simulated workers never open it.
    const std::string bundle = "the load test's scene bundle";
    const Sha256 hash = sha256Of(std::span(reinterpret_cast<const uint8_t*>(bundle.data()), bundle.size()));
    const std::string hashBytes(hash.begin(), hash.end());
    if (!uploaded_) {
      proto::WireMessage chunk;
      chunk.envelope.mutable_bundle_chunk()->set_sha256(hashBytes);
      chunk.envelope.mutable_bundle_chunk()->set_offset(0);
      chunk.envelope.mutable_bundle_chunk()->set_total_size(bundle.size());
      chunk.payload.emplace_back(bundle.data(), bundle.size());
      if (!proto::send(socket_, std::move(chunk), zmq::send_flags::none).ok())
        return Status::ioError("load run: the bundle upload failed");
      uploaded_ = true;
    }
    proto::WireMessage submit;
    v1::JobSubmit* s = submit.envelope.mutable_submit();
    setJobSubmitSettings(*s, settings);
    s->mutable_bundle()->set_sha256(hashBytes);
    s->mutable_bundle()->set_size(bundle.size());
    s->set_output_pattern(output.string());
    std::optional<proto::WireMessage> reply = ask(std::move(submit), v1::Envelope::kSubmitted);
    if (!reply) return Status::ioError("load run: no submitted reply for " + output.string());
    return reply->envelope.submitted().job_id();
  }
  std::vector<v1::JobStatus> statuses() {
    proto::WireMessage m;
    m.envelope.mutable_status_request();
    std::optional<proto::WireMessage> reply = ask(std::move(m), v1::Envelope::kStatus);
    if (!reply) return {};
    return {reply->envelope.status().jobs().begin(), reply->envelope.status().jobs().end()};
  }
  int aliveWorkers() {
    proto::WireMessage m;
    m.envelope.mutable_list_workers();
    std::optional<proto::WireMessage> reply = ask(std::move(m), v1::Envelope::kWorkers);
    if (!reply) return -1;
    const auto& all = reply->envelope.workers().workers();
    return int(std::count_if(all.begin(), all.end(), [](const auto& w) { return w.alive(); }));
  }

 private:
  zmq::context_t context_{1};
  zmq::socket_t socket_{context_, zmq::socket_type::dealer};
  uint64_t next_ = 1;
  bool uploaded_ = false;
};

bool final(const v1::JobStatus& s) {
  return s.state() != v1::JobStatus::QUEUED && s.state() != v1::JobStatus::RUNNING;
}

// Each job's frames against the in-process render's, by frame order.
void compareOutputs(const std::vector<v1::JobStatus>& jobs, std::vector<std::string> reference, LoadReport& report) {
  std::sort(reference.begin(), reference.end());
  for (const v1::JobStatus& j : jobs) {
    std::vector<std::string> outputs(j.outputs().begin(), j.outputs().end());
    std::sort(outputs.begin(), outputs.end());
    if (outputs.size() != reference.size()) {
      report.problems.push_back("job " + j.job_id() + ": " + std::to_string(outputs.size()) + " frames, expected " +
                                std::to_string(reference.size()));
      continue;
    }
    for (size_t i = 0; i < outputs.size(); ++i)
      if (readFile(outputs[i]) != readFile(reference[i]))
        report.problems.push_back("job " + j.job_id() + ": " + outputs[i] + " differs from " + reference[i]);
  }
}

}  // namespace

Result<LoadReport> runMasterLoad(const LoadScenario& s) {
  Result<RenderSettings> settings = scenarioSettings(s);
  if (!settings.ok()) return settings.status();
  Result<SlabReplay> replay = SlabReplay::render(settings.value());
  if (!replay.ok()) return replay.status();
  fs::create_directories(s.dir / "local");
  Result<std::vector<RenderedFrame>> reference =
      renderFramesInProcess(makeDemoScene(), settings.value(), (s.dir / "local" / "local.psd").string());
  if (!reference.ok()) return reference.status();
  std::vector<std::string> referencePaths;
  for (const RenderedFrame& f : reference.value()) referencePaths.push_back(f.path);

  Result<std::unique_ptr<ServedMaster>> master = ServedMaster::start(s);
  if (!master.ok()) return master.status();
  const std::string endpoint = master.value()->endpoint();
  SimulatedWorkerOptions wo;
  wo.count = s.workers;
  wo.heartbeat = s.heartbeat;
  wo.renderTime = s.renderTime;
  SimulatedWorkers workers(endpoint, replay.value(), wo);
  Submitter client(endpoint);
  std::this_thread::sleep_for(200ms);  // the workers' hellos in before the jobs

  LoadReport report;
  const Clock::time_point t0 = Clock::now();
  const double cpu0 = processCpuSeconds();
  std::vector<std::string> ids;
  for (int j = 0; j < s.jobs; ++j) {
    fs::create_directories(s.dir / ("job" + std::to_string(j)));
    Result<std::string> id = client.submit(settings.value(), s.dir / ("job" + std::to_string(j)) / "farm.psd");
    if (!id.ok()) return id.status();
    ids.push_back(id.value());
  }
  StatusPoller pollers(endpoint, s.statusClients, ids);
  std::vector<v1::JobStatus> last;
  while (Clock::now() - t0 < s.timeout) {
    last = client.statuses();
    if (int(last.size()) == s.jobs && std::all_of(last.begin(), last.end(), final)) break;
    std::this_thread::sleep_for(50ms);
  }
  report.wallSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
  StatusPollReport polled = pollers.stop();
  report.processCpuSeconds = processCpuSeconds() - cpu0;
  report.workersAliveAtEnd = client.aliveWorkers();
  report.workers = workers.stop();
  std::tie(report.masterLoopCpuSeconds, report.masterSeconds) = master.value()->stop();
  report.workersDeclaredDead = master.value()->declaredDead();
  report.status = summarize(polled.milliseconds);
  report.statusUnanswered = polled.unanswered;
  report.peersCpuSeconds = report.workers.threadCpuSeconds + polled.threadCpuSeconds;
  report.jobsTotal = s.jobs;
  for (const v1::JobStatus& j : last) {
    report.slabs += j.slabs_done();
    if (j.state() == v1::JobStatus::DONE) ++report.jobsDone;
    else report.problems.push_back("job " + j.job_id() + " ended " + v1::JobStatus::State_Name(j.state()) + ": " + j.error());
  }
  if (int(last.size()) != s.jobs || report.jobsDone != s.jobs)
    report.problems.push_back(std::to_string(report.jobsDone) + " of " + std::to_string(s.jobs) + " jobs done in " +
                              std::to_string(s.timeout.count()) + " s");
  compareOutputs(last, referencePaths, report);
  return report;
}

std::string describe(const LoadScenario& s, const LoadReport& r) {
  char text[1024];
  std::snprintf(text, sizeof text,
                "%d workers, %d jobs x %d frames of %ux%u (%u-row slabs), render time %lld ms: %d/%d jobs done, "
                "%llu slabs in %.2f s (%.0f slabs/s)\n"
                "status (%d clients back to back): n %zu, p50 %.2f ms, p99 %.2f ms, max %.2f ms, unanswered %llu\n"
                "master loop thread CPU %.2f s over its %.2f s run (%.0f %%); process CPU over the jobs %.2f s, of "
                "which the simulated peers' threads %.2f s\n"
                "workers declared dead %d, alive at the end %d; longest master silence at a worker %lld ms; "
                "assignments %llu, results %llu, cancels %llu, master heartbeats %llu",
                s.workers, s.jobs, s.framesPerJob, s.width, s.height, s.slabRows, (long long)s.renderTime.count(),
                r.jobsDone, r.jobsTotal, (unsigned long long)r.slabs, r.wallSeconds,
                r.wallSeconds > 0 ? double(r.slabs) / r.wallSeconds : 0.0, s.statusClients, r.status.count,
                r.status.p50, r.status.p99, r.status.max, (unsigned long long)r.statusUnanswered,
                r.masterLoopCpuSeconds, r.masterSeconds,
                r.masterSeconds > 0 ? 100.0 * r.masterLoopCpuSeconds / r.masterSeconds : 0.0,
                r.processCpuSeconds, r.peersCpuSeconds, r.workersDeclaredDead, r.workersAliveAtEnd,
                (long long)r.workers.longestMasterSilence.count(), (unsigned long long)r.workers.assignments,
                (unsigned long long)r.workers.results, (unsigned long long)r.workers.cancels,
                (unsigned long long)r.workers.masterHeartbeats);
  std::string out = text;
  for (const std::string& p : r.problems) out += "\nproblem: " + p;
  return out;
}

}  // namespace slabfarm::master::load
