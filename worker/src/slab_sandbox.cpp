// The daemon's side of the slab process (slab_sandbox.h).
#include "slab_sandbox.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "slab_channel.h"
#include "slab_process.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/slab_result_wire.h"
#include "slabfarm/text.h"

extern char** environ;

namespace slabfarm::worker {
namespace {

using Clock = std::chrono::steady_clock;
constexpr std::chrono::milliseconds kPollSlice{20};
constexpr std::chrono::seconds kFinishJobLimit{60};  // a shader's Cleanup

std::string errnoText(const std::string& what) { return what + ": " + std::strerror(errno); }

std::string signalName(int sig) {
  const char* abbrev = ::sigabbrev_np(sig);
  return abbrev != nullptr ? std::string("SIG") + abbrev : "signal " + std::to_string(sig);
}

std::string slabPlace(const SlabTask& t) {
  return "job " + t.jobId + ", frame " + std::to_string(t.frame) + ", rows " + std::to_string(t.y0) + ".." +
         std::to_string(t.y1);
}

TaskOutcome failed(const v1::SlabAssignment& assignment, const std::string& name, const std::string& text) {
  TaskOutcome out;
  out.slab = true;
  out.message = encodeSlabFailure(assignment, text, false);
  out.log.push_back(name + ": " + text);
  return out;
}

}  // namespace

SlabSandbox::SlabSandbox(SlabSandboxOptions options, int crashFd, SlabCrashRecord* record)
    : options_(std::move(options)), crashFd_(crashFd), record_(record) {}

SlabSandbox::~SlabSandbox() {
  if (pid_ > 0) (void)stop();
  if (record_ != nullptr) ::munmap(record_, kSlabCrashRecordBytes);
  if (crashFd_ >= 0) ::close(crashFd_);
}

Result<std::unique_ptr<SlabSandbox>> SlabSandbox::create(SlabSandboxOptions options) {
  if (options.executable.empty()) {
    std::error_code ec;
    options.executable = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec) return Status::ioError("slab process: cannot find this program (/proc/self/exe): " + ec.message());
  }
  const int fd = ::memfd_create("slabfarm-crash-record", MFD_CLOEXEC);
  if (fd < 0) return Status::ioError(errnoText("slab process: memfd_create"));
  void* page = MAP_FAILED;
  if (::ftruncate(fd, kSlabCrashRecordBytes) == 0)
    page = ::mmap(nullptr, kSlabCrashRecordBytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  if (page == MAP_FAILED) {
    const Status s = Status::ioError(errnoText("slab process: the crash record"));
    ::close(fd);
    return s;
  }
  std::unique_ptr<SlabSandbox> sandbox(new SlabSandbox(std::move(options), fd, static_cast<SlabCrashRecord*>(page)));
  // Started now, not at the first slab: the process's start-up (the binary's libraries, about
  // 0.4 s of CPU) overlaps the daemon's connection and the master's planning instead of
  // delaying the first slab.
  if (Status s = sandbox->start(); !s.isOk()) {
    (void)sandbox->stop();
    return s.withContext("slab process");
  }
  return sandbox;
}

Status SlabSandbox::start() {
  int pair[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, pair) != 0) return Status::ioError(errnoText("socketpair"));
  // Above the fixed numbers first, so that each dup2 onto 3 and 4 is a real copy (which drops
  // close-on-exec) and neither overwrites the other's source.
  const int childEnd = ::fcntl(pair[1], F_DUPFD_CLOEXEC, 10);
  const int crashEnd = ::fcntl(crashFd_, F_DUPFD_CLOEXEC, 10);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&files, childEnd, kSlabChannelFd);
  posix_spawn_file_actions_adddup2(&files, crashEnd, kSlabCrashRecordFd);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Its own process group (a terminal's Ctrl-C is the daemon's to handle), default signal
  // actions and an empty mask whatever the daemon has.
  sigset_t none, defaults;
  sigemptyset(&none);
  sigemptyset(&defaults);
  for (int sig : {SIGINT, SIGTERM, SIGPIPE, SIGHUP}) sigaddset(&defaults, sig);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setpgroup(&attr, 0);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  const std::string exe = options_.executable.string();
  std::string command = kSlabProcessCommand;
  char* argv[] = {const_cast<char*>(exe.c_str()), command.data(), nullptr};
  pid_t pid = -1;
  const int rc = (childEnd < 0 || crashEnd < 0) ? EMFILE : ::posix_spawn(&pid, exe.c_str(), &files, &attr, argv, environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attr);
  for (int fd : {childEnd, crashEnd, pair[1]})
    if (fd >= 0) ::close(fd);
  if (rc != 0) {
    ::close(pair[0]);
    return Status::ioError("cannot start the slab process (" + exe + "): " + std::strerror(rc));
  }
  pid_ = pid;
  channel_ = pair[0];
  std::string dirs;
  for (const std::string& d : options_.shaderDirectories) dirs += (dirs.empty() ? "" : "\n") + d;
  const std::string memory = std::to_string(options_.memoryBytes), threads = std::to_string(options_.threads);
  return writeChannelMessage(channel_, std::vector<std::string_view>{"config", memory, threads, dirs});
}

int SlabSandbox::stop() {
  int status = 0;
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  if (channel_ >= 0) ::close(channel_);
  pid_ = -1;
  channel_ = -1;
  return status;
}

std::string SlabSandbox::deathReason() {
  // The channel broke: the process is dead or dying. Give it a moment to finish dying of its
  // own signal before a SIGKILL would hide it.
  int status = 0;
  pid_t got = 0;
  for (int i = 0; i < 200 && (got = ::waitpid(pid_, &status, WNOHANG)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (got == pid_) {
    pid_ = -1;
  } else {
    status = stop();
  }
  (void)stop();
  std::string limits = options_.memoryBytes > 0
                           ? " (the slab process may use " + std::to_string(options_.memoryBytes >> 20) + " MiB)"
                           : std::string();
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    const std::string shader(record_->shader, strnlen(record_->shader, sizeof record_->shader));
    if (!shader.empty()) return "shader \"" + shader + "\" crashed: " + signalName(sig) + limits;
    if (sig == SIGXCPU) return "the slab process used up its CPU-time limit (SIGXCPU)";
    return "the slab process crashed: " + signalName(sig) + limits;
  }
  if (WIFEXITED(status)) return "the slab process exited with code " + std::to_string(WEXITSTATUS(status));
  return "the slab process ended";
}

TaskOutcome SlabSandbox::render(const v1::SlabAssignment& assignment, const SlabTask& task, const std::string& name,
                                const std::atomic<bool>& cancelled) {
  const std::string place = slabPlace(task);
  if (pid_ < 0) {
    if (Status s = start(); !s.isOk()) {
      (void)stop();
      return failed(assignment, name, place + ": worker: " + s.message());
    }
  }
  std::memset(static_cast<void*>(record_), 0, sizeof *record_);
  const uint32_t timeout = task.settings.slabTimeout;
  const unsigned threads = options_.threads != 0 ? options_.threads : std::max(1u, std::thread::hardware_concurrency());
  // RLIMIT_CPU's backstop: the wall budget at every thread busy, and some slack.
  const std::string budget = timeout == 0 ? "0" : std::to_string(uint64_t(timeout) * threads + 10);
  std::string request;
  if (!assignment.SerializeToString(&request)) return failed(assignment, name, place + ": worker: cannot encode the slab");
  const std::string scene = task.scenePath.string(), staging = task.stagingRoot.string();
  if (!writeChannelMessage(channel_, std::vector<std::string_view>{"slab", request, scene, staging, name, budget}).isOk())
    return failed(assignment, name, place + ": " + deathReason());
  const Clock::time_point deadline =
      timeout == 0 ? Clock::time_point::max() : Clock::now() + std::chrono::seconds(timeout);
  // A slab process stopped or dead mid-slab leaves the slab's staging folder: removed here.
  auto abandon = [&] {
    (void)stop();
    (void)removeSlabStaging(task);
  };
  for (;;) {
    if (cancelled.load()) {
      abandon();  // the renderers go with it; the next slab starts a new process
      TaskOutcome out;
      out.slab = true;
      out.log.push_back(name + ": cancelled: the slab process was stopped");
      return out;
    }
    if (Clock::now() >= deadline) {
      abandon();
      return failed(assignment, name, place + ": slab exceeded slab_timeout " + std::to_string(timeout) + "s");
    }
    pollfd p{channel_, POLLIN, 0};
    const int n = ::poll(&p, 1, int(kPollSlice.count()));
    if (n < 0 && errno != EINTR) return failed(assignment, name, place + ": worker: " + errnoText("poll"));
    if (n <= 0) continue;
    Result<std::vector<zmq::message_t>> reply = readChannelMessage(channel_);
    if (!reply.ok()) {
      std::string why = place + ": " + deathReason();
      (void)removeSlabStaging(task);
      return failed(assignment, name, why);
    }
    std::vector<zmq::message_t>& frames = reply.value();
    if (frames.size() < 3 || frameText(frames[0]) != "outcome") {
      (void)stop();
      return failed(assignment, name, place + ": worker: the slab process answered nonsense");
    }
    TaskOutcome out;
    out.slab = true;
    const std::string log = frameText(frames[1]);
    for (size_t start = 0; start < log.size();) {
      const size_t end = std::min(log.find('\n', start), log.size());
      out.log.push_back(log.substr(start, end - start));
      start = end + 1;
    }
    if (frameText(frames[2]) == "1") {
      std::vector<zmq::message_t> wire(std::make_move_iterator(frames.begin() + 3), std::make_move_iterator(frames.end()));
      proto::WireResult<proto::WireMessage> message = proto::decode(std::move(wire));
      if (!message.ok()) return failed(assignment, name, place + ": worker: the slab process's result: " + message.error().message);
      out.message = std::move(message).value();
    }
    return out;
  }
}

Status SlabSandbox::finishJob(const std::string& jobId) {
  if (pid_ < 0) return Status::ok();
  if (!writeChannelMessage(channel_, std::vector<std::string_view>{"finish", jobId}).isOk())
    return Status::ioError("job " + jobId + ": " + deathReason());
  pollfd p{channel_, POLLIN, 0};
  int n = 0;
  while ((n = ::poll(&p, 1, int(std::chrono::milliseconds(kFinishJobLimit).count()))) < 0 && errno == EINTR) {
  }
  if (n == 0) {
    (void)stop();
    return Status::ioError("job " + jobId + ": the shaders' Cleanup took over " + std::to_string(kFinishJobLimit.count()) +
                           " s: the slab process was stopped");
  }
  Result<std::vector<zmq::message_t>> reply = readChannelMessage(channel_);
  if (!reply.ok()) return Status::ioError("job " + jobId + ": " + deathReason());
  if (reply.value().size() != 2 || frameText(reply.value()[0]) != "finished") {
    (void)stop();
    return Status::ioError("job " + jobId + ": the slab process answered nonsense");
  }
  const std::string error = frameText(reply.value()[1]);
  return error.empty() ? Status::ok() : Status::ioError(error);
}

}  // namespace slabfarm::worker
