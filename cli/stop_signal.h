// StopSignal: SIGINT and SIGTERM as one flag the commands poll — the daemons' `stop`
// (`slabfarm master`, `worker`), the in-process render's and `render -j`'s cancel, and
// `submit --wait`'s "stop waiting". For the scope of one: the constructor clears the flag and
// installs the handler, SA_RESETHAND, so a second signal gets the default action and ends the
// process at once (docs/commands.md, "Ctrl-C"); the destructor puts the previous handlers back.
//
// Ownership: the flag is the process's (a static lock-free atomic: all a handler may touch).
// Thread contract: construct and destroy on the main thread, one StopSignal at a time;
// requested() and flag() from any thread.
#pragma once

#include <atomic>
#include <csignal>

namespace slabfarm::cli {

class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  // Whether SIGINT or SIGTERM arrived since construction.
  bool requested() const { return flag().load(); }
  // What MasterServer::run and runWorkerDaemon poll as their `stop`.
  const std::atomic<bool>& flag() const;

 private:
  struct sigaction oldInt_ {}, oldTerm_ {};
};

}  // namespace slabfarm::cli
