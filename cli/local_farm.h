// `slabfarm render SCENE -o OUT -j N` (or --workers N, or a job file's workers = N): the same
// render through the farm on this machine (docs/commands.md, docs/farm.md "render -j N"). A
// MasterServer runs on tcp://127.0.0.1:<free port> in a thread of this process with a spool in
// a fresh temporary folder; N worker processes (`<this exe> worker --master ... --parent-pid`)
// are spawned with posix_spawn, each in its own process group (a terminal's Ctrl-C reaches
// this process only, which cancels the job and stops them in order) and with a parent-death
// signal (they end if this process is killed); the job is submitted with FarmClient and
// followed with ProgressDisplay. The PSDs are byte-identical to `--workers 0`'s.
//
// Errors: one line on stderr ("slabfarm: error: ..."); the workers are stopped and reaped and
// the temporary folder removed on every path out.
// Thread contract: call from the main thread; installs SIGINT/SIGTERM handlers for its run.
#pragma once

#include <filesystem>
#include <string>

#include "slabfarm/render_job.h"

namespace slabfarm::cli {

// Renders `job.settings` of the scene file `scene` to `outputPattern` with `workers` (>= 1)
// local worker processes. Returns the exit code: 0 every frame written, 1 the job failed, was
// cancelled (Ctrl-C) or the farm could not start.
int renderWithLocalFarm(const RenderJob& job, const std::filesystem::path& scene,
                        const std::string& outputPattern, int workers);

}  // namespace slabfarm::cli
