// SlabSandbox: the worker daemon's side of the slab process (slab_process.h, docs/sandbox.md).
// It starts the process (posix_spawn of this binary with the hidden subcommand: fork+exec, never
// a fork of a process whose TBB, Embree and ZeroMQ threads run), hands it its configuration,
// sends it each slab over a socketpair and reads the result's frames straight into the
// messages the daemon sends on. The process keeps the jobs' renderers (the scene stays loaded
// between slabs); it is started again, lazily, after it died or was killed.
//
// What the daemon gets (TaskOutcome, as renderTaskOutcome gives in process):
//   - the result or the runner's failure, as the process encoded it;
//   - a crash: a failure `job j1, frame 0, rows 0..8: shader "crash" crashed: SIGSEGV (...)`,
//     the shader read from the shared SlabCrashRecord after waitpid (the process's own
//     death otherwise: "the slab process crashed: SIGBUS", "exited with code 3");
//   - a slab past its job's slab_timeout: the process SIGKILLed, `... slab exceeded
//     slab_timeout 2s`;
//   - a cancel: the process SIGKILLed at once (no result, as in process).
//
// Ownership: the sandbox owns the process, the channel and the shared page; the destructor
// kills and reaps the process. Thread contract: one render/finishJob at a time (the daemon's
// task thread); `cancelled` is set from any thread.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "slab_crash_record.h"
#include "slab_runner.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"
#include "task_thread.h"

namespace slabfarm::worker {

struct SlabSandboxOptions {
  std::filesystem::path executable;  // the binary to start; empty: this process's own (/proc/self/exe)
  std::vector<std::string> shaderDirectories;  // as SlabRunnerOptions
  uint32_t threads = 0;
  uint64_t memoryBytes = 0;  // the process's RLIMIT_AS; 0: none
};

class SlabSandbox {
 public:
  // Starts the process. Errors: the executable cannot be found or started, the shared page
  // cannot be made. After a death it is started again with the next slab.
  static Result<std::unique_ptr<SlabSandbox>> create(SlabSandboxOptions options);
  ~SlabSandbox();
  SlabSandbox(const SlabSandbox&) = delete;
  SlabSandbox& operator=(const SlabSandbox&) = delete;

  // Renders `task` (scenePath and stagingRoot filled) in the process; see the file comment.
  TaskOutcome render(const v1::SlabAssignment& assignment, const SlabTask& task, const std::string& name,
                     const std::atomic<bool>& cancelled);
  // The job's renderer dropped in the process (its shaders' Cleanup). No error when no process runs.
  Status finishJob(const std::string& jobId);

  pid_t pid() const { return pid_; }  // the running process, -1 when none (tests)
  uint64_t memoryBytes() const { return options_.memoryBytes; }

 private:
  explicit SlabSandbox(SlabSandboxOptions options, int crashFd, SlabCrashRecord* record);
  Status start();
  // Kills (SIGKILL) and reaps the process; its wait status.
  int stop();
  // Why the process ended (after the channel broke): reaped, with the crash record's shader.
  std::string deathReason();

  SlabSandboxOptions options_;
  int crashFd_ = -1;
  SlabCrashRecord* record_ = nullptr;
  pid_t pid_ = -1;
  int channel_ = -1;
};

}  // namespace slabfarm::worker
