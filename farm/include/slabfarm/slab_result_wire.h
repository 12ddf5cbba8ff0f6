// The slab-result layout (docs/protocol.md, "Messages with payload"): how one slab's output
// travels from a worker to the master as a `result` message — a SlabResultHeader and raw payload
// frames — written once for both ends. The worker encodes (encodeSlabResult,
// encodeSlabFailure); the master decodes and checks what arrives against its job
// (decodeSlabResult), since the bytes come from the network.
//
// Frames, in the order the header lists them: for each layer the slab carries (ascending
// registry index) its alpha, red, green and blue rows; the composite's four channels; then each
// shader file's bytes. Every channel is its EncodedRows as the renderer encoded them
// (compression + row lengths in the header: a table, one uniform_row_length when every row has
// it, or packbits_row_bytes for PackBits rows the master walks; docs/protocol.md "Row
// lengths"; the rows back to back in the frame), so the master stitches by concatenation.
//
// Ownership: encoding moves the rows and file bytes into the frames without a copy (each frame
// frees its buffer when ZeroMQ is done with it); decoding copies out of the frames, which stay
// the message's; streamSlabRowsFrom then lets a decoded slab's rows live in a file instead.
// Thread contract: pure functions; a message may be built on one thread and sent
// on another.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <zmq.hpp>

#include "slabfarm/layer_registry.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/slab_result.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm {

// A file a shader wrote for one slab (idfile's PGM, glow's temporary rows), as it travels: its
// name relative to the output PSD's folder, and its bytes.
struct SlabFile {
  std::string name;
  std::vector<uint8_t> bytes;
};

// One rendered slab as a result message carries it, both ways.
struct SlabDelivery {
  int32_t frame = 0;        // decoded from the header; encoding takes the assignment's
  uint32_t slabIndex = 0;
  SlabResult result;        // rows by registry index; only carried layers travel
  bool perspective = true;  // the job's camera (the Proc phase's shadePerspectiveFlag)
  std::vector<SlabFile> files;
};

// What the master accepts of a slab's shader files (docs/master.md, "The socket loop").
struct SlabFileLimits {
  uint64_t maxFileBytes = uint64_t(256) << 20;
  uint32_t maxFiles = 64;
};

// The result of the assigned slab, which rendered: the header names the assignment's job,
// frame, slab index, rows and attempt; `carriedLayers` are the registry indices whose rows
// travel (slabCarriesLayer), ascending. Consumes the slab's rows and files.
proto::WireMessage encodeSlabResult(const v1::SlabAssignment& assignment, SlabDelivery&& slab,
                                    const std::vector<uint32_t>& carriedLayers);

// A slab that did not render: ok = false, `error` cut to its first line; refused = this worker
// cannot take the job at all (a shader missing or different), so the master never offers it
// the job again.
proto::WireMessage encodeSlabFailure(const v1::SlabAssignment& assignment, std::string_view error, bool refused);
// The same for the slab a result header names (a result that could not be sent).
proto::WireMessage encodeSlabFailure(const v1::SlabResultHeader& of, std::string_view error, bool refused);

// A worker's `ok` result as core types, checked against the job: the assigned rows
// [expectedY0, expectedY1), every layer of `registry` that slabCarriesLayer exactly once with 4
// channels of y1 − y0 rows (PackBits rows walked: each exactly its decoded size), a composite, shader files with plain names (no folder, no "..", not
// absolute) within `limits`, no frame left over. The error is one line naming the slab ("job j1
// frame 0 slab 3: layer 'Diffuse' missing"). Copies the rows out of `payload`.
Result<SlabDelivery> decodeSlabResult(const v1::SlabResultHeader& header, const std::vector<zmq::message_t>& payload,
                                      const LayerRegistry& registry, uint32_t expectedY0, uint32_t expectedY1,
                                      const SlabFileLimits& limits = {});

// A decoded slab (decodeSlabResult's, of the same `header`) whose channel rows are left in a
// file that holds the payload frames as they came: frame i's bytes at `frameOffsets[i]` (the
// master's spool file). Each channel's bytes are dropped from memory and read from `file` when
// the frame is written (EncodedRows::source); the shader files stay in memory. REQUIRES: one
// offset per payload frame.
void streamSlabRowsFrom(SlabDelivery& slab, const v1::SlabResultHeader& header, const std::vector<uint64_t>& frameOffsets,
                        const std::shared_ptr<const EncodedBytesSource>& file);

}  // namespace slabfarm
