// bench_status_client: one connected client timing each `status` request (docs/benchmarks.md,
// "The master while it writes a huge frame"). `slabfarm status` pays 0.4-0.6 s of process
// start-up per call, which hides the master's own answer time; this client connects once
// (FarmClient, the client library) and asks back to back, so each time is one round trip.
// Prints one JSON object per request on stdout:
//   {"t": 1.234, "ms": 0.41, "state": "running", "slabs_done": 12, "slabs_total": 90}
// ("t": seconds since the start; "error" instead of the state when the request failed).
//
//   build/bin/bench_status_client --master tcp://127.0.0.1:7450 --job j1      (until j1 ends)
//   build/bin/bench_status_client --master tcp://127.0.0.1:7450 --count 200   (any job's list)
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "farm_client.h"

int main(int argc, char** argv) {
  using namespace slabfarm::client;
  using Clock = std::chrono::steady_clock;
  CLI::App app{"Times status requests over one connection to a slabfarm master"};
  std::string endpoint = kDefaultMasterEndpoint, job;
  int count = 0, pauseMs = 0, timeoutS = 120;
  app.add_option("--master", endpoint, "the master's endpoint");
  app.add_option("--job", job, "the job to ask about; with no --count, until it is done, failed or cancelled");
  app.add_option("--count", count, "requests to send (0: until the job ends)")->check(CLI::Range(0, 10000000));
  app.add_option("--pause-ms", pauseMs, "pause between an answer and the next request")->check(CLI::Range(0, 60000));
  app.add_option("--timeout", timeoutS, "seconds a request may wait for its answer")->check(CLI::Range(1, 3600));
  CLI11_PARSE(app, argc, argv);
  if (count == 0 && job.empty()) {
    std::fprintf(stderr, "bench_status_client: give --job, --count or both\n");
    return 2;
  }
  slabfarm::Result<FarmClient> client = FarmClient::connect(endpoint, std::chrono::seconds(timeoutS));
  if (!client.ok()) {
    std::fprintf(stderr, "bench_status_client: %s\n", client.status().message().c_str());
    return 1;
  }
  // One untimed request first: ZeroMQ connects in the background, and the connection's set-up
  // (tens of ms) is not an answer time.
  (void)client.value().status(job);
  const Clock::time_point start = Clock::now();
  for (int i = 0; count == 0 || i < count; ++i) {
    const Clock::time_point t0 = Clock::now();
    slabfarm::Result<std::vector<FarmJobStatus>> s = client.value().status(job);
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    const double t = std::chrono::duration<double>(t0 - start).count();
    if (!s.ok()) {
      std::printf("{\"t\": %.4f, \"ms\": %.3f, \"error\": \"request failed\"}\n", t, ms);
      std::fflush(stdout);
      std::fprintf(stderr, "bench_status_client: %s\n", s.status().message().c_str());
      continue;
    }
    bool final = false;
    if (s.value().size() == 1 && !job.empty()) {
      const FarmJobStatus& j = s.value()[0];
      std::printf("{\"t\": %.4f, \"ms\": %.3f, \"state\": \"%s\", \"slabs_done\": %llu, \"slabs_total\": %llu}\n", t, ms,
                  jobStateName(j.state), (unsigned long long)j.slabsDone, (unsigned long long)j.slabsTotal);
      final = jobStateIsFinal(j.state);
    } else {
      std::printf("{\"t\": %.4f, \"ms\": %.3f, \"jobs\": %zu}\n", t, ms, s.value().size());
    }
    std::fflush(stdout);
    if (final && count == 0) break;
    if (pauseMs > 0) std::this_thread::sleep_for(std::chrono::milliseconds(pauseMs));
  }
  return 0;
}
