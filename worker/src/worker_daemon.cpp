// runWorkerDaemon (worker_daemon.h): the options checked, the bundle cache and the slab runner
// made, then the socket loop (worker_loop.h) until `stop`.
#include "worker_daemon.h"

#include "worker_loop.h"
#include "worker_options.h"

namespace slabfarm::worker {
namespace {

// The slab process's settings from the daemon's options; null when the sandbox is off.
Result<std::unique_ptr<SlabSandbox>> makeSlabSandbox(const WorkerDaemonOptions& o) {
  if (!o.sandbox) return std::unique_ptr<SlabSandbox>();
  SlabSandboxOptions so;
  so.executable = o.slabProcessExecutable;
  so.shaderDirectories = o.shaderPath;
  so.threads = o.threads;
  so.memoryBytes = o.slabMemoryBytes;
  return SlabSandbox::create(so);
}

}  // namespace

Status runWorkerDaemon(const WorkerDaemonOptions& options, const std::atomic<bool>& stop) {
  WorkerDaemonOptions o = options;
  if (Status s = resolveWorkerOptions(o); !s.isOk()) return s;
  Result<CurveClientKeys> curve = readCurveClientKeys(o.keyFile, o.masterKeyFile);
  if (!curve.ok()) return curve.status().withContext("worker");
  o.curve = std::move(curve).value();
  Result<std::unique_ptr<BundleCache>> cache = BundleCache::open(o.cacheDir);
  if (!cache.ok()) return cache.status().withContext("worker: bundle cache");
  Result<std::unique_ptr<BlobCache>> blobs = BlobCache::open(o.cacheDir, o.cacheBytes);
  if (!blobs.ok()) return blobs.status().withContext("worker: blob cache");
  SlabRunnerOptions runnerOptions;
  runnerOptions.shaderDirectories = o.shaderPath;
  runnerOptions.threads = o.threads;
  Result<std::unique_ptr<SlabRunner>> runner = SlabRunner::create(runnerOptions);
  if (!runner.ok()) return runner.status().withContext("worker: shaders");
  Result<std::unique_ptr<SlabSandbox>> sandbox = makeSlabSandbox(o);
  if (!sandbox.ok()) return sandbox.status().withContext("worker");
  WorkerLoop loop(std::move(o), std::move(cache).value(), std::move(blobs).value(), std::move(runner).value(),
                  std::move(sandbox).value(), stop);
  return loop.run();
}

}  // namespace slabfarm::worker
