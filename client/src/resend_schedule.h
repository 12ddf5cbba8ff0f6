// ResendSchedule: when a client sends a request again that got no answer yet, and when it stops
// trying (docs/client-reconnect.md). A master killed and started again loses the requests it
// had not answered, and a watch with it; the client sends the request again 0.1 s after the
// first send, then after delays doubling up to 2 s (0.1, 0.3, 0.7, 1.5, 3.1, 5.1 s, ... after the
// first send), and gives up when nothing answered for `giveUpAfter` since the first unanswered
// send. Any answer ends the silence: the next request starts from the first delay again.
//
// Pure: it is told the times (the caller reads its clock), so a test drives it without a
// socket or a clock. Plain copyable value; one thread at a time.
#pragma once

#include <chrono>

namespace slabfarm::client {

struct BackoffPolicy {
  std::chrono::milliseconds first{100};  // the first resend, this long after the first send
  std::chrono::milliseconds max{2000};   // the delays double up to this
};

class ResendSchedule {
 public:
  using time_point = std::chrono::steady_clock::time_point;

  ResendSchedule(BackoffPolicy policy, std::chrono::milliseconds giveUpAfter)
      : policy_(policy), giveUpAfter_(giveUpAfter) {}

  // The request was sent (the first time, or again) at `now`.
  void sent(time_point now);
  // An answer came: the silence is over.
  void answered();

  bool waiting() const { return waiting_; }           // sent and not answered
  time_point nextResend() const { return nextResend_; }  // REQUIRES: waiting()
  time_point giveUpAt() const { return waitingSince_ + giveUpAfter_; }  // REQUIRES: waiting()
  bool resendDue(time_point now) const { return waiting_ && now >= nextResend_; }
  bool givenUp(time_point now) const { return waiting_ && now >= giveUpAt(); }

 private:
  BackoffPolicy policy_;
  std::chrono::milliseconds giveUpAfter_;
  bool waiting_ = false;
  std::chrono::milliseconds delay_{0};
  time_point waitingSince_{}, nextResend_{};
};

}  // namespace slabfarm::client
