// StatusPoller (status_poller.h).
#include "status_poller.h"

#include <algorithm>
#include <cmath>

#include <zmq.hpp>

#include "thread_cpu_time.h"

#include "slabfarm/proto/wire_codec.h"

namespace slabfarm::master::load {
namespace {

using Clock = std::chrono::steady_clock;

struct Client {
  std::unique_ptr<zmq::socket_t> socket;
  uint64_t request = 0;  // the one outstanding
  Clock::time_point sent;
  size_t nextJob = 0;
};

}  // namespace

LatencySummary summarize(std::vector<double> ms) {
  LatencySummary s;
  s.count = ms.size();
  if (ms.empty()) return s;
  std::sort(ms.begin(), ms.end());
  auto rank = [&](double p) { return ms[std::min(ms.size() - 1, size_t(std::ceil(p * double(ms.size()))) - 1)]; };
  s.p50 = rank(0.50);
  s.p99 = rank(0.99);
  s.max = ms.back();
  return s;
}

struct StatusPoller::Clients {
  zmq::context_t context{1};
  std::vector<Client> clients;
  std::vector<std::string> jobs;
  std::chrono::milliseconds giveUpAfter;
  uint64_t nextRequest = 1;
  StatusPollReport report;

  void ask(Client& c) {
    proto::WireMessage m;
    c.request = nextRequest++;
    m.envelope.set_request_id(c.request);
    m.envelope.mutable_status_request()->set_job_id(jobs.empty() ? std::string() : jobs[c.nextJob++ % jobs.size()]);
    c.sent = Clock::now();
    (void)proto::send(*c.socket, std::move(m), zmq::send_flags::none);
  }

  void run(const std::atomic<bool>& stop) {
    std::vector<zmq::pollitem_t> items;
    for (Client& c : clients) {
      items.push_back({c.socket->handle(), 0, ZMQ_POLLIN, 0});
      ask(c);
    }
    while (!stop.load()) {
      zmq::poll(items, std::chrono::milliseconds(20));
      for (size_t i = 0; i < clients.size(); ++i) {
        Client& c = clients[i];
        if (items[i].revents & ZMQ_POLLIN) {
          while (std::optional<proto::Received> r = proto::recvFrom(*c.socket, {}, zmq::recv_flags::dontwait)) {
            if (!r->message.ok() || r->message.value().envelope.request_id() != c.request) continue;
            report.milliseconds.push_back(std::chrono::duration<double, std::milli>(Clock::now() - c.sent).count());
            ask(c);
          }
        }
        if (Clock::now() - c.sent > giveUpAfter) {
          ++report.unanswered;
          ask(c);
        }
      }
    }
  }
};

StatusPoller::StatusPoller(const std::string& endpoint, int clients, std::vector<std::string> jobs,
                           std::chrono::milliseconds giveUpAfter)
    : clients_(std::make_unique<Clients>()) {
  clients_->jobs = std::move(jobs);
  clients_->giveUpAfter = giveUpAfter;
  for (int i = 0; i < clients; ++i) {
    Client c;
    c.socket = std::make_unique<zmq::socket_t>(clients_->context, zmq::socket_type::dealer);
    (void)proto::configureSocket(*c.socket);
    c.socket->connect(endpoint);
    c.nextJob = size_t(i);
    clients_->clients.push_back(std::move(c));
  }
  thread_ = std::thread([this] {
    const double cpu0 = threadCpuSeconds();
    clients_->run(stop_);
    clients_->report.threadCpuSeconds = threadCpuSeconds() - cpu0;
  });
}

StatusPoller::~StatusPoller() { (void)stop(); }

StatusPollReport StatusPoller::stop() {
  if (thread_.joinable()) {
    stop_ = true;
    thread_.join();
    report_ = std::move(clients_->report);
  }
  return report_;
}

}  // namespace slabfarm::master::load
