// The wire codec (see wire_codec.h): encode/decode, then the socket helpers.
#include "slabfarm/proto/wire_codec.h"

#include <algorithm>
#include <iterator>
#include <limits>

#include <zmq_addon.hpp>

#include "slabfarm/proto/payload_layout.h"

namespace slabfarm::proto {
namespace {

std::string n(size_t value) { return std::to_string(value); }

// Sets the version and one description per frame: the kind the body's layout gives it (an
// unexpected extra frame gets KIND_UNSPECIFIED, which every check refuses) and its real size.
void describePayload(v1::Envelope& envelope, const std::vector<zmq::message_t>& payload) {
  envelope.set_protocol_version(kProtocolVersion);
  const std::vector<ExpectedFrame> expected = expectedPayload(envelope);
  envelope.clear_payload();
  for (size_t i = 0; i < payload.size(); ++i) {
    v1::PayloadFrame* frame = envelope.add_payload();
    frame->set_kind(i < expected.size() ? expected[i].kind : v1::PayloadFrame::KIND_UNSPECIFIED);
    frame->set_size(payload[i].size());
  }
}

std::vector<zmq::message_t> serialize(WireMessage&& message) {
  std::vector<zmq::message_t> frames;
  frames.reserve(message.payload.size() + 1);
  zmq::message_t& header = frames.emplace_back(message.envelope.ByteSizeLong());
  message.envelope.SerializeWithCachedSizesToArray(static_cast<uint8_t*>(header.data()));
  std::move(message.payload.begin(), message.payload.end(), std::back_inserter(frames));
  message.payload.clear();
  return frames;
}

bool isRouter(zmq::socket_ref socket) { return socket.get(zmq::sockopt::type) == ZMQ_ROUTER; }

}  // namespace

std::vector<zmq::message_t> encode(WireMessage&& message) {
  describePayload(message.envelope, message.payload);
  return serialize(std::move(message));
}

WireResult<WireMessage> decode(std::vector<zmq::message_t>&& frames, const WireLimits& limits) {
  if (frames.empty()) return WireError{"empty message (no frames)"};
  if (frames.size() > limits.maxFrames) {
    return WireError{n(frames.size()) + " frames, limit " + n(limits.maxFrames)};
  }
  size_t total = 0;
  for (const zmq::message_t& frame : frames) total += frame.size();
  if (total > limits.maxTotalBytes) {
    return WireError{"message of " + n(total) + " bytes, limit " + n(limits.maxTotalBytes)};
  }
  const zmq::message_t& header = frames.front();
  // protobuf parses at most INT_MAX bytes, whatever the limit says.
  const size_t maxHeader =
      std::min(limits.maxHeaderBytes, static_cast<size_t>(std::numeric_limits<int>::max()));
  if (header.size() > maxHeader) {
    return WireError{"header frame of " + n(header.size()) + " bytes, limit " + n(maxHeader)};
  }
  // An empty frame would parse as a default Envelope; name the likely cause instead (a
  // REQ-style empty delimiter, which this protocol does not use).
  if (header.size() == 0) return WireError{"empty header frame (this protocol sends no delimiter)"};

  WireMessage message;
  if (!message.envelope.ParseFromArray(header.data(), static_cast<int>(header.size()))) {
    return WireError{"header frame (" + n(header.size()) + " bytes) is not a slabfarm.v1.Envelope"};
  }
  if (message.envelope.protocol_version() != kProtocolVersion) {
    return WireError{"protocol version " + std::to_string(message.envelope.protocol_version()) +
                     ", this build speaks " + std::to_string(kProtocolVersion)};
  }
  if (message.envelope.body_case() == v1::Envelope::BODY_NOT_SET) {
    return WireError{"envelope has no body (none set, or one this build does not know)"};
  }
  const size_t payloadFrames = frames.size() - 1;
  if (static_cast<size_t>(message.envelope.payload_size()) != payloadFrames) {
    return WireError{"envelope describes " + std::to_string(message.envelope.payload_size()) +
                     " payload frames, message has " + n(payloadFrames)};
  }
  for (size_t i = 0; i < payloadFrames; ++i) {
    const size_t actual = frames[i + 1].size();
    if (actual > limits.maxFrameBytes) {
      return WireError{"payload frame " + n(i) + ": " + n(actual) + " bytes, limit " +
                       n(limits.maxFrameBytes)};
    }
    const uint64_t described = message.envelope.payload(static_cast<int>(i)).size();
    if (described != actual) {
      return WireError{"payload frame " + n(i) + ": envelope says " + std::to_string(described) +
                       " bytes, frame has " + n(actual)};
    }
  }
  WireStatus layout = checkPayloadLayout(message.envelope);
  if (!layout.ok()) return layout.error();

  message.payload.reserve(payloadFrames);
  std::move(frames.begin() + 1, frames.end(), std::back_inserter(message.payload));
  frames.clear();
  return message;
}

std::string routingIdText(const std::string& routingId) {
  if (routingId.empty()) return "peer (no routing id)";
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text = "peer ";
  for (unsigned char c : routingId) {
    text += kHex[c >> 4];
    text += kHex[c & 15];
  }
  return text;
}

WireStatus configureSocket(zmq::socket_ref socket, const WireLimits& limits) {
  try {
    const size_t maxFrame = std::max(limits.maxFrameBytes, limits.maxHeaderBytes);
    socket.set(zmq::sockopt::maxmsgsize, static_cast<int64_t>(maxFrame));
    socket.set(zmq::sockopt::sndhwm, limits.highWaterMark);
    socket.set(zmq::sockopt::rcvhwm, limits.highWaterMark);
    socket.set(zmq::sockopt::linger, 0);
    if (isRouter(socket)) {
      socket.set(zmq::sockopt::router_mandatory, 1);
      socket.set(zmq::sockopt::router_handover, 1);
    }
  } catch (const zmq::error_t& e) {
    return WireError{std::string("socket options: ") + e.what()};
  }
  return wireOk();
}

WireStatus sendTo(zmq::socket_ref socket, const std::string& routingId, WireMessage&& message,
                  zmq::send_flags flags) {
  const std::string peer = routingId.empty() ? "send" : "send to " + routingIdText(routingId);
  describePayload(message.envelope, message.payload);
  WireStatus layout = checkPayloadLayout(message.envelope);
  if (!layout.ok()) return WireError{peer + ": not sent, " + layout.error().message};
  try {
    const bool router = isRouter(socket);
    if (router && routingId.empty()) return WireError{"send on a ROUTER socket needs a routing id"};
    if (!router && !routingId.empty()) {
      return WireError{peer + ": a routing id is only for ROUTER sockets"};
    }
    std::vector<zmq::message_t> frames = serialize(std::move(message));
    if (router) {
      // Multipart messages are atomic: if the routing frame is taken, the rest will be too.
      if (!socket.send(zmq::buffer(routingId), flags | zmq::send_flags::sndmore)) {
        return WireError{peer + ": would block (its queue is at the high-water mark)"};
      }
    }
    if (!zmq::send_multipart(socket, frames, flags)) {
      return WireError{peer + ": would block (no connected peer, or its queue is at the "
                              "high-water mark)"};
    }
  } catch (const zmq::error_t& e) {
    return WireError{peer + ": " + e.what()};
  }
  return wireOk();
}

WireStatus send(zmq::socket_ref socket, WireMessage&& message, zmq::send_flags flags) {
  return sendTo(socket, std::string(), std::move(message), flags);
}

std::optional<Received> recvFrom(zmq::socket_ref socket, const WireLimits& limits,
                                 zmq::recv_flags flags) {
  try {
    const bool router = isRouter(socket);
    zmq::message_t part;
    if (!socket.recv(part, flags)) return std::nullopt;  // EAGAIN: nothing, or ZMQ_RCVTIMEO
    Received received{std::string(), std::string(), WireError{""}};
    // The connection's metadata rides on the frames the peer sent: on a DEALER the first; a
    // ROUTER's routing frame is made by libzmq 4.3.4 without it, so there the next one.
    auto readUserId = [&received](zmq::message_t& frame) {
      if (const char* user = zmq_msg_gets(frame.handle(), "User-Id")) received.userId = user;
    };
    if (!router) readUserId(part);
    std::vector<zmq::message_t> frames;
    bool more = part.more();
    if (router) {
      received.routingId = part.to_string();
      if (!more) {  // libzmq always follows the identity with the sender's frames
        received.message = WireError{"routing frame without a message"};
        return received;
      }
    } else {
      frames.push_back(std::move(part));
    }
    // The rest of the parts are already here (delivery is atomic): read them all, keeping only
    // what the limits allow, so a refused message is consumed whole.
    size_t count = frames.size();
    size_t bytes = frames.empty() ? 0 : frames.front().size();
    while (more) {
      zmq::message_t next;
      if (!socket.recv(next, zmq::recv_flags::none)) break;
      more = next.more();
      if (count == 0 && router) readUserId(next);  // the first frame after the routing id
      ++count;
      bytes += next.size();
      if (count <= limits.maxFrames && bytes <= limits.maxTotalBytes) {
        frames.push_back(std::move(next));
      }
    }
    if (count > limits.maxFrames) {
      received.message = WireError{n(count) + " frames, limit " + n(limits.maxFrames)};
    } else if (bytes > limits.maxTotalBytes) {
      received.message =
          WireError{"message of " + n(bytes) + " bytes, limit " + n(limits.maxTotalBytes)};
    } else {
      received.message = decode(std::move(frames), limits);
    }
    return received;
  } catch (const zmq::error_t& e) {
    Received failed{std::string(), std::string(), WireError{std::string("receive: ") + e.what()}};
    failed.socketError = true;
    return failed;
  }
}

}  // namespace slabfarm::proto
