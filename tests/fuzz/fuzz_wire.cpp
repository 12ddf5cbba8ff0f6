// Fuzz target: the wire codec's decode() (proto/: docs/protocol.md), which every daemon runs on
// every message it receives. Input: the message's frames (fuzz_frames.h), Envelope first.
// Checked beyond "no crash, no sanitizer report": a message decode() accepts encodes and
// decodes again (what a relaying peer does with it).
#include <cstdlib>

#include "fuzz_frames.h"
#include "fuzz_quiet_protobuf.h"
#include "slabfarm/proto/wire_codec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slabfarm;
  proto::WireResult<proto::WireMessage> message = proto::decode(fuzz::zmqFrames(fuzz::splitFrames(data, size)));
  if (!message.ok()) return 0;
  if (!proto::decode(proto::encode(std::move(message).value())).ok()) std::abort();
  return 0;
}
