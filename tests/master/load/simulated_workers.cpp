// SimulatedWorkers (simulated_workers.h).
#include "simulated_workers.h"

#include <algorithm>
#include <deque>
#include <random>
#include <vector>

#include <zmq.hpp>

#include "slabfarm/slab_result_wire.h"
#include "thread_cpu_time.h"

namespace slabfarm::master::load {
namespace {

using Clock = std::chrono::steady_clock;

struct PendingSlab {
  Clock::time_point due;
  v1::SlabAssignment assignment;
};

struct Worker {
  std::string id;
  std::unique_ptr<zmq::socket_t> socket;
  std::deque<PendingSlab> pending;  // one at a time (max_slabs_in_flight 1), kept general
  Clock::time_point nextHeartbeat;
  Clock::time_point lastHeard;
  std::chrono::milliseconds longestSilence{0};
};

}  // namespace

struct SimulatedWorkers::Simulation {
  const SlabReplay& replay;
  SimulatedWorkerOptions options;
  zmq::context_t context{1};
  std::vector<Worker> workers;
  std::mt19937 random;
  SimulatedWorkerReport report;

  Simulation(const SlabReplay& r, SimulatedWorkerOptions o) : replay(r), options(o), random(o.seed) {}

  void send(Worker& w, proto::WireMessage&& m) {
    // Blocking: a DEALER blocks only while not yet connected or at its high-water mark.
    if (!proto::send(*w.socket, std::move(m), zmq::send_flags::none).ok()) ++report.sendFailures;
  }
  void askForWork(Worker& w) {
    proto::WireMessage ask;
    ask.envelope.mutable_work_request()->set_credits(1);
    send(w, std::move(ask));
  }
  void hello(Worker& w) {
    proto::WireMessage m;
    m.envelope.mutable_hello()->set_worker_id(w.id);
    m.envelope.mutable_hello()->set_threads(1);
    m.envelope.mutable_hello()->set_max_slabs_in_flight(1);
    send(w, std::move(m));
    askForWork(w);
  }
  Clock::duration renderTime() {
    std::uniform_real_distribution<double> spread(0.75, 1.25);
    return std::chrono::duration_cast<Clock::duration>(options.renderTime * spread(random));
  }

  void receive(Worker& w, Clock::time_point now) {
    while (std::optional<proto::Received> r = proto::recvFrom(*w.socket, {}, zmq::recv_flags::dontwait)) {
      if (!r->message.ok()) continue;
      w.longestSilence = std::max(w.longestSilence, std::chrono::duration_cast<std::chrono::milliseconds>(now - w.lastHeard));
      w.lastHeard = now;
      const v1::Envelope& e = r->message.value().envelope;
      switch (e.body_case()) {
        case v1::Envelope::kAssignment:
          ++report.assignments;
          w.pending.push_back({now + renderTime(), e.assignment()});
          break;
        case v1::Envelope::kHeartbeat:
          ++report.masterHeartbeats;
          break;
        case v1::Envelope::kCancel: {
          ++report.cancels;
          const v1::Cancel& c = e.cancel();
          std::erase_if(w.pending, [&](const PendingSlab& p) {
            return p.assignment.job_id() == c.job_id() && p.assignment.frame() == c.frame() &&
                   p.assignment.slab_index() == c.slab_index();
          });
          break;
        }
        default:
          break;
      }
    }
  }

  // Sends what is due; returns when the next thing is due.
  Clock::time_point act(Worker& w, Clock::time_point now) {
    while (!w.pending.empty() && w.pending.front().due <= now) {
      std::optional<proto::WireMessage> result = replay.answer(w.pending.front().assignment);
      if (result) {
        send(w, std::move(*result));
        ++report.results;
      } else {
        ++report.unanswerable;
        send(w, encodeSlabFailure(w.pending.front().assignment, "the load test's replay has no such slab", false));
      }
      w.pending.pop_front();
      askForWork(w);
    }
    if (w.nextHeartbeat <= now) {
      proto::WireMessage beat;
      beat.envelope.mutable_heartbeat()->set_worker_id(w.id);
      send(w, std::move(beat));
      w.nextHeartbeat += options.heartbeat;
    }
    Clock::time_point next = w.nextHeartbeat;
    if (!w.pending.empty()) next = std::min(next, w.pending.front().due);
    return next;
  }

  void run(const std::atomic<bool>& stop) {
    std::vector<zmq::pollitem_t> items;
    for (Worker& w : workers) items.push_back({w.socket->handle(), 0, ZMQ_POLLIN, 0});
    Clock::time_point next = Clock::now();
    while (!stop.load()) {
      const auto wait = std::clamp(std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()),
                                   std::chrono::milliseconds(0), std::chrono::milliseconds(20));
      zmq::poll(items, wait);
      const Clock::time_point now = Clock::now();
      next = now + std::chrono::milliseconds(20);
      for (size_t i = 0; i < workers.size(); ++i) {
        if (items[i].revents & ZMQ_POLLIN) receive(workers[i], now);
        next = std::min(next, act(workers[i], now));
      }
    }
    const Clock::time_point end = Clock::now();
    for (Worker& w : workers) {
      w.longestSilence = std::max(w.longestSilence, std::chrono::duration_cast<std::chrono::milliseconds>(end - w.lastHeard));
      report.longestMasterSilence = std::max(report.longestMasterSilence, w.longestSilence);
      if (w.longestSilence > std::chrono::milliseconds(3000)) ++report.workersSilencedPast3s;
    }
  }
};

SimulatedWorkers::SimulatedWorkers(const std::string& endpoint, const SlabReplay& replay, SimulatedWorkerOptions options)
    : simulation_(std::make_unique<Simulation>(replay, options)) {
  Simulation& s = *simulation_;
  const Clock::time_point start = Clock::now();
  for (int i = 0; i < options.count; ++i) {
    Worker w;
    w.id = "load-w" + std::to_string(i);
    w.socket = std::make_unique<zmq::socket_t>(s.context, zmq::socket_type::dealer);
    (void)proto::configureSocket(*w.socket);
    w.socket->set(zmq::sockopt::routing_id, w.id);
    w.socket->connect(endpoint);
    // Heartbeats staggered over one interval, as workers started at different times send them.
    w.nextHeartbeat = start + options.heartbeat * i / std::max(options.count, 1);
    s.workers.push_back(std::move(w));
  }
  thread_ = std::thread([this] {
    Simulation& sim = *simulation_;
    const double cpu0 = threadCpuSeconds();
    for (Worker& w : sim.workers) {
      sim.hello(w);
      w.lastHeard = Clock::now();
    }
    sim.run(stop_);
    sim.report.threadCpuSeconds = threadCpuSeconds() - cpu0;
  });
}

SimulatedWorkers::~SimulatedWorkers() { (void)stop(); }

SimulatedWorkerReport SimulatedWorkers::stop() {
  if (thread_.joinable()) {
    stop_ = true;
    thread_.join();
    report_ = simulation_->report;
  }
  return report_;
}

}  // namespace slabfarm::master::load
