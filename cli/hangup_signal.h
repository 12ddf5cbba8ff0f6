// HangupSignal: SIGHUP as a flag, for `slabfarm master --authorized FILE` to read its key list
// again (docs/keys.md): the handler only sets the flag; the master's ZAP thread clears it and
// re-reads the file. For the scope of one; the destructor puts the previous handler back.
// Ownership: the flag is the process's (a static lock-free atomic). Thread contract: construct
// and destroy on the main thread, one at a time; the flag from any thread.
#pragma once

#include <atomic>
#include <csignal>

namespace slabfarm::cli {

class HangupSignal {
 public:
  HangupSignal();
  ~HangupSignal();
  HangupSignal(const HangupSignal&) = delete;
  HangupSignal& operator=(const HangupSignal&) = delete;

  std::atomic<bool>* flag() const;  // what MasterOptions::reloadKeys points to

 private:
  struct sigaction old_ {};
};

}  // namespace slabfarm::cli
