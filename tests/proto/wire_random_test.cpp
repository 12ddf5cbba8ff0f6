// decode() on random input: 1000 multipart messages from a fixed seed, half pure noise, half
// valid messages with random damage (flipped bytes, cut or grown frames, frames dropped,
// duplicated, swapped or added, a header re-written with one number changed). Each must give a one-line error or a message that is
// consistent (descriptions = frames, layout holds) and survives a second round trip.
#include <google/protobuf/stubs/logging.h>
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "slabfarm/proto/payload_layout.h"
#include "slabfarm/proto/wire_codec.h"
#include "wire_samples.h"

namespace slabfarm::proto {
namespace {

using Random = std::mt19937_64;

size_t below(Random& random, size_t n) {
  return std::uniform_int_distribution<size_t>(0, n - 1)(random);
}
int belowInt(Random& random, int n) {
  return static_cast<int>(below(random, static_cast<size_t>(n)));
}

zmq::message_t noise(Random& random, size_t size) {
  zmq::message_t frame(size);
  auto* bytes = static_cast<uint8_t*>(frame.data());
  for (size_t i = 0; i < size; ++i) bytes[i] = static_cast<uint8_t>(random());
  return frame;
}

std::vector<zmq::message_t> noiseMessage(Random& random) {
  std::vector<zmq::message_t> frames;
  const size_t count = below(random, 7);
  for (size_t i = 0; i < count; ++i) frames.push_back(noise(random, below(random, 300)));
  return frames;
}

// Parses the header (when it still parses) and changes one number that the layout checks
// depend on, so the damage reaches the checks after parsing.
void rewriteHeader(Random& random, zmq::message_t& header) {
  v1::Envelope e;
  if (!e.ParseFromArray(header.data(), static_cast<int>(header.size()))) return;
  const int delta = below(random, 2) == 0 ? -1 : 1;
  switch (below(random, 6)) {
    case 0:
      if (e.payload_size() > 0) {
        v1::PayloadFrame* p = e.mutable_payload(belowInt(random, e.payload_size()));
        p->set_size(p->size() + static_cast<uint64_t>(delta));
      }
      break;
    case 1:
      if (e.payload_size() > 0) {
        e.mutable_payload(belowInt(random, e.payload_size()))
            ->set_kind(static_cast<v1::PayloadFrame::Kind>(belowInt(random, 5)));
      }
      break;
    case 2:
      if (e.has_result() && e.result().layers_size() > 0) {
        v1::EncodedChannel* c = e.mutable_result()->mutable_layers(0)->mutable_channels(0);
        if (c->row_lengths_size() > 0) c->set_row_lengths(0, c->row_lengths(0) + 1);
      }
      break;
    case 3:
      if (e.has_bundle_chunk()) e.mutable_bundle_chunk()->set_offset(random() % 30000);
      break;
    case 4:
      e.set_protocol_version(static_cast<uint32_t>(below(random, 3)));
      break;
    default:
      if (e.payload_size() > 0) e.mutable_payload()->RemoveLast();
      break;
  }
  header = zmq::message_t(e.SerializeAsString());
}

std::vector<zmq::message_t> damagedMessage(Random& random) {
  // Half of them start from a body with payload, the rest from any body.
  std::vector<zmq::message_t> frames;
  switch (below(random, 4)) {
    case 0:
      frames = encode(testing::sampleResult(1 + belowInt(random, 3), 4, 2, 5));
      break;
    case 1:
      frames = encode(testing::sampleBundleChunk(below(random, 500), 100, 1000));
      break;
    default: {
      std::vector<WireMessage> samples = testing::sampleMessages();
      frames = encode(std::move(samples[below(random, samples.size())]));
      break;
    }
  }
  const size_t damages = 1 + below(random, 3);
  for (size_t d = 0; d < damages; ++d) {
    const size_t at = below(random, frames.size());
    switch (below(random, 9)) {
      case 0:
      case 1: {  // flip a byte (in the header or in a payload frame)
        if (frames[at].size() == 0) break;
        auto* bytes = static_cast<uint8_t*>(frames[at].data());
        bytes[below(random, frames[at].size())] ^= static_cast<uint8_t>(1 + below(random, 255));
        break;
      }
      case 2: {  // cut a frame short
        const size_t keep = frames[at].size() == 0 ? 0 : below(random, frames[at].size());
        frames[at] = zmq::message_t(frames[at].data(), keep);
        break;
      }
      case 3: {  // grow a frame
        zmq::message_t grown(frames[at].size() + 1 + below(random, 8));
        std::memcpy(grown.data(), frames[at].data(), frames[at].size());
        frames[at] = std::move(grown);
        break;
      }
      case 4:  // drop a frame
        if (frames.size() > 1) frames.erase(frames.begin() + static_cast<std::ptrdiff_t>(at));
        break;
      case 5:  // duplicate a frame
        frames.insert(frames.begin() + static_cast<std::ptrdiff_t>(at),
                      zmq::message_t(frames[at].data(), frames[at].size()));
        break;
      case 6:  // swap two frames, or add noise
        if (frames.size() > 1) {
          std::swap(frames[at], frames[below(random, frames.size())]);
        } else {
          frames.push_back(noise(random, below(random, 64)));
        }
        break;
      default:  // a well-formed header that lies: one number in it changed
        rewriteHeader(random, frames[0]);
        break;
    }
  }
  return frames;
}

TEST(WireRandom, ThousandMessagesGiveAnErrorOrAConsistentMessage) {
  google::protobuf::LogSilencer quiet;  // invalid UTF-8 in string fields is logged by protobuf
  Random random(0x51ab'f00d);
  int valid = 0;
  int refused = 0;
  for (int i = 0; i < 1000; ++i) {
    SCOPED_TRACE("message " + std::to_string(i));
    std::vector<zmq::message_t> frames =
        i % 2 == 0 ? noiseMessage(random) : damagedMessage(random);
    const size_t frameCount = frames.size();
    WireResult<WireMessage> decoded = decode(std::move(frames));
    if (!decoded.ok()) {
      ++refused;
      ASSERT_FALSE(decoded.error().message.empty());
      ASSERT_EQ(decoded.error().message.find('\n'), std::string::npos) << decoded.error().message;
      continue;
    }
    ++valid;
    WireMessage& m = decoded.value();
    ASSERT_EQ(m.payload.size() + 1, frameCount);
    ASSERT_EQ(static_cast<size_t>(m.envelope.payload_size()), m.payload.size());
    for (size_t f = 0; f < m.payload.size(); ++f) {
      ASSERT_EQ(m.envelope.payload(static_cast<int>(f)).size(), m.payload[f].size());
    }
    ASSERT_TRUE(checkPayloadLayout(m.envelope).ok());
    WireResult<WireMessage> again = decode(encode(std::move(m)));
    ASSERT_TRUE(again.ok()) << again.error().message;
  }
  // Both paths were exercised (damage inside payload bytes leaves a message valid).
  EXPECT_GT(valid, 20);
  EXPECT_GT(refused, 500);
}

}  // namespace
}  // namespace slabfarm::proto
