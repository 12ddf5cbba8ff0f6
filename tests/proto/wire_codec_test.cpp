// The wire codec without sockets: round trips of every body, encode's payload descriptions,
// and every reason decode() refuses a message (one line each).
#include "slabfarm/proto/wire_codec.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <set>

#include "slabfarm/proto/payload_layout.h"
#include "wire_samples.h"

namespace slabfarm::proto {
namespace {

using google::protobuf::util::MessageDifferencer;
using testing::copyFrames;
using testing::isPatternFrame;
using testing::patternFrame;
using testing::rawFrames;
using testing::sampleBundleChunk;
using testing::sampleMessages;
using testing::sampleResult;

// Decodes frames that must be refused; returns the error line.
std::string refusal(std::vector<zmq::message_t>&& frames, const WireLimits& limits = {}) {
  WireResult<WireMessage> decoded = decode(std::move(frames), limits);
  EXPECT_FALSE(decoded.ok());
  if (decoded.ok()) return "(decoded)";
  EXPECT_FALSE(decoded.error().message.empty());
  EXPECT_EQ(decoded.error().message.find('\n'), std::string::npos) << decoded.error().message;
  return decoded.error().message;
}

v1::Envelope heartbeatEnvelope() {
  v1::Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.mutable_heartbeat()->set_worker_id("w1");
  return e;
}

TEST(WireCodec, SamplesCoverEveryBody) {
  std::set<int> bodies;
  for (const WireMessage& m : sampleMessages()) bodies.insert(m.envelope.body_case());
  const auto* body = v1::Envelope::descriptor()->FindOneofByName("body");
  ASSERT_NE(body, nullptr);
  for (int i = 0; i < body->field_count(); ++i) {
    EXPECT_TRUE(bodies.count(body->field(i)->number()))
        << "no sample for " << body->field(i)->name();
  }
}

TEST(WireCodec, RoundTripsEveryBody) {
  for (WireMessage& original : sampleMessages()) {
    SCOPED_TRACE(bodyName(original.envelope));
    const v1::Envelope sent = original.envelope;
    const size_t payloadCount = original.payload.size();
    std::vector<zmq::message_t> sentPayload = copyFrames(original.payload);

    std::vector<zmq::message_t> frames = encode(std::move(original));
    ASSERT_EQ(frames.size(), payloadCount + 1);
    WireResult<WireMessage> decoded = decode(std::move(frames));
    ASSERT_TRUE(decoded.ok()) << decoded.error().message;
    const WireMessage& got = decoded.value();

    EXPECT_EQ(got.envelope.protocol_version(), kProtocolVersion);
    v1::Envelope gotBody = got.envelope;
    gotBody.clear_protocol_version();
    gotBody.clear_payload();
    EXPECT_TRUE(MessageDifferencer::Equals(gotBody, sent)) << gotBody.DebugString();

    const std::vector<ExpectedFrame> layout = expectedPayload(sent);
    ASSERT_EQ(got.payload.size(), payloadCount);
    ASSERT_EQ(static_cast<size_t>(got.envelope.payload_size()), payloadCount);
    ASSERT_EQ(layout.size(), payloadCount);
    for (size_t i = 0; i < payloadCount; ++i) {
      EXPECT_EQ(got.envelope.payload(static_cast<int>(i)).kind(), layout[i].kind);
      EXPECT_EQ(got.envelope.payload(static_cast<int>(i)).size(), sentPayload[i].size());
      EXPECT_EQ(got.payload[i], sentPayload[i]) << "payload frame " << i;
    }
  }
}

TEST(WireCodec, ResultLayoutIsLayersThenCompositeThenFiles) {
  WireMessage m = sampleResult(2, 3, 2, 1);
  const std::vector<ExpectedFrame> layout = expectedPayload(m.envelope);
  ASSERT_EQ(layout.size(), 2u * 4 + 3 + 2);
  EXPECT_EQ(layout[0].role, "layer 0 channel 0");
  EXPECT_EQ(layout[7].role, "layer 1 channel 3");
  EXPECT_EQ(layout[8].role, "composite channel 0");
  EXPECT_EQ(layout[11].role, "file 0");
  EXPECT_EQ(layout[12].kind, v1::PayloadFrame::SHADER_FILE);
  EXPECT_EQ(layout[12].size, 110u);
  // The pattern salt of each sample frame is its index: decode keeps the order.
  WireResult<WireMessage> decoded = decode(encode(std::move(m)));
  ASSERT_TRUE(decoded.ok()) << decoded.error().message;
  for (size_t i = 0; i < decoded.value().payload.size(); ++i) {
    EXPECT_TRUE(isPatternFrame(decoded.value().payload[i], static_cast<unsigned>(i))) << i;
  }
}

TEST(WireCodec, EncodeReplacesTheCallersPayloadDescriptions) {
  WireMessage m = sampleBundleChunk(100, 0, 100);
  m.envelope.set_protocol_version(99);
  v1::PayloadFrame* wrong = m.envelope.add_payload();
  wrong->set_kind(v1::PayloadFrame::SHADER_FILE);
  wrong->set_size(5);
  m.envelope.add_payload();  // and one too many
  WireResult<WireMessage> decoded = decode(encode(std::move(m)));
  ASSERT_TRUE(decoded.ok()) << decoded.error().message;
  ASSERT_EQ(decoded.value().envelope.payload_size(), 1);
  EXPECT_EQ(decoded.value().envelope.payload(0).kind(), v1::PayloadFrame::BUNDLE_BYTES);
  EXPECT_EQ(decoded.value().envelope.payload(0).size(), 100u);
}

TEST(WireCodec, ZeroLengthPayloadFramesAreValid) {
  // An empty bundle is one empty chunk; an empty shader file is an empty frame.
  WireResult<WireMessage> chunk = decode(encode(sampleBundleChunk(0, 0, 0)));
  ASSERT_TRUE(chunk.ok()) << chunk.error().message;
  EXPECT_EQ(chunk.value().payload.at(0).size(), 0u);
  WireMessage result = sampleResult(0, 0, 1, 1);
  result.envelope.mutable_result()->mutable_files(0)->set_size(0);
  result.payload.back() = zmq::message_t();
  WireResult<WireMessage> decoded = decode(encode(std::move(result)));
  ASSERT_TRUE(decoded.ok()) << decoded.error().message;
}

// --- every refusal ---------------------------------------------------------------------------

TEST(WireDecode, RefusesAnEmptyMessage) {
  EXPECT_EQ(refusal({}), "empty message (no frames)");
}

TEST(WireDecode, RefusesTooManyFrames) {
  WireLimits limits;
  limits.maxFrames = 3;
  EXPECT_EQ(refusal(encode(sampleResult(1, 2, 0, 1)), limits), "8 frames, limit 3");
}

TEST(WireDecode, RefusesTooManyBytesInAll) {
  WireLimits limits;
  limits.maxTotalBytes = 1000;
  const std::string error = refusal(encode(sampleBundleChunk(1000, 0, 1000)), limits);
  EXPECT_EQ(error.rfind("message of ", 0), 0u) << error;
  EXPECT_NE(error.find(" bytes, limit 1000"), std::string::npos) << error;
}

TEST(WireDecode, RefusesAHeaderPastItsLimit) {
  WireLimits limits;
  limits.maxHeaderBytes = 16;
  std::vector<zmq::message_t> frames = encode(std::move(sampleMessages().front()));
  const std::string expected =
      "header frame of " + std::to_string(frames[0].size()) + " bytes, limit 16";
  EXPECT_EQ(refusal(std::move(frames), limits), expected);
}

TEST(WireDecode, RefusesAnEmptyHeaderFrame) {
  std::vector<zmq::message_t> frames;
  frames.emplace_back();
  EXPECT_EQ(refusal(std::move(frames)), "empty header frame (this protocol sends no delimiter)");
}

TEST(WireDecode, RefusesAnUnparsableHeader) {
  std::vector<zmq::message_t> frames;
  frames.emplace_back(std::string("\xff\xff\xff\xff", 4));
  EXPECT_EQ(refusal(std::move(frames)), "header frame (4 bytes) is not a slabfarm.v1.Envelope");
}

TEST(WireDecode, RefusesAnotherProtocolVersion) {
  v1::Envelope e = heartbeatEnvelope();
  e.set_protocol_version(7);
  EXPECT_EQ(refusal(rawFrames(e, {})), "protocol version 7, this build speaks 1");
  e.clear_protocol_version();
  EXPECT_EQ(refusal(rawFrames(e, {})), "protocol version 0, this build speaks 1");
}

TEST(WireDecode, RefusesAnEnvelopeWithoutBody) {
  v1::Envelope e;
  e.set_protocol_version(kProtocolVersion);
  e.set_request_id(5);
  EXPECT_EQ(refusal(rawFrames(e, {})),
            "envelope has no body (none set, or one this build does not know)");
}

TEST(WireDecode, RefusesADescriptionCountOtherThanTheFrames) {
  EXPECT_EQ(refusal(rawFrames(heartbeatEnvelope(), {"extra"})),
            "envelope describes 0 payload frames, message has 1");
  std::vector<zmq::message_t> frames = encode(sampleBundleChunk(10, 0, 10));
  frames.pop_back();
  EXPECT_EQ(refusal(std::move(frames)), "envelope describes 1 payload frames, message has 0");
}

TEST(WireDecode, RefusesAFrameOfAnotherSizeThanDescribed) {
  std::vector<zmq::message_t> frames = encode(sampleBundleChunk(250, 0, 1000));
  frames[1] = patternFrame(249, 0);
  EXPECT_EQ(refusal(std::move(frames)), "payload frame 0: envelope says 250 bytes, frame has 249");
}

TEST(WireDecode, RefusesAFramePastItsLimit) {
  WireLimits limits;
  limits.maxFrameBytes = 100;
  EXPECT_EQ(refusal(encode(sampleBundleChunk(250, 0, 1000)), limits),
            "payload frame 0: 250 bytes, limit 100");
}

TEST(WireDecode, RefusesAPayloadTheBodyDoesNotCarry) {
  v1::Envelope e = heartbeatEnvelope();
  v1::PayloadFrame* p = e.add_payload();
  p->set_kind(v1::PayloadFrame::BUNDLE_BYTES);
  p->set_size(3);
  EXPECT_EQ(refusal(rawFrames(e, {"abc"})),
            "heartbeat carries 0 payload frames, the envelope describes 1");
}

TEST(WireDecode, RefusesAWrongKind) {
  std::vector<zmq::message_t> good = encode(sampleBundleChunk(3, 0, 3));
  v1::Envelope e;
  ASSERT_TRUE(e.ParseFromArray(good[0].data(), static_cast<int>(good[0].size())));
  e.mutable_payload(0)->set_kind(v1::PayloadFrame::SHADER_FILE);
  EXPECT_EQ(refusal(rawFrames(e, {"abc"})),
            "payload frame 0 (bundle bytes): kind SHADER_FILE, expected BUNDLE_BYTES");
  e.mutable_payload(0)->set_kind(static_cast<v1::PayloadFrame::Kind>(9));  // from a newer build
  EXPECT_EQ(refusal(rawFrames(e, {"abc"})),
            "payload frame 0 (bundle bytes): kind 9, expected BUNDLE_BYTES");
}

TEST(WireDecode, RefusesRowsThatDoNotMatchTheirRowLengths) {
  WireMessage m = sampleResult(1, 2, 0, 1);
  v1::EncodedChannel* channel = m.envelope.mutable_result()->mutable_layers(0)->mutable_channels(1);
  const uint64_t bytes = m.payload[1].size();
  channel->set_row_lengths(0, channel->row_lengths(0) + 1);  // the header lies by one byte
  EXPECT_EQ(refusal(encode(std::move(m))),
            "payload frame 1 (layer 0 channel 1): " + std::to_string(bytes) + " bytes, expected " +
                std::to_string(bytes + 1) + " (its row_lengths' sum)");
}

// A channel whose rows all have one length: its frame is uniform_row_length x (y1 - y0) bytes.
TEST(WireDecode, ChecksAUniformChannelAgainstItsRowsAndLength) {
  WireMessage m = sampleResult(1, 2, 0, 1);
  v1::EncodedChannel* channel = m.envelope.mutable_result()->mutable_layers(0)->mutable_channels(1);
  channel->clear_row_lengths();
  channel->set_uniform_row_length(10);  // two rows of 10 bytes
  m.payload[1] = patternFrame(20, 1);
  auto again = [&] { return WireMessage{m.envelope, copyFrames(m.payload)}; };
  EXPECT_TRUE(decode(encode(again())).ok());
  channel->set_uniform_row_length(11);
  EXPECT_EQ(refusal(encode(again())), "payload frame 1 (layer 0 channel 1): 20 bytes, expected 22 (uniform_row_length x rows)");
  channel->add_row_lengths(20);
  EXPECT_EQ(refusal(encode(again())),
            "payload frame 1 (layer 0 channel 1): more than one of row_lengths, uniform_row_length, packbits_row_bytes");
  // PackBits rows: their ends are found by decodeSlabResult's walk, not by a size here.
  channel->clear_row_lengths();
  channel->clear_uniform_row_length();
  channel->set_packbits_row_bytes(48);
  EXPECT_TRUE(decode(encode(again())).ok());
  channel->set_uniform_row_length(10);
  EXPECT_EQ(refusal(encode(again())),
            "payload frame 1 (layer 0 channel 1): more than one of row_lengths, uniform_row_length, packbits_row_bytes");
}

TEST(WireDecode, RefusesAShaderFileOfAnotherSize) {
  WireMessage m = sampleResult(0, 2, 2, 1);
  m.envelope.mutable_result()->mutable_files(1)->set_size(7);
  EXPECT_EQ(refusal(encode(std::move(m))),
            "payload frame 4 (file 1): 110 bytes, expected 7 (the file's size)");
}

TEST(WireDecode, RefusesAResultMissingFrames) {
  WireMessage m = sampleResult(2, 2, 1, 1);
  m.payload.erase(m.payload.begin() + 3);  // one channel's rows never sent
  EXPECT_EQ(refusal(encode(std::move(m))),
            "result carries 12 payload frames, the envelope describes 11");
}

TEST(WireDecode, RefusesABundleChunkPastTheBundle) {
  EXPECT_EQ(refusal(encode(sampleBundleChunk(100, 950, 1000))),
            "bundle chunk: offset 950 + 100 bytes is past the bundle's total_size 1000");
  EXPECT_EQ(refusal(encode(sampleBundleChunk(0, 1001, 1000))),
            "bundle chunk: offset 1001 + 0 bytes is past the bundle's total_size 1000");
  // Offsets near 2^64 must not wrap around into range.
  EXPECT_EQ(refusal(encode(sampleBundleChunk(10, ~uint64_t{0} - 5, ~uint64_t{0}))),
            "bundle chunk: offset 18446744073709551610 + 10 bytes is past the bundle's "
            "total_size 18446744073709551615");
  EXPECT_TRUE(decode(encode(sampleBundleChunk(50, 950, 1000))).ok());
}

TEST(WireRoutingId, IsHex) {
  EXPECT_EQ(routingIdText(std::string("\x00\xa1\x0f", 3)), "peer 00a10f");
  EXPECT_EQ(routingIdText(""), "peer (no routing id)");
}

}  // namespace
}  // namespace slabfarm::proto
