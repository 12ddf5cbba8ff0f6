// The slab process: `slabfarm __slab-process`, the child the worker daemon starts (posix_spawn
// of its own binary, slab_sandbox.h) to render slabs out of the daemon's address space, so that
// a layer shader that crashes or hangs takes only this process down (docs/sandbox.md).
//
// It reads its configuration (shader folders, threads, the memory limit) as the channel's first
// message, sets RLIMIT_AS, installs the crash handler (which names the running shader in the
// shared SlabCrashRecord and dies of the same signal), makes a SlabRunner — which keeps the
// jobs' FrameRenderers, so the scene stays loaded between slabs — and then serves requests until
// the channel closes:
//   ["slab", SlabAssignment bytes, scene path, staging root, log name, CPU budget s]
//     -> ["outcome", log lines, "1" + the result's wire frames | "0" (cancelled: none)]
//   ["finish", job id] -> ["finished", error text or empty]
// Before each slab the soft RLIMIT_CPU becomes the CPU used so far + the budget: a backstop for
// a hang the daemon's timer would catch anyway (RLIMIT_CPU is cumulative per process).
//
// Ownership: the process owns its runner; the descriptors are the fixed ones below.
// Thread contract: one request at a time, on the main thread; the runner's render threads are
// its own.
#pragma once

namespace slabfarm::worker {

// The hidden subcommand (argv[1]) and the descriptors the daemon hands the child.
inline constexpr const char* kSlabProcessCommand = "__slab-process";
inline constexpr int kSlabChannelFd = 3;
inline constexpr int kSlabCrashRecordFd = 4;

// The process's main: returns its exit code (0 when the daemon closed the channel).
int runSlabProcess();

}  // namespace slabfarm::worker
