// The wire codec: a slabfarm.v1 message (an Envelope plus raw payload frames) to and from one
// multipart ZeroMQ message, and the send/receive/socket-option helpers every farm socket uses
// (docs/protocol.md has the frame layout of every message, the limits and the versioning rules).
//
// Frames on the wire, one convention for every socket (docs/protocol.md "Frames"):
//   [routing id: ROUTER side only] [Envelope header] [payload frame 0] ... [payload frame n-1]
// A DEALER sends no routing frame and no empty delimiter: the ROUTER prepends the peer's
// identity on receipt and consumes it on send. recvFrom/sendTo add and strip it by socket type.
//
// Validation: decode() (and so recvFrom) returns a message only when every check passed: frame
// count and byte limits, a parsable Envelope of this protocol version with a body, one payload
// description per raw frame with the frame's exact size, and the frames the body's layout asks
// for (payload_layout.h). Anything else is a one-line WireError; nothing here throws or aborts
// on input, so a daemon may feed it whatever arrives.
//
// Ownership: WireMessage owns its frames (zmq::message_t, move-only; payloads are moved, never
// copied, on both paths). Threads: the functions are reentrant; a zmq socket is used by one
// thread at a time, as ZeroMQ requires.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "slabfarm/proto/wire_result.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::proto {

// The version this build speaks; Envelope.protocol_version must equal it (fields are only ever
// added within a version, so a new field never needs a new number; see docs/protocol.md).
constexpr uint32_t kProtocolVersion = 1;

// What a receiver accepts. Every limit is checked by decode(); maxFrameBytes is also the
// socket's ZMQ_MAXMSGSIZE (configureSocket), so libzmq drops a larger frame before it is
// buffered, and highWaterMark bounds the messages queued per peer pipe.
struct WireLimits {
  size_t maxHeaderBytes = size_t{64} << 10;  // the Envelope frame
  size_t maxFrameBytes = size_t{512} << 20;  // any one payload frame
  size_t maxTotalBytes = size_t{1} << 30;    // all frames of one message
  size_t maxFrames = 4096;                   // header + payload frames
  int highWaterMark = 100;                   // ZMQ_SNDHWM and ZMQ_RCVHWM, in messages
};

struct WireMessage {
  v1::Envelope envelope;
  std::vector<zmq::message_t> payload;  // raw frames, in the order envelope.payload describes
};

// The frames of a message: the serialized header, then the payload frames (moved). Sets
// envelope.protocol_version and rewrites envelope.payload: one description per payload frame,
// its kind from the body's layout (expectedPayload) and its size from the frame, so callers
// need not fill it in (what they put there is replaced). REQUIRES: the payload frames are the
// ones the body's layout lists; sendTo checks that, encode() does not (decode at the peer would
// refuse the message).
std::vector<zmq::message_t> encode(WireMessage&& message);

// The message in frames (no routing frame), or why it is refused. See the file comment.
WireResult<WireMessage> decode(std::vector<zmq::message_t>&& frames, const WireLimits& limits = {});

// A routing id as text for log lines ("peer 00a1b2c3d4": hex, since identities are binary).
std::string routingIdText(const std::string& routingId);

// Sets what every farm socket needs, before bind/connect (options apply to pipes made later):
//  - ZMQ_MAXMSGSIZE = max(maxFrameBytes, maxHeaderBytes): libzmq closes a connection that
//    sends a larger frame (tcp/ipc; inproc is not checked, decode() still is);
//  - ZMQ_SNDHWM/ZMQ_RCVHWM = highWaterMark: queued slab results are tens of MB each;
//  - ZMQ_LINGER = 0: closing never waits for a dead peer (tests and daemon shutdown end at
//    once; every exchange is request/reply, so a lost unsent message is re-asked for);
//  - on a ROUTER, ZMQ_ROUTER_MANDATORY (sendTo reports an unknown or full peer instead of a
//    silent drop) and ZMQ_ROUTER_HANDOVER (a peer reconnecting with the same explicit routing
//    id replaces its dead connection instead of being ignored).
WireStatus configureSocket(zmq::socket_ref socket, const WireLimits& limits = {});

// Sends one message; routingId is the peer's identity on a ROUTER and must be empty on any
// other socket. Checks the payload against the body's layout first (a malformed message is a
// bug here, reported instead of sent). Non-blocking by default: a daemon's loop must not hang
// on a stalled peer; "would block" (peer's queue at the high-water mark, or a DEALER with no
// connection yet able to take it) comes back as an error and nothing was sent.
WireStatus sendTo(zmq::socket_ref socket, const std::string& routingId, WireMessage&& message,
                  zmq::send_flags flags = zmq::send_flags::dontwait);
// sendTo without a routing id, for DEALER sockets (workers and clients).
WireStatus send(zmq::socket_ref socket, WireMessage&& message,
                zmq::send_flags flags = zmq::send_flags::dontwait);

struct Received {
  std::string routingId;            // the sender's identity on a ROUTER; empty on other sockets
  // The connection's ZAP User-Id (a CURVE master's: the sender's key, docs/keys.md); empty
  // without a ZAP handler. Read per message from the sender's first frame (libzmq 4.3.4 does
  // not put it on a ROUTER's routing frame).
  std::string userId;
  WireResult<WireMessage> message;  // the message, or why it was dropped (log it, carry on)
  bool socketError = false;         // the socket itself failed (e.g. context terminated):
                                    // message holds the reason; stop using the socket
};

// Receives one whole multipart message (all parts, even when refused, so the next call starts
// at a message boundary) and decodes it with limits; frames past maxFrames or maxTotalBytes
// are drained and dropped as they are read instead of kept. Blocks by default (the caller
// polls first or sets ZMQ_RCVTIMEO); nullopt when nothing arrived (dontwait or the timeout).
std::optional<Received> recvFrom(zmq::socket_ref socket, const WireLimits& limits = {},
                                 zmq::recv_flags flags = zmq::recv_flags::none);

}  // namespace slabfarm::proto
