// The master's limit flags (docs/limits.md): --max-frame-bytes, --max-message-bytes and
// --max-bundle-bytes, byte counts ("12G", "512MiB", "1000000") that replace the defaults
// derived from the machine's memory. Parsing only; the limits are master_limits.h's.
// Thread contract: called while the command line is parsed, on one thread.
#pragma once

#include <memory>

#include <CLI/CLI.hpp>

#include "master_limits.h"

namespace slabfarm {

// Adds the three flags to `cmd`; each sets its field of *limits when given (help shows the
// default this machine gets). `limits` must outlive the parse.
void addMasterLimitFlags(CLI::App& cmd, const std::shared_ptr<master::MasterLimits>& limits);

}  // namespace slabfarm
