// The master's HTTP side over real sockets: the snapshot follows the loop (a worker's hello
// shows up in /api/v1/workers within a snapshot period or so), the loop keeps answering
// ZeroMQ requests within bounds while HTTP clients hammer every endpoint, and a non-loopback
// --http without a token is refused at bind() before the spool is touched.
#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

#include "held_hooks.h"
#include "running_master.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

std::pair<std::string, int> hostPort(const std::string& url) {  // "http://127.0.0.1:41234"
  const size_t colon = url.rfind(':');
  return {url.substr(7, colon - 7), std::stoi(url.substr(colon + 1))};
}

TEST(MasterHttp, TheWorkersPageFollowsTheLoop) {
  const fs::path dir = scratch("http_follows");
  RunningMaster master(dir / "spool", [](MasterOptions& o) { o.http = "127.0.0.1:0"; });
  ASSERT_EQ(master.httpUrl().rfind("http://127.0.0.1:", 0), 0u) << master.httpUrl();
  auto [host, port] = hostPort(master.httpUrl());
  httplib::Client http(host, port);
  auto before = http.Get("/api/v1/workers");
  ASSERT_TRUE(before) << "no answer from " << master.httpUrl();
  EXPECT_EQ(before->status, 200);
  EXPECT_EQ(json::parse(before->body)["workers"].size(), 0u);
  Peer worker(master.endpoint(), "worker");
  proto::WireMessage hello;
  hello.envelope.mutable_hello()->set_worker_id("w-http");
  hello.envelope.mutable_hello()->set_threads(3);
  hello.envelope.mutable_hello()->set_isa("sse4.2");
  worker.send(std::move(hello));
  json workers;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < 5s) {
    auto r = http.Get("/api/v1/workers");
    ASSERT_TRUE(r);
    workers = json::parse(r->body)["workers"];
    if (!workers.empty()) break;
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(workers.size(), 1u) << "the hello never reached the snapshot";
  EXPECT_EQ(workers[0]["id"], "w-http");
  EXPECT_EQ(workers[0]["threads"], 3);
  EXPECT_EQ(workers[0]["isa"], "sse4.2");
  EXPECT_EQ(workers[0]["alive"], true);
  EXPECT_TRUE(workers[0]["slab"].is_null());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s) << "published at most every 200 ms";
  auto metrics = http.Get("/metrics");
  ASSERT_TRUE(metrics);
  EXPECT_NE(metrics->body.find("slabfarm_workers_alive 1\n"), std::string::npos) << metrics->body;
}

TEST(MasterHttp, TheLoopKeepsAnsweringWhileHttpClientsHammerIt) {
  const fs::path dir = scratch("http_hammer");
  RunningMaster master(dir / "spool", [](MasterOptions& o) {
    o.http = "127.0.0.1:0";
    o.snapshotEvery = 10ms;  // the loop publishes as often as it can: its share of the cost too
  });
  auto [host, port] = hostPort(master.httpUrl());
  std::atomic<bool> stop{false};
  std::atomic<int> answered{0}, failed{0};
  std::vector<std::thread> hammers;
  for (int t = 0; t < 4; ++t)
    hammers.emplace_back([&, t, host = host, port = port] {
      httplib::Client http(host, port);
      const char* paths[] = {"/metrics", "/api/v1/jobs", "/api/v1/workers", "/api/v1/status", "/api/v1/jobs/j1"};
      for (int i = 0; !stop.load(); ++i) {
        auto r = http.Get(paths[(i + t) % 5]);
        (r && (r->status == 200 || r->status == 404) ? answered : failed)++;
      }
    });
  Peer client(master.endpoint(), "client");
  client.socket.set(zmq::sockopt::rcvtimeo, 2000);
  std::chrono::milliseconds longest{0};
  for (int i = 0; i < 40; ++i) {
    proto::WireMessage ask;
    ask.envelope.mutable_status_request();
    const auto t = roundTrip(client, std::move(ask), v1::Envelope::kStatus);
    ASSERT_GE(t.count(), 0) << "no status reply while HTTP clients hammer the master";
    longest = std::max(longest, t);
    std::this_thread::sleep_for(10ms);
  }
  stop = true;
  for (std::thread& h : hammers) h.join();
  EXPECT_GT(answered.load(), 40) << "the hammer did not hammer";
  EXPECT_EQ(failed.load(), 0);
  // The loop never waits for an HTTP thread; on a busy 2-core machine the threads only compete
  // for the CPU, so the bound is loose (a deaf loop would not answer at all).
  EXPECT_LE(longest, 1000ms);
  std::printf("status round trips while hammered: longest %lld ms of 40; HTTP answers %d\n",
              static_cast<long long>(longest.count()), answered.load());
}

TEST(MasterHttp, AnHttpAddressOffLoopbackNeedsAToken) {
  const fs::path dir = scratch("http_refused");
  MasterOptions o;
  o.bind = "tcp://127.0.0.1:0";
  o.spool = dir / "spool";
  o.http = "0.0.0.0:0";
  auto m = MasterServer::bind(o);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.status().message().find("--http-token"), std::string::npos) << m.status().message();
  EXPECT_FALSE(fs::exists(dir / "spool")) << "refused before the spool is touched";
  o.httpToken = dir / "no-such-token";
  auto missing = MasterServer::bind(o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no-such-token"), std::string::npos) << missing.status().message();
}

}  // namespace
}  // namespace slabfarm::master
