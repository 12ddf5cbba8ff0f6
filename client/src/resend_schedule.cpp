// ResendSchedule (see resend_schedule.h).
#include "resend_schedule.h"

#include <algorithm>

namespace slabfarm::client {

void ResendSchedule::sent(time_point now) {
  if (!waiting_) {
    waiting_ = true;
    waitingSince_ = now;
    delay_ = policy_.first;
  } else {
    delay_ = std::min(delay_ * 2, policy_.max);
  }
  nextResend_ = now + delay_;
}

void ResendSchedule::answered() { waiting_ = false; }

}  // namespace slabfarm::client
