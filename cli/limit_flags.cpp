#include "limit_flags.h"

#include <cstdint>
#include <string>

#include "slabfarm/machine_memory.h"

namespace slabfarm {
namespace {

// The smallest message limit the farm works with: a 1 MiB bundle chunk and its header, and
// room for a small slab result.
constexpr uint64_t kMinMessageBytes = uint64_t(4) << 20;

void addByteFlag(CLI::App& cmd, const std::string& flag, const std::string& doc, uint64_t& field, uint64_t least) {
  cmd.add_option_function<std::string>(
         flag,
         [&field, flag, least](const std::string& text) {
           Result<uint64_t> bytes = parseByteCount(text);
           if (!bytes.ok()) throw CLI::ValidationError(flag, bytes.status().message());
           if (bytes.value() < least)
             throw CLI::ValidationError(flag, "'" + text + "': at least " + byteCountText(least));
           field = bytes.value();
         },
         doc)
      ->type_name("BYTES")
      ->default_str(byteCountText(field));
}

}  // namespace

void addMasterLimitFlags(CLI::App& cmd, const std::shared_ptr<master::MasterLimits>& limits) {
  addByteFlag(cmd, "--max-frame-bytes",
              "largest frame a job may ask for, uncompressed: width x height x (layers + 1) x 4 x bytes per "
              "sample (default: half of this machine's memory)",
              limits->job.maxFrameBytes, 1);
  addByteFlag(cmd, "--max-message-bytes",
              "largest message a peer may send; one frame at most 512 MiB of it, refused by ZeroMQ before it is "
              "buffered (default: a sixteenth of the memory, 128 MiB..1 GiB)",
              limits->maxMessageBytes, kMinMessageBytes);
  addByteFlag(cmd, "--max-bundle-bytes",
              "largest scene a job may upload: the archive, or its files together (default: a quarter of the "
              "memory, 256 MiB..4 GiB)",
              limits->maxBundleBytes, 1);
}

}  // namespace slabfarm
