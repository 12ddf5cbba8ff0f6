// MasterServer (see master_server.h): binding, the poll loop, and the dispatch of each message
// to its handler (master_loop.h lists where each lives).
#include "master_server.h"

#include <cerrno>

#include "master_loop.h"
#include "submit_limits.h"

namespace slabfarm::master {
MasterServer::MasterServer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MasterServer::~MasterServer() = default;

Result<std::unique_ptr<MasterServer>> MasterServer::bind(MasterOptions options) {
  if (options.spool.empty()) return Status::invalidArgument("master: no spool folder");
  auto impl = std::make_unique<Impl>(std::move(options));
  // Keys first: a master refused on the network (bind_safety.h) touches nothing in its spool.
  if (Status st = impl->setUpKeys(); !st.isOk()) return st;
  if (Status st = impl->checkHttp(); !st.isOk()) return st;  // likewise for --http
  Result<ContentStore> store = ContentStore::open(impl->options.spool / "bundles", impl->options.limits.maxBundleBytes, ".bundle", "bundle");
  if (!store.ok()) return store.status();
  impl->bundles = std::move(store).value();
  Result<ContentStore> blobs = ContentStore::open(impl->options.spool / "blobs", impl->options.limits.maxBundleBytes, "", "blob");
  if (!blobs.ok()) return blobs.status();
  impl->blobs = std::move(blobs).value();
  Result<OutputRoots> roots = OutputRoots::open(
      impl->options.outputRoots.empty() ? std::vector<std::filesystem::path>{defaultOutputRoot(impl->options.spool)}
                                        : impl->options.outputRoots);
  if (!roots.ok()) return roots.status().withContext("master");
  impl->outputRoots = std::move(roots).value();
  std::error_code ignored;
  std::filesystem::remove_all(impl->planningFolder(), ignored);  // a crashed master's probe files
  Result<std::unique_ptr<JobJournal>> journal = JobJournal::open(impl->options.spool);
  if (!journal.ok()) return journal.status().withContext("master");
  impl->journal = std::move(journal).value();
  if (Status st = impl->resumeFromJournal(); !st.isOk()) return st.withContext("master");
  impl->journalWriter = std::make_unique<JournalWriter>(*impl->journal, impl->options.beforeJournalWrite);
  impl->limits = wireLimitsOf(impl->options.limits);
  if (proto::WireStatus st = proto::configureSocket(impl->socket, impl->limits); !st.ok())
    return Status::ioError("master: " + st.error().message);
  std::string address = impl->options.bind;
  if (address.size() > 2 && address.compare(address.size() - 2, 2, ":0") == 0) address.replace(address.size() - 1, 1, "*");
  try {
    impl->socket.bind(address);
    impl->endpoint = impl->socket.get(zmq::sockopt::last_endpoint);
  } catch (const zmq::error_t& e) {
    return Status::ioError("master: cannot bind " + impl->options.bind + ": " + e.what());
  }
  if (Status st = impl->startHttp(); !st.isOk()) return st;
  return std::unique_ptr<MasterServer>(new MasterServer(std::move(impl)));
}

std::string MasterServer::endpoint() const { return impl_->endpoint; }
std::string MasterServer::httpUrl() const { return impl_->http ? impl_->http->url() : std::string(); }

Status MasterServer::run(const std::atomic<bool>& stop) {
  Impl& m = *impl_;
  m.log("master listening on " + m.endpoint);
  while (!stop.load()) {
    zmq::pollitem_t items[] = {{m.socket.handle(), 0, ZMQ_POLLIN, 0}};
    // While frames are at the writer, a short poll picks up their ends within 5 ms (the writer
    // cannot wake a poll on a socket it may not touch).
    // Likewise for results at the intake, journal commits and cuts by cost being planned.
    const auto timeout = std::chrono::milliseconds(
        m.writer.pending() > 0 || m.intake.pending() > 0 || m.journalWriter->pending() > 0 || !m.planning.empty() ||
                m.lane.pending() > 0
            ? 5
            : 100);
    try {
      // A full intake: no message is read (backpressure, result_intake.h) until a result is back.
      if (m.intake.full()) m.intake.waitForFinished(timeout);
      else if (m.lane.full()) m.lane.waitForFinished(timeout);  // likewise for a full off-loop lane
      else zmq::poll(items, 1, timeout);
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) continue;
      m.stopAll();
      return Status::ioError(std::string("master: poll: ") + e.what());
    }
    if (Status st = m.drainMessages(); !st.isOk()) {  // then tend the schedule
      m.stopAll();
      return st;
    }
    m.lane.drain();  // clients' steps done off the loop: replies, submits checked, archives packed
    m.drainPlans();  // jobs whose cut by cost is done: booked, their clients told the id
    m.scheduler.tick();
    m.drainIntake();  // results decoded and spooled: booked
    m.journalWriter->drain();  // changes committed: replies, held work requests, "wrote"
    m.drainWrites();  // frames written: frameWritten / frameFailed, perhaps the job's end
    // Events may lead to more events (a cancel's slab cancels, a job's end): until none are left.
    for (int round = 0; round < 4; ++round) m.processEvents();
    m.sendAssignments();
    m.heartbeats();
    m.publishSnapshot();  // for the HTTP side, at most every options.snapshotEvery
  }
  m.stopAll();
  return Status::ok();
}

// The end of run(): results not booked yet were never acknowledged (dropped), nor were the
// clients' steps on the lane (the one running finishes; its answer is dropped); the write in
// flight finishes; every journal change handed over commits, and what follows each runs (the
// jobs those last writes ended; their ends are written on this thread now).
void MasterServer::Impl::stopAll() {
  intake.stop();
  lane.stop();
  stopWrites();
  journalWriter->stop();
  journalWriter->drain();
  processEvents();
  journalWriter->drain();
}

Status MasterServer::Impl::drainMessages() {
  for (int n = 0; n < 256 && !intake.full() && !lane.full(); ++n) {
    std::optional<proto::Received> r = proto::recvFrom(socket, limits, zmq::recv_flags::dontwait);
    if (!r) break;
    if (r->socketError) return Status::ioError("master: " + r->message.error().message);
    if (!r->message.ok()) {
      log("dropped a message from " + proto::routingIdText(r->routingId) + ": " + r->message.error().message);
      continue;
    }
    const uint64_t bytes = messageBytes(r->message.value()) + r->routingId.size();
    counters.wire += bytes;
    counters.received += bytes;
    if (!admit(r->routingId, r->userId, r->message.value().envelope)) continue;  // refused: answered
    handle(r->routingId, std::move(r->message).value());
  }
  return Status::ok();
}

void MasterServer::Impl::handle(const std::string& route, proto::WireMessage&& m) {
  const v1::Envelope& e = m.envelope;
  const uint64_t request = e.request_id();
  switch (e.body_case()) {
    // Workers.
    case v1::Envelope::kHello: onHello(route, e.hello()); return;
    case v1::Envelope::kWorkRequest: onWorkRequest(route, e.work_request().credits()); return;
    case v1::Envelope::kHeartbeat: onHeartbeat(route); return;
    case v1::Envelope::kResult: onResultFrom(route, std::move(m)); return;
    case v1::Envelope::kBundleRequest:
      onHeartbeat(route);
      onBundleRequest(route, e.bundle_request(), request);
      return;
    case v1::Envelope::kBlobRequest:
      onHeartbeat(route);
      onBlobRequest(route, e.blob_request(), request);
      return;
    // Clients.
    case v1::Envelope::kBundleChunk: onBundleChunk(route, std::move(m)); return;
    case v1::Envelope::kBundleOffer: onBundleOffer(route, std::move(m)); return;
    case v1::Envelope::kBlobChunk: onBlobChunk(route, std::move(m)); return;
    case v1::Envelope::kSubmit: onSubmit(route, e.submit(), request); return;
    case v1::Envelope::kStatusRequest: replyStatus(route, e.status_request().job_id(), request); return;
    case v1::Envelope::kJobCancel: onJobCancel(route, e.job_cancel().job_id(), request); return;
    case v1::Envelope::kListWorkers: replyWorkers(route, request); return;
    case v1::Envelope::kWatch: onWatch(route, e.watch().job_id(), request); return;
    case v1::Envelope::kError:
      log("error from " + proto::routingIdText(route) + ": " + firstLine(e.error().message()));
      return;
    default:
      log("message " + std::to_string(int(e.body_case())) + " from " + proto::routingIdText(route) +
          " is not one a master takes: dropped");
      return;
  }
}

}  // namespace slabfarm::master
