// The socket helpers on real sockets (loopback tcp and inproc only): a ROUTER/DEALER pair
// exchanging 10 MB payload frames, ROUTER errors instead of silent drops, ZMQ_MAXMSGSIZE
// dropping an oversized message while the peer stays usable, refused messages consumed whole,
// and a terminated context reported as a socket error. Every receive has a timeout.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <zmq_addon.hpp>

#include "slabfarm/proto/wire_codec.h"
#include "wire_samples.h"

namespace slabfarm::proto {
namespace {

using testing::isPatternFrame;
using testing::sampleBundleChunk;

constexpr int kTimeoutMs = 5000;

struct Pair {
  zmq::context_t context;
  zmq::socket_t router{context, zmq::socket_type::router};
  zmq::socket_t dealer{context, zmq::socket_type::dealer};

  // routerLimits apply to the ROUTER (the master's side), dealerLimits to the DEALER.
  explicit Pair(const std::string& transport, const WireLimits& routerLimits = {},
                const WireLimits& dealerLimits = {}) {
    EXPECT_TRUE(configureSocket(router, routerLimits).ok());
    EXPECT_TRUE(configureSocket(dealer, dealerLimits).ok());
    router.set(zmq::sockopt::rcvtimeo, kTimeoutMs);
    dealer.set(zmq::sockopt::rcvtimeo, kTimeoutMs);
    router.set(zmq::sockopt::sndtimeo, kTimeoutMs);
    dealer.set(zmq::sockopt::sndtimeo, kTimeoutMs);
    if (transport == "tcp") {
      router.bind("tcp://127.0.0.1:*");
      dealer.connect(router.get(zmq::sockopt::last_endpoint));
    } else {
      router.bind("inproc://wire-socket-test");
      dealer.connect("inproc://wire-socket-test");
    }
  }
};

WireMessage heartbeat(uint64_t requestId) {
  WireMessage m;
  m.envelope.set_request_id(requestId);
  m.envelope.mutable_heartbeat()->set_worker_id("w1");
  return m;
}

// A result with one channel of 10 rows of 1 MB: a 10 MB LAYER_ROWS frame.
WireMessage tenMegabyteResult() {
  WireMessage m;
  v1::SlabResultHeader* r = m.envelope.mutable_result();
  r->set_job_id("job-1");
  r->set_ok(true);
  v1::EncodedChannel* channel = r->add_layers()->add_channels();
  for (int y = 0; y < 10; ++y) channel->add_row_lengths(1u << 20);
  m.payload.push_back(testing::patternFrame(size_t{10} << 20, 3));
  return m;
}

TEST(WireSocket, RouterAndDealerExchangeTenMegabyteFrames) {
  Pair pair("tcp");
  ASSERT_TRUE(send(pair.dealer, tenMegabyteResult()).ok());

  std::optional<Received> atRouter = recvFrom(pair.router);
  ASSERT_TRUE(atRouter.has_value()) << "nothing within the timeout";
  ASSERT_TRUE(atRouter->message.ok()) << atRouter->message.error().message;
  EXPECT_FALSE(atRouter->routingId.empty());
  const WireMessage& result = atRouter->message.value();
  ASSERT_TRUE(result.envelope.has_result());
  ASSERT_EQ(result.payload.size(), 1u);
  EXPECT_EQ(result.payload[0].size(), size_t{10} << 20);
  EXPECT_TRUE(isPatternFrame(result.payload[0], 3));

  WireMessage reply = sampleBundleChunk(size_t{10} << 20, 0, size_t{10} << 20);
  reply.envelope.set_request_id(77);
  ASSERT_TRUE(sendTo(pair.router, atRouter->routingId, std::move(reply)).ok());
  std::optional<Received> atDealer = recvFrom(pair.dealer);
  ASSERT_TRUE(atDealer.has_value()) << "nothing within the timeout";
  ASSERT_TRUE(atDealer->message.ok()) << atDealer->message.error().message;
  EXPECT_TRUE(atDealer->routingId.empty());
  EXPECT_EQ(atDealer->message.value().envelope.request_id(), 77u);
  ASSERT_EQ(atDealer->message.value().payload.size(), 1u);
  EXPECT_TRUE(isPatternFrame(atDealer->message.value().payload[0], 0));
}

TEST(WireSocket, RouterReportsAnUnknownPeerAndAMissingRoutingId) {
  Pair pair("inproc");
  WireStatus unknown = sendTo(pair.router, std::string("\x01\x02", 2), heartbeat(1));
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().message.rfind("send to peer 0102: ", 0), 0u) << unknown.error().message;
  WireStatus noId = send(pair.router, heartbeat(1));
  ASSERT_FALSE(noId.ok());
  EXPECT_EQ(noId.error().message, "send on a ROUTER socket needs a routing id");
  WireStatus idOnDealer = sendTo(pair.dealer, "x", heartbeat(1));
  ASSERT_FALSE(idOnDealer.ok());
  EXPECT_EQ(idOnDealer.error().message, "send to peer 78: a routing id is only for ROUTER sockets");
}

TEST(WireSocket, SendRefusesAMessageItsPeerWouldRefuse) {
  Pair pair("inproc");
  WireMessage m = tenMegabyteResult();
  m.payload.clear();  // the header announces a channel whose rows are missing
  WireStatus status = send(pair.dealer, std::move(m));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            "send: not sent, result carries 1 payload frames, the envelope describes 0");
  EXPECT_FALSE(recvFrom(pair.router, {}, zmq::recv_flags::dontwait).has_value());
}

TEST(WireSocket, MaxMsgSizeDropsAnOversizedMessageAndThePeerStaysUsable) {
  WireLimits routerLimits;
  routerLimits.maxFrameBytes = size_t{1} << 20;
  Pair pair("tcp", routerLimits);
  ASSERT_TRUE(send(pair.dealer, sampleBundleChunk(size_t{2} << 20, 0, size_t{2} << 20)).ok());

  // libzmq closes the connection that carried the 2 MB frame; the DEALER reconnects on its
  // own. Heartbeats sent into the dying connection are lost with it, so keep sending until
  // one arrives; the oversized chunk must never arrive.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::optional<Received> got;
  for (uint64_t id = 1; !got && std::chrono::steady_clock::now() < deadline; ++id) {
    ASSERT_TRUE(send(pair.dealer, heartbeat(id)).ok());
    got = recvFrom(pair.router, {}, zmq::recv_flags::dontwait);
    if (!got) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      got = recvFrom(pair.router, {}, zmq::recv_flags::dontwait);
    }
  }
  ASSERT_TRUE(got.has_value()) << "no message got through after the oversized one";
  ASSERT_TRUE(got->message.ok()) << got->message.error().message;
  EXPECT_TRUE(got->message.value().envelope.has_heartbeat()) << "the oversized chunk arrived";

  // Both directions work on the new connection.
  ASSERT_TRUE(sendTo(pair.router, got->routingId, heartbeat(500)).ok());
  std::optional<Received> back;
  for (int i = 0; i < 200 && !back; ++i) {  // skip any other heartbeats still queued
    std::optional<Received> r = recvFrom(pair.dealer);
    ASSERT_TRUE(r.has_value());
    ASSERT_TRUE(r->message.ok()) << r->message.error().message;
    if (r->message.value().envelope.request_id() == 500) back = std::move(r);
  }
  EXPECT_TRUE(back.has_value());
}

TEST(WireSocket, ARefusedMessageIsConsumedWhole) {
  WireLimits routerLimits;
  routerLimits.maxFrames = 4;
  Pair pair("inproc", routerLimits);
  std::vector<zmq::message_t> tooMany;
  for (int i = 0; i < 10; ++i) tooMany.emplace_back(std::string("frame"));
  ASSERT_TRUE(zmq::send_multipart(pair.dealer, tooMany));
  ASSERT_TRUE(send(pair.dealer, heartbeat(9)).ok());

  std::optional<Received> first = recvFrom(pair.router, routerLimits);
  ASSERT_TRUE(first.has_value());
  ASSERT_FALSE(first->message.ok());
  EXPECT_EQ(first->message.error().message, "10 frames, limit 4");
  EXPECT_FALSE(first->routingId.empty());  // the caller can still name the peer in its log
  EXPECT_FALSE(first->socketError);

  std::optional<Received> second = recvFrom(pair.router, routerLimits);
  ASSERT_TRUE(second.has_value());
  ASSERT_TRUE(second->message.ok()) << second->message.error().message;
  EXPECT_EQ(second->message.value().envelope.request_id(), 9u);
  EXPECT_EQ(second->routingId, first->routingId);
}

TEST(WireSocket, NothingWaitingIsNotAnError) {
  Pair pair("inproc");
  EXPECT_FALSE(recvFrom(pair.router, {}, zmq::recv_flags::dontwait).has_value());
  pair.dealer.set(zmq::sockopt::rcvtimeo, 20);
  EXPECT_FALSE(recvFrom(pair.dealer).has_value());
}

TEST(WireSocket, SendingWithNowhereToGoWouldBlock) {
  zmq::context_t context;
  zmq::socket_t lonely(context, zmq::socket_type::dealer);
  ASSERT_TRUE(configureSocket(lonely).ok());
  WireStatus status = send(lonely, heartbeat(1));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().message,
            "send: would block (no connected peer, or its queue is at the high-water mark)");
}

TEST(WireSocket, ATerminatedContextIsASocketError) {
  Pair pair("inproc");
  pair.context.shutdown();
  std::optional<Received> r = recvFrom(pair.router);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->socketError);
  ASSERT_FALSE(r->message.ok());
  EXPECT_EQ(r->message.error().message.rfind("receive: ", 0), 0u) << r->message.error().message;
}

}  // namespace
}  // namespace slabfarm::proto
