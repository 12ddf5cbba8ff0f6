// FakeMaster: a ROUTER on tcp://127.0.0.1:<free port> answering a FarmClient from its own
// thread, for the client's tests. `handler` gets each well-formed message and returns the
// replies (their request_id is set to the request's unless the handler set one; kUnasked sends
// none, as the master's own events carry); every message
// is also kept in `received` (envelope and payload bytes).
// Thread contract: set `handler` before start(); read `received` through received().
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <zmq.hpp>

#include "slabfarm/proto/wire_codec.h"

namespace slabfarm::client::testing {

struct Recorded {
  v1::Envelope envelope;
  std::vector<std::string> payload;
};

inline constexpr uint64_t kUnasked = ~uint64_t{0};

class FakeMaster {
 public:
  using Handler = std::function<std::vector<proto::WireMessage>(const proto::WireMessage&)>;

  // `endpoint`: where to bind (a test restarting "the master" binds the first one's again).
  explicit FakeMaster(Handler handler, const std::string& endpoint = "tcp://127.0.0.1:*")
      : handler_(std::move(handler)) {
    proto::configureSocket(router_);
    router_.bind(endpoint);
    endpoint_ = router_.get(zmq::sockopt::last_endpoint);
    thread_ = std::thread([this] { loop(); });
  }
  ~FakeMaster() {
    stop_ = true;
    thread_.join();
  }
  const std::string& endpoint() const { return endpoint_; }
  std::vector<Recorded> received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

 private:
  void loop() {
    while (!stop_) {
      zmq::pollitem_t item{static_cast<void*>(router_), 0, ZMQ_POLLIN, 0};
      if (zmq::poll(&item, 1, std::chrono::milliseconds(20)) <= 0) continue;
      std::optional<proto::Received> r = proto::recvFrom(router_, {}, zmq::recv_flags::dontwait);
      if (!r || !r->message.ok()) continue;
      const proto::WireMessage& m = r->message.value();
      Recorded rec{m.envelope, {}};
      for (const zmq::message_t& f : m.payload) rec.payload.emplace_back(f.to_string());
      {
        std::lock_guard<std::mutex> lock(mutex_);
        received_.push_back(std::move(rec));
      }
      for (proto::WireMessage& reply : handler_(m)) {
        if (reply.envelope.request_id() == 0) reply.envelope.set_request_id(m.envelope.request_id());
        else if (reply.envelope.request_id() == kUnasked) reply.envelope.set_request_id(0);
        proto::sendTo(router_, r->routingId, std::move(reply));
      }
    }
  }

  Handler handler_;
  zmq::context_t context_{1};
  zmq::socket_t router_{context_, zmq::socket_type::router};
  std::string endpoint_;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::vector<Recorded> received_;
  std::thread thread_;
};

}  // namespace slabfarm::client::testing
