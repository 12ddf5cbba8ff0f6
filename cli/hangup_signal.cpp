// HangupSignal (hangup_signal.h).
#include "hangup_signal.h"

namespace slabfarm::cli {
namespace {

std::atomic<bool> gHangup{false};
static_assert(std::atomic<bool>::is_always_lock_free, "a signal handler may only touch a lock-free atomic");

void onHangup(int) { gHangup.store(true); }

}  // namespace

HangupSignal::HangupSignal() {
  gHangup.store(false);
  struct sigaction action {};
  action.sa_handler = &onHangup;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // every SIGHUP re-reads: not reset after the first
  sigaction(SIGHUP, &action, &old_);
}

HangupSignal::~HangupSignal() { sigaction(SIGHUP, &old_, nullptr); }

std::atomic<bool>* HangupSignal::flag() const { return &gHangup; }

}  // namespace slabfarm::cli
