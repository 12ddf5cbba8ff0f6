// ResendSchedule without a socket or a clock: the resend times double from 0.1 s up to 2 s
// after the first send, an answer ends the silence (the next request starts from 0.1 s), and
// the schedule gives up after its total silence, counted from the first unanswered send.
#include "resend_schedule.h"

#include <gtest/gtest.h>

#include <vector>

namespace slabfarm::client {
namespace {

using namespace std::chrono_literals;
using time_point = ResendSchedule::time_point;

TEST(ResendSchedule, DelaysDoubleFromATenthOfASecondUpToTwoSeconds) {
  const time_point t0 = time_point{} + 1h;
  ResendSchedule s(BackoffPolicy{}, 10s);
  EXPECT_FALSE(s.waiting());
  EXPECT_FALSE(s.resendDue(t0));
  s.sent(t0);
  std::vector<std::chrono::milliseconds> at;
  while (!s.givenUp(s.nextResend())) {
    const time_point next = s.nextResend();
    EXPECT_FALSE(s.resendDue(next - 1ms));
    EXPECT_TRUE(s.resendDue(next));
    at.push_back(std::chrono::duration_cast<std::chrono::milliseconds>(next - t0));
    s.sent(next);
  }
  EXPECT_EQ(at, (std::vector<std::chrono::milliseconds>{100ms, 300ms, 700ms, 1500ms, 3100ms, 5100ms, 7100ms, 9100ms}));
  EXPECT_FALSE(s.givenUp(t0 + 10s - 1ms));
  EXPECT_TRUE(s.givenUp(t0 + 10s));
}

TEST(ResendSchedule, AnAnswerEndsTheSilenceAndTheNextRequestStartsAfresh) {
  const time_point t0 = time_point{} + 1h;
  ResendSchedule s(BackoffPolicy{}, 1s);
  s.sent(t0);
  s.sent(t0 + 100ms);
  s.sent(t0 + 300ms);
  s.answered();
  EXPECT_FALSE(s.waiting());
  EXPECT_FALSE(s.givenUp(t0 + 1h));  // nothing unanswered: never given up
  EXPECT_FALSE(s.resendDue(t0 + 1h));
  s.sent(t0 + 5s);
  EXPECT_EQ(s.nextResend(), t0 + 5s + 100ms);
  EXPECT_EQ(s.giveUpAt(), t0 + 6s);
}

TEST(ResendSchedule, ThePolicyIsAPolicy) {
  const time_point t0 = time_point{} + 1h;
  ResendSchedule s(BackoffPolicy{10ms, 25ms}, 100ms);
  s.sent(t0);
  EXPECT_EQ(s.nextResend(), t0 + 10ms);
  s.sent(t0 + 10ms);
  EXPECT_EQ(s.nextResend(), t0 + 30ms);
  s.sent(t0 + 30ms);
  EXPECT_EQ(s.nextResend(), t0 + 55ms);  // capped at 25 ms
}

}  // namespace
}  // namespace slabfarm::client
