// The `result` message of a slab (docs/protocol.md, "Messages with payload"): a SlabOutput as a
// SlabResultHeader plus its payload frames, or a failure/refusal with its one-line error.
//
// Frames, in the order the header lists them: for each layer the slab carries (ascending
// registry index), its alpha, red, green and blue rows; the composite's four channels; then
// each staged shader file's bytes. Every channel is its EncodedRows as the renderer encoded
// them (compression + row lengths in the header, the rows back to back in the frame), so the
// master stitches by concatenation.
//
// Ownership: the bytes move from the SlabOutput into the frames without a copy (each frame
// frees its buffer when ZeroMQ is done with it). Thread contract: pure functions; the message
// may be built on one thread and sent on another.
#pragma once

#include <string>

#include "slab_runner.h"
#include "slabfarm/proto/wire_codec.h"

namespace slabfarm::worker {

// The result of the assigned slab, which rendered: the header names the assignment's job,
// frame, slab index, rows and attempt. Consumes output's rows and files.
proto::WireMessage slabResultMessage(const v1::SlabAssignment& assignment, SlabOutput&& output);

// A slab that did not render: ok = false, `error` cut to its first line; refused = this worker
// cannot take the job at all (a shader missing or different), so the master never offers it
// the job again.
proto::WireMessage slabFailureMessage(const v1::SlabAssignment& assignment, const std::string& error, bool refused);

// The text up to its first line break, at most 1000 bytes: what one-line fields and logs take.
std::string firstLine(const std::string& text);

}  // namespace slabfarm::worker
