// Sample messages for the proto tests: one of every Envelope body, fields filled, with the
// payload frames its layout asks for (a result with two layers, a composite and two shader
// files; a bundle chunk). Test-only; plain functions.
#pragma once

#include <string>
#include <vector>

#include "slabfarm/proto/wire_codec.h"

namespace slabfarm::proto::testing {

// One message per body of Envelope (every oneof field), in field order.
std::vector<WireMessage> sampleMessages();

// A result with `layers` layers of 4 channels over `rows` rows, row lengths from `seed`,
// and `files` shader files; payload bytes are a pattern of the frame index and position.
WireMessage sampleResult(int layers, int rows, int files, unsigned seed);

// A bundle chunk of `bytes` bytes at `offset` in a bundle of `total` bytes.
WireMessage sampleBundleChunk(size_t bytes, uint64_t offset, uint64_t total);

// A frame of `size` bytes, byte i = (i * 31 + salt) & 255.
zmq::message_t patternFrame(size_t size, unsigned salt);
bool isPatternFrame(const zmq::message_t& frame, unsigned salt);

// The frames of an envelope exactly as given (no encode() fix-ups), then the payload.
std::vector<zmq::message_t> rawFrames(const v1::Envelope& envelope,
                                      const std::vector<std::string>& payload);

// A deep copy of the frames (message_t is move-only).
std::vector<zmq::message_t> copyFrames(const std::vector<zmq::message_t>& frames);

}  // namespace slabfarm::proto::testing
