// StopSignal (stop_signal.h).
#include "stop_signal.h"

#include <cassert>

namespace slabfarm::cli {
namespace {

std::atomic<bool> gStop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "a signal handler may only touch a lock-free atomic");
std::atomic<int> gInstalled{0};

void onStopSignal(int) { gStop.store(true); }

}  // namespace

StopSignal::StopSignal() {
  [[maybe_unused]] const int before = gInstalled.fetch_add(1);
  assert(before == 0 && "one StopSignal at a time");
  gStop.store(false);
  struct sigaction action {};
  action.sa_handler = &onStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // the second Ctrl-C gets the default: the process ends
  sigaction(SIGINT, &action, &oldInt_);
  sigaction(SIGTERM, &action, &oldTerm_);
}

StopSignal::~StopSignal() {
  sigaction(SIGINT, &oldInt_, nullptr);
  sigaction(SIGTERM, &oldTerm_, nullptr);
  gInstalled.fetch_sub(1);
}

const std::atomic<bool>& StopSignal::flag() const { return gStop; }

}  // namespace slabfarm::cli
