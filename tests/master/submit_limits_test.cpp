// The master's limits (submit_limits.h, master_limits.h; docs/limits.md): a submit's sizes at
// each limit's boundary, the socket's message bound, and through a live master: a check_only
// submit answered without a job, an absurd submit refused, and a raw ZeroMQ peer sending a
// frame over --max-message-bytes cut off while the master keeps serving.
#include "submit_limits.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "running_master.h"
#include "slabfarm/job_settings_wire.h"

namespace slabfarm::master {
namespace {

using proto::WireMessage;

MasterLimits roomy() {
  MasterLimits l = defaultMasterLimits(uint64_t(16) << 30);
  return l;
}

v1::JobSubmit submitOf(const RenderSettings& settings) {
  v1::JobSubmit s;
  setJobSubmitSettings(s, settings);
  return s;
}

RenderSettings absurd() {
  RenderSettings s;
  s.width = s.height = 300000;
  s.subpixels = 8;  // 64 sub-pixels a pixel
  s.layers = allStandardLayers();
  return s;
}

TEST(SubmitLimits, DefaultsDeriveFromTheMemoryWithinTheirBounds) {
  const MasterLimits small = defaultMasterLimits(uint64_t(512) << 20);
  EXPECT_EQ(small.maxMessageBytes, uint64_t(128) << 20);
  EXPECT_EQ(small.maxBundleBytes, uint64_t(256) << 20);
  const MasterLimits mid = defaultMasterLimits(uint64_t(8) << 30);
  EXPECT_EQ(mid.maxMessageBytes, uint64_t(512) << 20);
  EXPECT_EQ(mid.maxBundleBytes, uint64_t(2) << 30);
  EXPECT_EQ(mid.job.maxFrameBytes, uint64_t(4) << 30);
  const MasterLimits big = defaultMasterLimits(uint64_t(256) << 30);
  EXPECT_EQ(big.maxMessageBytes, uint64_t(1) << 30);
  EXPECT_EQ(big.maxBundleBytes, uint64_t(4) << 30);
}

TEST(SubmitLimits, TheMessageLimitBecomesTheCodecsAndTheSocketsBound) {
  MasterLimits l = roomy();
  l.maxMessageBytes = uint64_t(8) << 20;
  proto::WireLimits w = wireLimitsOf(l);
  EXPECT_EQ(w.maxTotalBytes, size_t(8) << 20);
  EXPECT_EQ(w.maxFrameBytes, size_t(8) << 20);
  l.maxMessageBytes = uint64_t(1) << 30;
  w = wireLimitsOf(l);
  EXPECT_EQ(w.maxTotalBytes, size_t(1) << 30);
  EXPECT_EQ(w.maxFrameBytes, size_t(512) << 20);
}

TEST(SubmitLimits, TheBundleAndManifestSizesAtTheirBoundary) {
  MasterLimits l = roomy();
  l.maxBundleBytes = 1000;
  v1::JobSubmit s = submitOf(RenderSettings{});
  s.mutable_bundle()->set_size(1000);
  s.mutable_bundle()->set_manifest_size(1000);
  EXPECT_TRUE(checkSubmitLimits(s, l).isOk());
  s.mutable_bundle()->set_size(1001);
  Status st = checkSubmitLimits(s, l);
  ASSERT_FALSE(st.isOk());
  EXPECT_EQ(st.message(), "submit: a scene bundle of 1001 bytes exceeds max-bundle-bytes (1000 bytes)");
  s.mutable_bundle()->set_size(10);
  s.mutable_bundle()->set_manifest_size(1001);
  st = checkSubmitLimits(s, l);
  ASSERT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("bundle manifest of 1001 bytes"), std::string::npos) << st.message();
}

TEST(SubmitLimits, AJobsSlabHeightMustGiveResultsWithinTheMessageLimit) {
  RenderSettings r;
  r.width = 1000;
  r.height = 1000;
  r.slabRows = 100;
  RenderSettings slab = r;
  slab.height = 100;
  MasterLimits l = roomy();
  l.maxMessageBytes = frameBytes(slab);
  EXPECT_TRUE(checkSubmitLimits(submitOf(r), l).isOk());
  l.maxMessageBytes -= 1;
  const Status st = checkSubmitLimits(submitOf(r), l);
  ASSERT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("slab_rows 100"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("max-message-bytes"), std::string::npos) << st.message();
  r.slabRows = 0;  // the master cuts, within its own result cap
  EXPECT_TRUE(checkSubmitLimits(submitOf(r), l).isOk());
}

TEST(SubmitLimits, TheJobLimitsAndTheSettingsAreChecked) {
  const Status st = checkSubmitLimits(submitOf(absurd()), roomy());
  ASSERT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("size 300000x300000"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("max-frame-bytes"), std::string::npos) << st.message();
  RenderSettings bad;
  bad.subpixels = 9;  // the wire carries text: the same validation as a job file's
  v1::JobSubmit s = submitOf(RenderSettings{});
  for (v1::KeyValue& kv : *s.mutable_settings()->mutable_settings())
    if (kv.key() == "subpixels") kv.set_value("9");
  EXPECT_FALSE(checkSubmitLimits(s, roomy()).isOk());
}

TEST(SubmitLimits, ALiveMasterAnswersAChecksAndRefusesAnAbsurdSubmit) {
  RunningMaster master(scratch("limits_check"));
  Peer client(master.endpoint(), "client");
  WireMessage check;
  check.envelope.set_request_id(7);
  setJobSubmitSettings(*check.envelope.mutable_submit(), absurd());
  check.envelope.mutable_submit()->set_check_only(true);
  const auto sent = std::chrono::steady_clock::now();
  client.send(std::move(check));
  std::optional<WireMessage> refused = client.next(v1::Envelope::kError);
  const auto answered = std::chrono::steady_clock::now();
  ASSERT_TRUE(refused);
  // Milliseconds: the check reads only the message (generous for a loaded machine).
  EXPECT_LT(answered - sent, std::chrono::milliseconds(500));
  std::printf("check_only refusal answered in %.2f ms\n",
              std::chrono::duration<double, std::milli>(answered - sent).count());
  EXPECT_EQ(refused->envelope.request_id(), 7u);
  EXPECT_EQ(refused->envelope.error().code(), v1::ErrorReply::LIMIT_EXCEEDED);
  EXPECT_NE(refused->envelope.error().message().find("max-frame-bytes"), std::string::npos);

  WireMessage fine;
  fine.envelope.set_request_id(8);
  setJobSubmitSettings(*fine.envelope.mutable_submit(), RenderSettings{});
  fine.envelope.mutable_submit()->set_check_only(true);
  client.send(std::move(fine));
  std::optional<WireMessage> passed = client.next(v1::Envelope::kSubmitted);
  ASSERT_TRUE(passed);
  EXPECT_EQ(passed->envelope.request_id(), 8u);
  EXPECT_EQ(passed->envelope.submitted().job_id(), "");  // checked, no job made

  WireMessage real;  // the master trusts no client: the real submit is checked first too
  setJobSubmitSettings(*real.envelope.mutable_submit(), absurd());
  client.send(std::move(real));
  std::optional<WireMessage> again = client.next(v1::Envelope::kError);
  ASSERT_TRUE(again);
  EXPECT_NE(again->envelope.error().message().find("size 300000x300000"), std::string::npos);

  WireMessage all;
  all.envelope.mutable_status_request();
  client.send(std::move(all));
  std::optional<WireMessage> list = client.next(v1::Envelope::kStatus);
  ASSERT_TRUE(list);
  EXPECT_EQ(list->envelope.status().jobs_size(), 0);
}

// What the master logged as dropped after a raw peer sent it a header and a payload frame of
// `frameBytes` (no codec on the peer's side), with the master's message limit `limit`; and
// whether it still answered a client afterwards.
struct RawSendOutcome {
  int dropped = 0;
  bool answered = false;
};

RawSendOutcome sendRawFrame(const std::string& name, uint64_t limit, size_t frameBytes) {
  auto lines = std::make_shared<std::pair<std::mutex, std::vector<std::string>>>();
  RunningMaster master(scratch(name), [&](MasterOptions& o) {
    o.limits.maxMessageBytes = limit;
    o.log = [lines](const std::string& line) {
      std::lock_guard lock(lines->first);
      lines->second.push_back(line);
    };
  });
  zmq::context_t context{1};
  zmq::socket_t raw{context, zmq::socket_type::dealer};
  raw.set(zmq::sockopt::linger, 0);
  raw.connect(master.endpoint());
  v1::Envelope header;
  header.set_protocol_version(proto::kProtocolVersion);
  header.mutable_status_request();
  const std::string headerBytes = header.SerializeAsString();
  const std::string big(frameBytes, 'x');
  EXPECT_TRUE(raw.send(zmq::buffer(headerBytes), zmq::send_flags::sndmore));
  EXPECT_TRUE(raw.send(zmq::buffer(big), zmq::send_flags::none));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // on loopback: long since arrived
  Peer client(master.endpoint(), "client");
  WireMessage ask;
  ask.envelope.mutable_list_workers();
  client.send(std::move(ask));
  RawSendOutcome out;
  out.answered = client.next(v1::Envelope::kWorkers).has_value() && master.status().isOk();
  std::lock_guard lock(lines->first);
  for (const std::string& line : lines->second)
    if (line.find("dropped a message") != std::string::npos) ++out.dropped;
  return out;
}

TEST(SubmitLimits, AFrameOverTheMessageLimitIsCutOffByZeroMqAndTheMasterServesOn) {
  // Over --max-message-bytes: libzmq reads the frame's length and closes the connection
  // before buffering it, so the loop never sees the message.
  const RawSendOutcome cut = sendRawFrame("limits_message_cut", uint64_t(4) << 20, size_t(5) << 20);
  EXPECT_EQ(cut.dropped, 0);
  EXPECT_TRUE(cut.answered);
  // The control: under the limit the same bytes reach the codec, which drops them (a payload
  // frame the header does not describe).
  const RawSendOutcome decoded = sendRawFrame("limits_message_decoded", uint64_t(64) << 20, size_t(5) << 20);
  EXPECT_EQ(decoded.dropped, 1);
  EXPECT_TRUE(decoded.answered);
}

}  // namespace
}  // namespace slabfarm::master
