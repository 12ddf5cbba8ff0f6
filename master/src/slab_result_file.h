// SlabResultFile: one accepted slab result kept in the master's spool, so that a master started
// again after a crash need not render it again (docs/master.md, "The journal"). The file holds
// the result as the worker sent it — the SlabResultHeader and the raw payload frames — so the
// restarted master checks it with the same decoder (JobAssembler::decode) as a live result.
//
// Layout (big-endian): "SFSLAB1\n", u32 header size, the header's protobuf bytes, u32 frame
// count, then per frame u64 size and its bytes. Written through AtomicFile (temporary name,
// fsync, rename), then the folder is fsynced: once write() returns OK the file survives a
// crash or a power cut under its real name.
//
// The frame offsets let the master keep an accepted slab as references into its file
// (streamSlabRowsFrom, slab_result_wire.h) and read the rows back only when the frame is written.
//
// Errors: one line naming the file and the step ("<path>: sync of the folder failed: ...").
// Thread contract: pure functions of their arguments and the file system.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <zmq.hpp>

#include "slabfarm/sha256.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::master {

struct SlabResultFileInfo {
  uint64_t size = 0;  // bytes of the file
  Sha256 sha256{};    // of the whole file
  std::vector<uint64_t> frameOffsets;  // where each payload frame's bytes start (not journaled)
};

struct StoredSlabResult {
  v1::SlabResultHeader header;
  std::vector<zmq::message_t> payload;
  std::vector<uint64_t> frameOffsets;  // where each payload frame's bytes start in the file
};

// Writes `header` and `payload` to `path` (its folder is created) durably; see above.
Result<SlabResultFileInfo> writeSlabResultFile(const std::filesystem::path& path, const v1::SlabResultHeader& header,
                                               const std::vector<zmq::message_t>& payload);
// Reads it back; the size and SHA-256 must be `expected` (the journal's row), else kCorrupt.
Result<StoredSlabResult> readSlabResultFile(const std::filesystem::path& path, const SlabResultFileInfo& expected);
// fsync of a folder, so a rename or an unlink in it is durable.
Status syncFolder(const std::filesystem::path& folder);

}  // namespace slabfarm::master
