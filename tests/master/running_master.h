// Test support for the master's socket tests: a scratch folder per test, a MasterServer on a
// free loopback port served by a thread for the test's life, and a DEALER peer (a client or a
// fake worker) with a receive timeout.
// Thread contract: used from the test's thread; the master runs on its own.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "master_server.h"
#include "slabfarm/proto/wire_codec.h"

namespace slabfarm::master {

inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / ("master_server_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The master on a free loopback port, served by a thread until the test ends.
class RunningMaster {
 public:
  explicit RunningMaster(const std::filesystem::path& spool, const std::function<void(MasterOptions&)>& adjust = {}) {
    MasterOptions o;
    o.bind = "tcp://127.0.0.1:0";
    o.spool = spool;
    o.outputRoots = {spool.parent_path()};  // the test's scratch folder: its outputs go beside the spool
    o.defaultSlabRows = 5;
    if (adjust) adjust(o);
    auto m = MasterServer::bind(o);
    EXPECT_TRUE(m.ok()) << m.status().message();
    server_ = std::move(m).value();
    thread_ = std::thread([this] { status_ = server_->run(stop_); });
  }
  ~RunningMaster() {
    stop_ = true;
    thread_.join();
  }
  std::string endpoint() const { return server_->endpoint(); }
  std::string httpUrl() const { return server_->httpUrl(); }
  Status status() const { return status_; }

 private:
  std::unique_ptr<MasterServer> server_;
  std::atomic<bool> stop_{false};
  Status status_;
  std::thread thread_;
};

// A DEALER peer (client or fake worker) with a receive timeout.
struct Peer {
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::dealer};
  Peer(const std::string& endpoint, const std::string& id) {
    EXPECT_TRUE(proto::configureSocket(socket).ok());
    socket.set(zmq::sockopt::routing_id, id);
    socket.set(zmq::sockopt::rcvtimeo, 10000);
    socket.connect(endpoint);
  }
  void send(proto::WireMessage&& m) {
    proto::WireStatus st = proto::send(socket, std::move(m), zmq::send_flags::none);
    EXPECT_TRUE(st.ok()) << st.error().message;
  }
  // The next message whose body is `body` (others, e.g. heartbeats, are skipped).
  std::optional<proto::WireMessage> next(v1::Envelope::BodyCase body) {
    for (int i = 0; i < 200; ++i) {
      std::optional<proto::Received> r = proto::recvFrom(socket);
      if (!r) return std::nullopt;
      if (!r->message.ok()) continue;
      if (r->message.value().envelope.body_case() == body) return std::move(r->message).value();
    }
    return std::nullopt;
  }
};

}  // namespace slabfarm::master
