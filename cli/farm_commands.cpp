// The farm's subcommands (docs/commands.md, docs/farm.md):
//   slabfarm master --bind tcp://*:7450 --spool DIR [--output-root DIR]... [--shader-path DIR]...
//   slabfarm worker [--master ENDPOINT] [--cache DIR] [--cache-size MIB] [--staging DIR] [--threads N]
//                   [--shader-path DIR]... [--id ID]
//   slabfarm submit JOB.toml [--master ENDPOINT] [-o OUT] [--priority N] [--wait]
//   slabfarm status [JOB] [--json];  slabfarm cancel JOB;  slabfarm workers [--json]
// Thin: the daemons are master_server.h and worker_daemon.h, the client side farm_client.h.
// Exit codes: 0 done; 1 the farm said no, failed, or did not answer; 2 bad usage or job file.
// The daemons stop cleanly on SIGINT or SIGTERM (a second one ends the process at once).
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "demo_scene_file.h"
#include "hangup_signal.h"
#include "farm_client.h"
#include "limit_flags.h"
#include "master_server.h"
#include "progress_display.h"
#include "slabfarm/render_job.h"
#include "stop_signal.h"
#include "worker_daemon.h"

namespace slabfarm::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using namespace std::chrono_literals;

int usageError(const std::string& message) {
  std::fprintf(stderr, "slabfarm: error: %s\n", message.c_str());
  return 2;
}

void logLine(const std::string& line) {
  std::fprintf(stderr, "slabfarm: %s\n", line.c_str());
  std::fflush(stderr);
}

// --key and --master-key (docs/keys.md), for the worker and the client commands; from
// SLABFARM_KEY and SLABFARM_MASTER_KEY when not given.
void addPeerKeyOptions(CLI::App* cmd, std::string& key, std::string& masterKey) {
  cmd->add_option("--key", key, "this peer's CURVE key pair (a slabfarm keygen .key file)")
      ->envname("SLABFARM_KEY")
      ->type_name("FILE.key");
  cmd->add_option("--master-key", masterKey, "the master's public key (its .pub file)")
      ->envname("SLABFARM_MASTER_KEY")
      ->type_name("FILE.pub");
}

// --master, --timeout and the keys, shared by the client commands.
struct ClientOptions {
  std::string master = client::kDefaultMasterEndpoint;
  double timeoutSeconds = 10;
  std::string key, masterKey;
};

void addClientOptions(CLI::App* cmd, ClientOptions& o) {
  cmd->add_option("--master", o.master, "the master's endpoint")
      ->envname("SLABFARM_MASTER")
      ->type_name("ENDPOINT")
      ->capture_default_str();
  cmd->add_option("--timeout", o.timeoutSeconds, "seconds to wait for the master's answer")
      ->check(CLI::Range(0.1, 3600.0))
      ->type_name("SECONDS")
      ->capture_default_str();
  addPeerKeyOptions(cmd, o.key, o.masterKey);
}

Result<client::FarmClient> connectTo(const ClientOptions& o) {
  return client::FarmClient::connect(o.master, std::chrono::milliseconds(int64_t(o.timeoutSeconds * 1000)),
                                     client::ClientKeyFiles{o.key, o.masterKey});
}

// --- master ----------------------------------------------------------------------------------

struct MasterCommand {
  std::string bind = "tcp://127.0.0.1:7450";  // safe by default: loopback (docs/keys.md)
  std::string key, authorized;
  bool insecure = false;
  std::string spool;
  std::vector<std::string> shaderPath;
  std::vector<std::string> outputRoots;  // empty: <spool>/outputs
  uint32_t slabRows = 0;  // 0: cut by cost (docs/slab-planning.md)
  uint32_t probeScale = 8;
  std::string http, httpToken;  // the HTTP side (docs/api.md)
  std::shared_ptr<master::MasterLimits> limits =
      std::make_shared<master::MasterLimits>(master::defaultMasterLimits(machineMemoryBytes()));
};

int runMaster(const MasterCommand& o) {
  master::MasterOptions mo;
  mo.bind = o.bind;
  mo.spool = o.spool;
  mo.shaderPath = o.shaderPath;
  mo.outputRoots.assign(o.outputRoots.begin(), o.outputRoots.end());
  mo.defaultSlabRows = o.slabRows;
  mo.probeScale = o.probeScale;
  mo.limits = *o.limits;
  mo.keyFile = o.key;
  mo.authorizedFile = o.authorized;
  mo.insecure = o.insecure;
  mo.http = o.http;
  mo.httpToken = o.httpToken;
  const HangupSignal hangup;
  mo.reloadKeys = hangup.flag();
  mo.log = logLine;
  std::error_code ec;
  fs::create_directories(mo.spool, ec);
  if (ec) return reportError("--spool " + o.spool + ": " + ec.message());
  Result<std::unique_ptr<master::MasterServer>> server = master::MasterServer::bind(mo);
  if (!server.ok()) return reportError(server.status());
  const StopSignal stop;
  // The endpoint on stdout (a port chosen with :0 is known only now) for scripts and tests.
  std::printf("%s\n", server.value()->endpoint().c_str());
  if (!server.value()->httpUrl().empty()) std::printf("%s\n", server.value()->httpUrl().c_str());  // likewise
  std::fflush(stdout);
  Status st = server.value()->run(stop.flag());
  if (!st.isOk()) return reportError(st);
  logLine("master stopped");
  return 0;
}

// --- worker ----------------------------------------------------------------------------------

struct WorkerCommand {
  std::string master = client::kDefaultMasterEndpoint;
  std::string cache, staging, id;
  uint64_t cacheMiB = worker::kDefaultBlobCacheBytes >> 20;  // the blob cache's bound
  uint32_t threads = 0;
  std::vector<std::string> shaderPath;
  int parentPid = 0;  // `render -j N`: end with that process
  std::string key, masterKey;
  uint64_t slabMemoryMiB = 0;  // the slab process's memory limit (docs/sandbox.md); 0: the host's memory
  bool inProcess = false;      // no slab process (measurements only)
};

// $XDG_CACHE_HOME/slabfarm/bundles, else ~/.cache/slabfarm/bundles, else the temporary folder's.
fs::path defaultCache() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "slabfarm" / "bundles";
  if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "slabfarm" / "bundles";
  std::error_code ec;
  return fs::temp_directory_path(ec) / ("slabfarm-cache-" + std::to_string(::getuid())) / "bundles";
}

int runWorker(const WorkerCommand& o) {
  if (o.parentPid > 0) {
    // Spawned by `render -j N`: the kernel ends this worker when that process ends, even by
    // SIGKILL; one already gone before the call is caught by the getppid check.
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != pid_t(o.parentPid)) return reportError("--parent-pid " + std::to_string(o.parentPid) + ": that process is gone");
  }
  worker::WorkerDaemonOptions wo;
  wo.master = o.master;
  wo.workerId = o.id;
  wo.cacheDir = o.cache.empty() ? defaultCache() : fs::path(o.cache);
  wo.cacheBytes = o.cacheMiB << 20;
  wo.shaderPath = o.shaderPath;
  wo.threads = o.threads;
  wo.keyFile = o.key;
  wo.masterKeyFile = o.masterKey;
  wo.slabMemoryBytes = o.slabMemoryMiB << 20;
  wo.sandbox = !o.inProcess;
  wo.log = logLine;
  // Staging: per process (two workers on one host may render copies of the same slab), fresh,
  // and removed at the end unless the user named it.
  fs::path ownStaging;
  std::error_code ec;
  if (o.staging.empty()) {
    std::string pattern = (fs::temp_directory_path(ec) / "slabfarm-staging-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr)
      return reportError(pattern + ": cannot create the staging folder: " + std::strerror(errno));
    ownStaging = pattern;
    wo.stagingDir = ownStaging;
  } else {
    wo.stagingDir = o.staging;
  }
  const StopSignal stop;
  Status st = worker::runWorkerDaemon(wo, stop.flag());
  if (!ownStaging.empty()) fs::remove_all(ownStaging, ec);
  if (!st.isOk()) return reportError(st);
  return 0;
}

// --- submit ----------------------------------------------------------------------------------

struct SubmitCommand {
  ClientOptions client;
  std::string job;
  std::string output;
  int32_t priority = 0;
  bool wait = false;
  CLI::Option* outputOption = nullptr;
};

int runSubmit(const SubmitCommand& o) {
  Result<RenderJob> loaded = loadRenderJob(o.job);
  if (!loaded.ok()) return usageError(loaded.status().message());
  RenderJob job = loaded.value();
  // The built-in demo travels as a .sfdemo file: the workers build the same scene from it.
  const DemoSceneFile demoFile(job.demo);
  if (job.demo) {
    if (!demoFile.status().isOk()) return reportError(demoFile.status());
    job.scene = demoFile.path();
  }
  if (job.scene.empty()) return usageError(o.job + ": no scene: a farm job names its scene file");
  const std::string pattern = o.outputOption->count() > 0 ? o.output : job.output;
  if (pattern.empty()) return usageError(o.job + ": no output: give -o OUT or output in the job file");
  if (Status st = validateRenderSettings(job.settings); !st.isOk()) return usageError(o.job + ": " + st.message());

  Result<client::FarmClient> farm = connectTo(o.client);
  if (!farm.ok()) return usageError(farm.status().message());
  // A path on the master's disk, as given: absolute under one of its output roots, or relative
  // to its first root (docs/output-roots.md); the master refuses any other.
  Result<client::Submitted> submitted = farm.value().submit(job, job.scene, pattern, o.priority);
  if (!submitted.ok()) return reportError(submitted.status());
  for (const std::string& w : submitted.value().warnings) std::fprintf(stderr, "slabfarm: warning: %s\n", w.c_str());
  // What the submit cost (docs/bundles.md): an unchanged scene uploads nothing.
  std::fprintf(stderr, "slabfarm: scene: %u files, uploaded %u blobs, %llu bytes\n", submitted.value().files,
               submitted.value().blobsUploaded, static_cast<unsigned long long>(submitted.value().bytesUploaded));
  const std::string id = submitted.value().jobId;
  std::printf("%s\n", id.c_str());
  std::fflush(stdout);
  if (!o.wait) return 0;

  const StopSignal stop;
  client::ProgressDisplay display(::isatty(STDERR_FILENO) == 1, stderr);
  Result<client::FarmJobStatus> final = farm.value().wait(
      id, [&](const client::FarmProgress& p) { display.update(p); }, [&stop] { return stop.requested(); },
      client::WaitOptions{500ms, std::max<std::chrono::milliseconds>(
                                     120s, std::chrono::milliseconds(int64_t(o.client.timeoutSeconds * 1000)))});
  display.finish();
  if (!final.ok()) {
    if (final.status().code() == StatusCode::kCancelled)
      return reportError("stopped waiting; job " + id + " goes on (slabfarm cancel " + id + " stops it)");
    return reportError(final.status());
  }
  const client::FarmJobStatus& s = final.value();
  if (s.state != client::JobState::kDone)
    return reportError("job " + id + " " + client::jobStateName(s.state) + (s.error.empty() ? "" : ": " + s.error));
  for (const std::string& out : s.outputs) std::printf("%s\n", out.c_str());
  std::fprintf(stderr, "slabfarm: job %s done: %zu frame%s in %.1f s\n", id.c_str(), s.outputs.size(),
               s.outputs.size() == 1 ? "" : "s", display.elapsedSeconds());
  return 0;
}

// --- status, cancel, workers -----------------------------------------------------------------

// The objects the client library made with slabfarm/status_json.h: the API's schema (docs/api.md).
ordered_json jobJson(const client::FarmJobStatus& s) { return ordered_json::parse(s.json); }
ordered_json workerJson(const client::FarmWorkerStatus& w) { return ordered_json::parse(w.json); }

// Left-aligned columns wide enough for every cell.
void printTable(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> width;
  for (const auto& row : rows)
    for (size_t i = 0; i < row.size(); ++i) {
      if (width.size() <= i) width.push_back(0);
      width[i] = std::max(width[i], row[i].size());
    }
  for (const auto& row : rows) {
    std::string line;
    for (size_t i = 0; i < row.size(); ++i) {
      line += row[i];
      if (i + 1 < row.size()) line += std::string(width[i] - row[i].size() + 2, ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    std::printf("%s\n", line.c_str());
  }
}

std::vector<std::string> jobRow(const client::FarmJobStatus& s) {
  return {s.jobId, client::jobStateName(s.state),
          std::to_string(s.framesDone) + "/" + std::to_string(s.framesTotal),
          std::to_string(s.slabsDone) + "/" + std::to_string(s.slabsTotal), s.error};
}

struct StatusCommand {
  ClientOptions client;
  std::string job;
  bool json = false;
};

int runStatus(const StatusCommand& o) {
  Result<client::FarmClient> farm = connectTo(o.client);
  if (!farm.ok()) return usageError(farm.status().message());
  Result<std::vector<client::FarmJobStatus>> jobs = farm.value().status(o.job);
  if (!jobs.ok()) return reportError(jobs.status());
  if (o.json) {
    // One job asked for: its object; all jobs: {"jobs": [...]}.
    if (!o.job.empty() && jobs.value().size() == 1) {
      std::printf("%s\n", jobJson(jobs.value()[0]).dump(2).c_str());
    } else {
      ordered_json list = ordered_json::array();
      for (const client::FarmJobStatus& s : jobs.value()) list.push_back(jobJson(s));
      std::printf("%s\n", ordered_json{{"jobs", list}}.dump(2).c_str());
    }
    return 0;
  }
  std::vector<std::vector<std::string>> rows = {{"JOB", "STATE", "FRAMES", "SLABS", "ERROR"}};
  for (const client::FarmJobStatus& s : jobs.value()) rows.push_back(jobRow(s));
  printTable(rows);
  if (!o.job.empty())
    for (const client::FarmJobStatus& s : jobs.value())
      for (const std::string& out : s.outputs) std::printf("  %s\n", out.c_str());
  return 0;
}

struct CancelCommand {
  ClientOptions client;
  std::string job;
};

int runCancel(const CancelCommand& o) {
  Result<client::FarmClient> farm = connectTo(o.client);
  if (!farm.ok()) return usageError(farm.status().message());
  Result<client::FarmJobStatus> s = farm.value().cancel(o.job);
  if (!s.ok()) return reportError(s.status());
  std::printf("%s %s\n", s.value().jobId.c_str(), client::jobStateName(s.value().state));
  return 0;
}

struct WorkersCommand {
  ClientOptions client;
  bool json = false;
};

int runWorkers(const WorkersCommand& o) {
  Result<client::FarmClient> farm = connectTo(o.client);
  if (!farm.ok()) return usageError(farm.status().message());
  Result<std::vector<client::FarmWorkerStatus>> workers = farm.value().workers();
  if (!workers.ok()) return reportError(workers.status());
  if (o.json) {
    ordered_json list = ordered_json::array();
    for (const client::FarmWorkerStatus& w : workers.value()) list.push_back(workerJson(w));
    std::printf("%s\n", ordered_json{{"workers", list}}.dump(2).c_str());
    return 0;
  }
  std::vector<std::vector<std::string>> rows = {{"WORKER", "ALIVE", "THREADS", "SLABS", "HEARD", "VERSION"}};
  for (const client::FarmWorkerStatus& w : workers.value()) {
    char heard[32];
    std::snprintf(heard, sizeof heard, "%.1f s ago", double(w.millisecondsSinceHeartbeat) / 1000.0);
    rows.push_back({w.workerId, w.alive ? "yes" : "no", std::to_string(w.threads),
                    std::to_string(w.slabsInFlight), heard, w.version.empty() ? "?" : w.version + " (" + w.gitCommit + ")"});
  }
  printTable(rows);
  return 0;
}

}  // namespace

void addFarmCommands(CLI::App& app, CommandRun& run) {
  {
    auto o = std::make_shared<MasterCommand>();
    CLI::App* cmd = app.add_subcommand("master", "run the farm's master daemon (workers and clients connect to it)");
    cmd->add_option("--bind", o->bind, "ZeroMQ endpoint to bind; tcp://HOST:0 picks a free port (printed on stdout)")
        ->type_name("ENDPOINT")
        ->capture_default_str();
    cmd->add_option("--spool", o->spool, "folder for scene bundles and per-job scratch (created)")
        ->type_name("DIR")
        ->required();
    cmd->add_option("--shader-path", o->shaderPath, "folder searched first for the jobs' shaders (repeatable; the master runs the Proc phase)")
        ->type_name("DIR")
        ->allow_extra_args(false);
    cmd->add_option("--output-root", o->outputRoots,
                    "folder jobs' outputs must resolve under (repeatable, created; relative outputs go under the "
                    "first; default SPOOL/outputs)")
        ->type_name("DIR")
        ->allow_extra_args(false);
    cmd->add_option("--slab-rows", o->slabRows,
                    "pixel rows per slab for jobs with slab_rows = 0 (0: slabs cut by measured cost)")
        ->check(CLI::Range(0u, kMaxSlabRows))
        ->type_name("H")
        ->capture_default_str();
    cmd->add_option("--probe-scale", o->probeScale,
                    "the cost probe of a job cut by cost renders 1/N of the width and height")
        ->check(CLI::Range(1u, 64u))
        ->type_name("N")
        ->capture_default_str();
    addMasterLimitFlags(*cmd, o->limits);
    cmd->add_option("--key", o->key, "the master's CURVE key pair (a slabfarm keygen .key file): traffic encrypted, only --authorized keys let in")
        ->type_name("FILE.key");
    cmd->add_option("--authorized", o->authorized, "the keys let in, one 'ROLE Z85KEY NAME' line each (worker, client, admin); read again on SIGHUP")
        ->type_name("FILE");
    cmd->add_flag("--insecure", o->insecure, "serve a non-loopback address without keys (anyone who reaches it is an admin), or --http without a token");
    cmd->add_option("--http", o->http, "serve /metrics and the JSON API /api/v1/... (read-only) on ADDR:PORT; port 0 picks one (its URL printed on stdout after the endpoint)")
        ->type_name("ADDR:PORT");
    cmd->add_option("--http-token", o->httpToken, "file holding the bearer token HTTP requests must send (Authorization: Bearer TOKEN); needed off loopback")
        ->type_name("FILE");
    cmd->footer("Stops on SIGINT or SIGTERM; SIGHUP re-reads --authorized. Without --key it binds only loopback "
                "(docs/keys.md). Exit codes: 0 stopped, 1 could not bind or serve, 2 bad usage.");
    cmd->callback([o, &run] { run = [o] { return runMaster(*o); }; });
  }
  {
    auto o = std::make_shared<WorkerCommand>();
    CLI::App* cmd = app.add_subcommand("worker", "run a worker daemon: renders slabs for a master, reconnecting forever");
    cmd->add_option("--master", o->master, "the master's endpoint")
        ->envname("SLABFARM_MASTER")
        ->type_name("ENDPOINT")
        ->capture_default_str();
    cmd->add_option("--cache", o->cache, "scene bundle cache (default: $XDG_CACHE_HOME or ~/.cache, slabfarm/bundles)")
        ->type_name("DIR");
    cmd->add_option("--cache-size", o->cacheMiB, "the cache's bound for scene files, MiB: least recently used ones go first, never a running slab's (docs/bundles.md)")
        ->check(CLI::Range(uint64_t(1), uint64_t(1) << 40))
        ->type_name("MIB")
        ->capture_default_str();
    cmd->add_option("--staging", o->staging, "folder for the shaders' files while a slab renders (default: a fresh one in $TMPDIR, removed at the end)")
        ->type_name("DIR");
    cmd->add_option("--threads", o->threads, "render threads; 0: one per core")
        ->check(CLI::Range(0u, kMaxRenderThreads))
        ->type_name("N")
        ->capture_default_str();
    cmd->add_option("--shader-path", o->shaderPath, "folder searched first for shaders (repeatable; a worker renders with its own)")
        ->type_name("DIR")
        ->allow_extra_args(false);
    cmd->add_option("--id", o->id, "worker id (default: HOSTNAME-PID)")->type_name("ID");
    cmd->add_option("--slab-memory", o->slabMemoryMiB,
                    "memory limit of the slab process, MiB (docs/sandbox.md; 0: the host's physical memory)")
        ->type_name("MIB")
        ->capture_default_str();
    cmd->add_flag("--in-process", o->inProcess,
                  "render slabs in the daemon itself, without the slab process: a crashing shader takes the daemon down (measurements only)");
    cmd->add_option("--parent-pid", o->parentPid, "end when that process ends (used by render -j)")->group("");
    addPeerKeyOptions(cmd, o->key, o->masterKey);
    cmd->footer("Stops on SIGINT or SIGTERM (after the slab in progress). Exit codes: 0 stopped, 1 bad options "
                "(cache, shaders), 2 bad usage.");
    cmd->callback([o, &run] { run = [o] { return runWorker(*o); }; });
  }
  {
    auto o = std::make_shared<SubmitCommand>();
    CLI::App* cmd = app.add_subcommand("submit", "submit a job file to the farm; prints the job id");
    cmd->add_option("job", o->job, "TOML job file (docs/render-settings.md) naming its scene and output")
        ->type_name("JOB.toml")
        ->required();
    o->outputOption = cmd->add_option("-o,--output", o->output,
                                      "output pattern, overriding the job's: a path on the master, absolute under one of its "
                                      "--output-root folders or relative to the first")
                          ->type_name("OUT");
    cmd->add_option("--priority", o->priority, "higher runs first")->type_name("N")->capture_default_str();
    cmd->add_flag("--wait", o->wait, "follow the job to its end: exit 0 done, 1 failed or cancelled");
    addClientOptions(cmd, o->client);
    cmd->callback([o, &run] { run = [o] { return runSubmit(*o); }; });
  }
  {
    auto o = std::make_shared<StatusCommand>();
    CLI::App* cmd = app.add_subcommand("status", "show the farm's jobs, or one job");
    cmd->add_option("job", o->job, "job id (default: every job)")->type_name("JOB");
    cmd->add_flag("--json", o->json, "print JSON instead of a table");
    addClientOptions(cmd, o->client);
    cmd->callback([o, &run] { run = [o] { return runStatus(*o); }; });
  }
  {
    auto o = std::make_shared<CancelCommand>();
    CLI::App* cmd = app.add_subcommand("cancel", "cancel a job");
    cmd->add_option("job", o->job, "job id")->type_name("JOB")->required();
    addClientOptions(cmd, o->client);
    cmd->callback([o, &run] { run = [o] { return runCancel(*o); }; });
  }
  {
    auto o = std::make_shared<WorkersCommand>();
    CLI::App* cmd = app.add_subcommand("workers", "list the workers the master knows");
    cmd->add_flag("--json", o->json, "print JSON instead of a table");
    addClientOptions(cmd, o->client);
    cmd->callback([o, &run] { run = [o] { return runWorkers(*o); }; });
  }
}

}  // namespace slabfarm::cli
