// SlabChannel: the framing between the worker daemon and its slab process (docs/sandbox.md,
// "The channel"): one message is a u32 frame count, then per frame a u64 length and its bytes
// (little-endian), over a stream socket (socketpair; written with sendmsg and MSG_NOSIGNAL, so a dead peer is an
// error, never a SIGPIPE). The frames are zmq::message_t so that a
// slab result's rows are read straight into the buffers the daemon then sends to the master:
// no copy between the pipe and the socket.
//
// Ownership: the caller owns the descriptor; a received message owns its frames.
// Thread contract: one reader and one writer per descriptor at a time; calls block (the daemon
// polls the descriptor before it reads).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <zmq.hpp>

#include "slabfarm/status.h"

namespace slabfarm::worker {

// A message's limits, checked before anything is allocated: more is a broken peer.
struct SlabChannelLimits {
  size_t maxFrames = 8192;
  uint64_t maxTotalBytes = uint64_t{4} << 30;
};

// Writes all the frames (one writev per few frames, never a copy of their bytes).
Status writeChannelMessage(int fd, const std::vector<std::string_view>& frames);
Status writeChannelMessage(int fd, const std::vector<zmq::message_t>& frames, const std::vector<std::string>& leading);

// Reads one whole message; kIoError when the other end closed (or died), for a short read, a
// read error or a limit exceeded.
Result<std::vector<zmq::message_t>> readChannelMessage(int fd, const SlabChannelLimits& limits = {});

inline std::string frameText(const zmq::message_t& frame) { return std::string(frame.data<char>(), frame.size()); }

}  // namespace slabfarm::worker
