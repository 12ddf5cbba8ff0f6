// Payload layout: which raw frames each Envelope body carries, in order, and the check that an
// envelope's payload descriptions match them (docs/protocol.md "Messages with payload").
//
//   result (SlabResultHeader): one LAYER_ROWS frame per channel of layers[0], layers[1], ...,
//     then of composite (when set), each exactly the sum of its channel's row_lengths, or
//     uniform_row_length x (y1 - y0) when the channel sets that instead (never both); then one
//     SHADER_FILE frame per files[i], each exactly files[i].size bytes;
//   bundle_chunk (BundleChunk): one BUNDLE_BYTES frame, offset + its size <= total_size;
//   bundle_offer (BundleOffer): one MANIFEST frame;
//   blob_chunk (BlobChunk): one BLOB_BYTES frame, offset + its size <= total_size;
//   every other body: no payload.
// Consumers walk a result's frames in the same order; expectedPayload() is that order.
// Pure functions of the envelope; thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "slabfarm/proto/wire_result.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::proto {

struct ExpectedFrame {
  v1::PayloadFrame::Kind kind = v1::PayloadFrame::KIND_UNSPECIFIED;
  std::optional<uint64_t> size;  // when the body fixes it
  std::string role;              // for error lines: "layer 1 channel 0", "composite channel 2",
                                 // "file 3", "bundle bytes" (never peer-supplied text)
  std::string sizeRule;          // where `size` comes from, for error lines ("its row_lengths' sum")
  std::string contradiction;     // non-empty: the body describes this frame two ways at once
};

// The frames envelope's body asks for, in order.
std::vector<ExpectedFrame> expectedPayload(const v1::Envelope& envelope);

// OK when envelope.payload lists exactly the expected frames: count, kinds, fixed sizes, no
// contradictory description, and a bundle chunk inside its bundle. It trusts the descriptions' sizes; decode() has already
// compared them with the real frames.
WireStatus checkPayloadLayout(const v1::Envelope& envelope);

// "result", "bundle_chunk", ...: the body's field name, or "no body".
std::string bodyName(const v1::Envelope& envelope);
// "LAYER_ROWS", or the number for a value this build does not know ("9").
std::string kindName(int kind);

}  // namespace slabfarm::proto
