// The slab process (slab_process.h).
#include "slab_process.h"

#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "slab_assignment.h"
#include "slab_channel.h"
#include "slab_crash_record.h"
#include "slab_render_task.h"
#include "slab_runner.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/running_shader.h"
#include "slabfarm/slab_result_wire.h"

namespace slabfarm::worker {
namespace {

SlabCrashRecord* gCrashRecord = nullptr;
constexpr int kCrashSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGSYS, SIGXCPU, SIGXFSZ};

// Async-signal-safe: copies the thread's running shader into the shared page, then lets the
// signal kill the process (SA_RESETHAND restored the default action; a fault returns to the
// faulting instruction and faults again, the others are raised again).
void onCrash(int sig) {
  if (gCrashRecord != nullptr) {
    const char* name = runningShaderName();
    size_t i = 0;
    if (name != nullptr)
      for (; name[i] != '\0' && i + 1 < sizeof gCrashRecord->shader; ++i) gCrashRecord->shader[i] = name[i];
    gCrashRecord->shader[i] = '\0';
    gCrashRecord->signal = sig;
  }
  if (sig != SIGSEGV && sig != SIGBUS && sig != SIGFPE && sig != SIGILL) raise(sig);
}

void installCrashHandler() {
  void* page = ::mmap(nullptr, kSlabCrashRecordBytes, PROT_READ | PROT_WRITE, MAP_SHARED, kSlabCrashRecordFd, 0);
  if (page != MAP_FAILED) gCrashRecord = static_cast<SlabCrashRecord*>(page);
  // The main thread's handler runs on its own stack, so a shader's stack overflow there still
  // names it; the render threads' crashes run on theirs.
  static std::vector<char> altStack(size_t(64) << 10);
  stack_t ss{};
  ss.ss_sp = altStack.data();
  ss.ss_size = altStack.size();
  (void)::sigaltstack(&ss, nullptr);
  struct sigaction sa {};
  sa.sa_handler = onCrash;
  sa.sa_flags = SA_RESETHAND | SA_ONSTACK;
  sigemptyset(&sa.sa_mask);
  for (int sig : kCrashSignals) (void)::sigaction(sig, &sa, nullptr);
}

// The soft CPU limit = what this process used so far + the slab's budget (0: none).
void setCpuBudget(unsigned long budgetSeconds) {
  rlimit lim{};
  if (::getrlimit(RLIMIT_CPU, &lim) != 0) return;
  rusage use{};
  (void)::getrusage(RUSAGE_SELF, &use);
  const rlim_t used = rlim_t(use.ru_utime.tv_sec + use.ru_stime.tv_sec + 1);
  rlim_t soft = budgetSeconds == 0 ? RLIM_INFINITY : used + rlim_t(budgetSeconds);
  if (lim.rlim_max != RLIM_INFINITY && (soft == RLIM_INFINITY || soft > lim.rlim_max)) soft = lim.rlim_max;
  lim.rlim_cur = soft;
  (void)::setrlimit(RLIMIT_CPU, &lim);
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

std::string joinLines(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& l : lines) text += (text.empty() ? "" : "\n") + l;
  return text;
}

// One slab request: [kind, assignment, scene, staging root, name, CPU budget].
Status serveSlab(int fd, SlabRunner& runner, std::vector<zmq::message_t>& request) {
  TaskOutcome outcome;
  v1::SlabAssignment assignment;
  const std::string name = frameText(request[4]);
  if (!assignment.ParseFromArray(request[1].data(), int(request[1].size()))) {
    outcome.log.push_back(name + ": slab process: an unreadable assignment");
  } else if (Result<AssignedSlab> assigned = readAssignment(assignment); !assigned.ok()) {
    outcome.message = encodeSlabFailure(assignment, assigned.status().message(), false);
    outcome.log.push_back(name + ": " + assigned.status().message());
  } else {
    SlabTask task = assigned.value().task;
    task.scenePath = frameText(request[2]);
    task.stagingRoot = frameText(request[3]);
    setCpuBudget(std::strtoul(frameText(request[5]).c_str(), nullptr, 10));
    outcome = renderTaskOutcome(runner, assignment, task, name, {});
  }
  std::vector<zmq::message_t> frames;
  if (outcome.message) frames = proto::encode(std::move(*outcome.message));
  return writeChannelMessage(fd, frames, {"outcome", joinLines(outcome.log), outcome.message ? "1" : "0"});
}

}  // namespace

int runSlabProcess() {
  // The daemon gone (even by SIGKILL, and with a shader hung on this process's main thread):
  // this process goes too. Not PR_SET_PDEATHSIG: it fires when the daemon's *thread* that
  // started this process ends, and the daemon's task threads come and go.
  const pid_t daemon = ::getppid();
  std::thread([daemon] {
    for (;;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
      if (::getppid() != daemon) ::_exit(1);
    }
  }).detach();
  const int fd = kSlabChannelFd;
  Result<std::vector<zmq::message_t>> config = readChannelMessage(fd);
  if (!config.ok() || config.value().size() != 4 || frameText(config.value()[0]) != "config") {
    std::fprintf(stderr, "slabfarm %s: no configuration from the worker daemon\n", kSlabProcessCommand);
    return 2;
  }
  const unsigned long long memoryBytes = std::strtoull(frameText(config.value()[1]).c_str(), nullptr, 10);
  if (memoryBytes > 0) {
    const rlimit lim{rlim_t(memoryBytes), rlim_t(memoryBytes)};
    if (::setrlimit(RLIMIT_AS, &lim) != 0) std::perror("slabfarm __slab-process: setrlimit(RLIMIT_AS)");
  }
  const rlimit noCore{0, 0};  // a crash is reported by name; no core files in the worker's folder
  (void)::setrlimit(RLIMIT_CORE, &noCore);
  installCrashHandler();
  SlabRunnerOptions options;
  options.threads = uint32_t(std::strtoul(frameText(config.value()[2]).c_str(), nullptr, 10));
  options.shaderDirectories = splitLines(frameText(config.value()[3]));
  Result<std::unique_ptr<SlabRunner>> runner = SlabRunner::create(options);
  if (!runner.ok()) {
    std::fprintf(stderr, "slabfarm %s: %s\n", kSlabProcessCommand, runner.status().message().c_str());
    return 3;
  }
  for (;;) {
    Result<std::vector<zmq::message_t>> request = readChannelMessage(fd);
    if (!request.ok()) return 0;  // the daemon closed the channel (or is gone)
    std::vector<zmq::message_t>& r = request.value();
    const std::string kind = r.empty() ? "" : frameText(r[0]);
    Status sent;
    if (kind == "slab" && r.size() == 6) {
      sent = serveSlab(fd, *runner.value(), r);
    } else if (kind == "finish" && r.size() == 2) {
      const Status s = runner.value()->finishJob(frameText(r[1]));
      sent = writeChannelMessage(fd, std::vector<std::string_view>{"finished", s.isOk() ? "" : s.message()});
    } else {
      std::fprintf(stderr, "slabfarm %s: an unknown request\n", kSlabProcessCommand);
      return 2;
    }
    if (!sent.isOk()) return 0;
  }
}

}  // namespace slabfarm::worker
