// StatusPoller: clients asking the master `status` back to back (each sends the next request as
// soon as the last reply came), timing every round trip, for the load test and the latency
// benchmark (docs/testing.md, "The load test"). Each client is its own DEALER with one request
// outstanding; one thread polls them all.
//
// Ownership: owns its ZeroMQ context, sockets and thread. Thread contract: construct and stop()
// on one thread; the sockets live on the poller's thread only.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace slabfarm::master::load {

// Percentiles of a set of round trips, in milliseconds (nearest rank).
struct LatencySummary {
  size_t count = 0;
  double p50 = 0, p99 = 0, max = 0;
};
LatencySummary summarize(std::vector<double> milliseconds);

struct StatusPollReport {
  std::vector<double> milliseconds;  // every answered request's round trip
  uint64_t unanswered = 0;           // requests given up after `giveUpAfter` (sent again)
  double threadCpuSeconds = 0;
};

class StatusPoller {
 public:
  // `clients` clients asking for `jobs` in turn (an empty id asks for every job).
  StatusPoller(const std::string& endpoint, int clients, std::vector<std::string> jobs,
               std::chrono::milliseconds giveUpAfter = std::chrono::milliseconds(5000));
  ~StatusPoller();
  StatusPoller(const StatusPoller&) = delete;
  StatusPoller& operator=(const StatusPoller&) = delete;

  StatusPollReport stop();

 private:
  struct Clients;
  std::unique_ptr<Clients> clients_;
  std::atomic<bool> stop_{false};
  StatusPollReport report_;
  std::thread thread_;
};

}  // namespace slabfarm::master::load
