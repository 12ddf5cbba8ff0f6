// `slabfarm render -j N`: a master thread, N worker processes, one job (local_farm.h).
#include "local_farm.h"

#include <fcntl.h>
#include <pthread.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

#include "commands.h"
#include "farm_client.h"
#include "local_farm_keys.h"
#include "master_server.h"
#include "progress_display.h"
#include "stop_signal.h"

extern char** environ;

namespace slabfarm::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A fresh folder under the system's temporary folder, removed with everything in it.
class TempFolder {
 public:
  static Result<TempFolder> create() {
    std::error_code ec;
    std::string pattern = (fs::temp_directory_path(ec) / "slabfarm-render-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr)
      return Status::ioError(pattern + ": cannot create a temporary folder: " + std::strerror(errno));
    TempFolder t;
    t.path_ = pattern;
    return t;
  }
  TempFolder() = default;
  TempFolder(TempFolder&& o) noexcept : path_(std::exchange(o.path_, {})) {}
  TempFolder& operator=(TempFolder&&) = delete;
  ~TempFolder() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The master's log lines, collected from its thread and printed by the main thread; the last
// few are kept to explain a failure.
class LogQueue {
 public:
  void push(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    lines_.push_back(line);
    recent_.push_back(line);
    if (recent_.size() > 20) recent_.pop_front();
  }
  std::deque<std::string> take() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(lines_, {});
  }
  std::deque<std::string> recent() {
    std::lock_guard<std::mutex> lock(mutex_);
    return recent_;
  }

 private:
  std::mutex mutex_;
  std::deque<std::string> lines_, recent_;
};

// The master's run() in a thread; stopped and joined on destruction.
class MasterThread {
 public:
  explicit MasterThread(std::unique_ptr<master::MasterServer> server) : server_(std::move(server)) {
    // SIGINT/SIGTERM go to the main thread, whose handler's flag is what stops the run; the
    // thread inherits the mask it is created with.
    sigset_t stops, old;
    sigemptyset(&stops);
    sigaddset(&stops, SIGINT);
    sigaddset(&stops, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stops, &old);
    thread_ = std::thread([this] {
      Status st = server_->run(stop_);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        result_ = st;
      }
      ended_ = true;
    });
    pthread_sigmask(SIG_SETMASK, &old, nullptr);
  }
  ~MasterThread() {
    stop_ = true;
    thread_.join();
  }
  bool ended() const { return ended_; }
  Status result() {
    std::lock_guard<std::mutex> lock(mutex_);
    return result_;
  }

 private:
  std::unique_ptr<master::MasterServer> server_;
  std::atomic<bool> stop_{false}, ended_{false};
  std::mutex mutex_;
  Status result_;
  std::thread thread_;
};

// The worker processes: spawned, watched, and on destruction sent SIGTERM, given two seconds
// to finish the slab they render, then SIGKILLed, and reaped.
class WorkerProcesses {
 public:
  struct Child {
    pid_t pid = -1;
    fs::path log;
    bool exited = false;
    std::string how;  // "exited with code 1", "was killed by signal 9"
  };

  ~WorkerProcesses() { stop(); }

  Status spawn(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&files, STDERR_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    // Its own process group, so a terminal's Ctrl-C reaches this process only; default
    // signal dispositions and an empty mask whatever this process has.
    sigset_t none, defaults;
    sigemptyset(&none);
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigaddset(&defaults, SIGPIPE);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, args[0].c_str(), &files, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    posix_spawnattr_destroy(&attr);
    if (rc != 0) return Status::ioError("cannot start a worker (" + args[0] + "): " + std::strerror(rc));
    children_.push_back(Child{pid, log, false, {}});
    return Status::ok();
  }

  // Reaps the children that ended; returns the ones that ended since the last call.
  std::vector<Child> reap() {
    std::vector<Child> ended;
    for (Child& c : children_) {
      if (c.exited) continue;
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) != c.pid) continue;
      c.exited = true;
      c.how = WIFEXITED(status) ? "exited with code " + std::to_string(WEXITSTATUS(status))
                                : "was killed by signal " + std::to_string(WTERMSIG(status));
      ended.push_back(c);
    }
    return ended;
  }
  size_t running() const {
    size_t n = 0;
    for (const Child& c : children_) n += c.exited ? 0 : 1;
    return n;
  }

  void stop() {
    for (const Child& c : children_)
      if (!c.exited) ::kill(c.pid, SIGTERM);
    const auto until = std::chrono::steady_clock::now() + 2s;
    while (running() > 0 && std::chrono::steady_clock::now() < until) {
      reap();
      if (running() > 0) std::this_thread::sleep_for(10ms);
    }
    for (Child& c : children_) {
      if (c.exited) continue;
      ::kill(c.pid, SIGKILL);
      int status = 0;
      ::waitpid(c.pid, &status, 0);
      c.exited = true;
    }
  }

 private:
  std::vector<Child> children_;
};

// The last non-empty line of a worker's log, to say why it ended.
std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.empty() ? "(its log is empty)" : last;
}

Result<std::string> selfExecutable() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return Status::ioError("/proc/self/exe: " + ec.message() + " (the local farm needs Linux's /proc)");
  return self.string();
}

// Starts `workers` worker processes of this binary on `endpoint`, sharing one bundle cache in
// `temp`, each with its own staging folder and log, the render threads split between them.
Status spawnWorkers(const RenderJob& job, const std::string& self, const std::string& endpoint,
                    const fs::path& temp, const LocalFarmKeys& keys, int workers, WorkerProcesses& children) {
  // Workers look shaders up by name in their own path (docs/worker.md): a shader given as a
  // file is found through its folder.
  std::vector<std::string> shaderPath = job.settings.shaderPath;
  for (const ShaderSpec& s : job.settings.shaders) {
    if (!shaderSpecIsPath(s.nameOrPath)) continue;
    shaderPath.push_back(fs::absolute(fs::path(s.nameOrPath)).parent_path().string());
  }
  const uint32_t cores = std::max(1u, std::thread::hardware_concurrency());
  const uint32_t total = job.settings.threads > 0 ? job.settings.threads : cores;
  const uint32_t threads = std::max<uint32_t>(1, total / uint32_t(workers));
  for (int i = 1; i <= workers; ++i) {
    const std::string id = "local-" + std::to_string(i);
    std::vector<std::string> args = {self, "worker", "--master", endpoint,
                                     "--cache", (temp / "cache").string(),
                                     "--staging", (temp / ("staging-" + id)).string(),
                                     "--threads", std::to_string(threads),
                                     "--id", id, "--parent-pid", std::to_string(::getpid()),
                                     "--key", keys.workerKey.string(), "--master-key", keys.masterPublic.string()};
    for (const std::string& dir : shaderPath) {
      args.push_back("--shader-path");
      args.push_back(dir);
    }
    if (Status st = children.spawn(args, temp / (id + ".log")); !st.isOk()) return st;
  }
  return Status::ok();
}

// Returns once `workers` workers are alive (or after 10 s): the scheduler judges a failing slab
// against the workers alive at that moment, and the first slabs should go to all of them.
void waitForWorkers(client::FarmClient& farm, int workers) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < deadline) {
    Result<std::vector<client::FarmWorkerStatus>> joined = farm.workers();
    if (joined.ok() && std::count_if(joined.value().begin(), joined.value().end(),
                                     [](const client::FarmWorkerStatus& w) { return w.alive; }) >= workers)
      return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// The job's end: its outputs on stdout and a summary line, or its failure (after `explain`).
int reportDone(const client::FarmJobStatus& s, double seconds, int workers, const std::function<void()>& explain) {
  if (s.state != client::JobState::kDone) {
    explain();
    return reportError("job " + s.jobId + " " + client::jobStateName(s.state) +
                       (s.error.empty() ? std::string() : ": " + s.error));
  }
  for (const std::string& out : s.outputs) std::printf("%s\n", out.c_str());
  std::fflush(stdout);
  std::fprintf(stderr, "slabfarm: %zu frame%s in %.1f s (%d local workers)\n", s.outputs.size(),
               s.outputs.size() == 1 ? "" : "s", seconds, workers);
  return 0;
}

}  // namespace

int renderWithLocalFarm(const RenderJob& job, const fs::path& scene, const std::string& outputPattern, int workers) {
  // SIGINT/SIGTERM cancel the job; a second one ends the process (the workers follow).
  const StopSignal interrupts;
  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  Result<std::string> self = selfExecutable();
  if (!self.ok()) return reportError(self.status());
  Result<TempFolder> made = TempFolder::create();
  if (!made.ok()) return reportError(made.status());
  // Destroyed in reverse order: the client, the workers (stopped), the master (stopped), then
  // the folder they all used.
  const TempFolder temp = std::move(made).value();
  LogQueue masterLog;

  // Throwaway keys (local_farm_keys.h): other users of the machine reach the port, not a session.
  Result<LocalFarmKeys> keys = LocalFarmKeys::make(temp.path());
  if (!keys.ok()) return reportError(keys.status());
  master::MasterOptions mo;
  mo.bind = "tcp://127.0.0.1:0";
  mo.keyFile = keys.value().masterKey;
  mo.authorizedFile = keys.value().authorized;
  mo.spool = temp.path() / "spool";
  mo.shaderPath = job.settings.shaderPath;
  // The master's one output root is the user's output folder (checked to exist before), so the
  // frames land where `-o` says, confined like any farm's (docs/output-roots.md).
  const std::string pattern = fs::absolute(fs::path(outputPattern)).lexically_normal().string();
  mo.outputRoots = {fs::path(pattern).parent_path()};
  mo.log = [&masterLog](const std::string& line) { masterLog.push(line); };
  Result<std::unique_ptr<master::MasterServer>> bound = master::MasterServer::bind(mo);
  if (!bound.ok()) return reportError(bound.status());
  const std::string endpoint = bound.value()->endpoint();
  MasterThread master(std::move(bound).value());

  WorkerProcesses children;
  if (Status st = spawnWorkers(job, self.value(), endpoint, temp.path(), keys.value(), workers, children); !st.isOk())
    return reportError(st);

  Result<client::FarmClient> connected = client::FarmClient::connect(
      endpoint, client::kDefaultTimeout, client::ClientKeyFiles{keys.value().clientKey, keys.value().masterPublic});
  if (!connected.ok()) return reportError(connected.status());
  client::FarmClient& farm = connected.value();
  waitForWorkers(farm, workers);
  Result<client::Submitted> submitted = farm.submit(job, scene, pattern, 0);
  for (const std::string& line : masterLog.take())
    if (!terminal) std::fprintf(stderr, "slabfarm: master: %s\n", line.c_str());
  if (!submitted.ok()) return reportError(submitted.status());
  for (const std::string& w : submitted.value().warnings) std::fprintf(stderr, "slabfarm: warning: %s\n", w.c_str());
  const std::string jobId = submitted.value().jobId;

  client::ProgressDisplay display(terminal, stderr);
  std::string stopped;  // why the wait was interrupted
  auto drain = [&] {
    for (const std::string& line : masterLog.take())
      if (!terminal) display.message("master: " + line);
    for (const WorkerProcesses::Child& c : children.reap()) {
      display.message("warning: worker " + std::to_string(c.pid) + " " + c.how + ": " + lastLine(c.log));
    }
  };
  auto interrupted = [&] {
    drain();
    if (interrupts.requested()) stopped = "cancelled";
    else if (master.ended()) stopped = "the master stopped: " + master.result().message();
    else if (children.running() == 0) stopped = "every worker process ended (see the warnings above)";
    return !stopped.empty();
  };
  Result<client::FarmJobStatus> final = farm.wait(
      jobId, [&](const client::FarmProgress& p) { display.update(p); }, interrupted,
      client::WaitOptions{200ms, 600s});
  display.finish();
  // On a terminal the master's lines were left out for the progress line: a failure shows the
  // last of them.
  auto explain = [&] {
    if (!terminal) return;
    for (const std::string& line : masterLog.recent()) std::fprintf(stderr, "slabfarm: master: %s\n", line.c_str());
  };
  if (!final.ok() && !stopped.empty()) {
    if (!master.ended()) (void)farm.cancel(jobId);  // the workers stop what they render
    if (stopped != "cancelled") explain();
    return reportError(stopped);
  }
  drain();
  if (!final.ok()) {
    explain();
    return reportError(final.status());
  }
  return reportDone(final.value(), display.elapsedSeconds(), workers, explain);
}

}  // namespace slabfarm::cli
