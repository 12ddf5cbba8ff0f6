// MasterServer::Impl: the master's socket loop (master_server.h) — its state and a handler per
// message, by file: the loop and the dispatch of each message (master_server.cpp); workers:
// hello, work requests, heartbeats, results, assignments (master_workers.cpp); scene bundles
// served and uploaded, as archives or manifests and blobs (master_bundles.cpp); jobs: submit, cancel, watch, the scheduler's
// events, writing frames, the end of a job (master_jobs.cpp); cuts by cost, probed on the
// thread pool before a job is booked (master_planning.cpp); the journal's resume at start
// (master_journal.cpp); status and workers replies (master_queries.cpp); the HTTP side's
// checks, metrics and snapshots (master_http.cpp). Private to master/src.
//
// Ownership: Impl owns the ZeroMQ context and socket, the scheduler, the bundle store, the
// journal (job_journal.h; its jobs resumed at bind(), master_journal.cpp), the jobs (each with
// its JobAssembler) and the frame writer (frame_writer_queue.h). The journal's changes are
// committed on its writer thread (journal_writer.h) and what follows each runs on the loop once
// it is back (docs/master.md, "The journal"); a result's decode and spool file are written by
// the result intake (result_intake.h) before the loop books it.
// Thread contract: every member on the thread that runs the loop (MasterServer::run), except
// what a frame write uses on the writer thread: the job's assembler (writeFrame, see
// job_assembler.h), the job's `cancelled` flag (atomic), options.beforeFrameWrite and log()
// (locked); and what a result's intake uses on the intake thread: the job's assembler
// (decode, const), the journal's paths (computed on the loop), options.beforeResultIntake; and
// the journal itself, on its writer thread from the loop's first change on (its paths,
// resultPath/resultsFolder, are pure and stay usable on the loop). The socket thread only routes messages: a complete frame's slabs are taken out of
// the assembler and handed to the writer, whose finished writes the loop drains every turn
// (polling every 5 ms while any are pending); a job that ends with writes pending ends (its
// shaders' cleanup, its watchers' final status) when the last of them comes back; run()
// returns only after the write in flight finished (the queued ones are dropped, logged).
// A cut by cost's SlabPlanTask works on copies of its own on a pool helper; the loop polls it.
// Uploads' chunks, manifests offered, submits' checks and archives packed run on the off-loop
// lane (off_loop_lane.h) in arrival order, on copies and on the stores' thread-safe readers;
// their outcomes come back to the loop as continuations (docs/master.md, "What runs where").
// The HTTP server's threads (http_server.h) read only `board`'s published snapshots and the
// routes (immutable): never the loop's state.
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <zmq.hpp>

#include "authorized_keys.h"
#include "clock.h"
#include "content_store.h"
#include "frame_tail.h"
#include "frame_writer_queue.h"
#include "http_routes.h"
#include "http_server.h"
#include "job_assembler.h"
#include "job_journal.h"
#include "job_progress.h"
#include "journal_writer.h"
#include "master_metrics.h"
#include "master_server.h"
#include "off_loop_lane.h"
#include "output_root.h"
#include "result_intake.h"
#include "scheduler.h"
#include "slab_cut_file.h"
#include "slab_plan_task.h"
#include "slab_result_file.h"
#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/text.h"
#include "snapshot_board.h"
#include "wire_traffic.h"
#include "zap_handler.h"

namespace slabfarm::master {

// A job the master serves, beside its scheduling state (the Scheduler's).
struct JobRecord {
  WireCounters atSubmit;  // the counters when the job was submitted
  std::chrono::steady_clock::time_point submitted;
  std::unique_ptr<JobAssembler> assembler;
  v1::JobSettings settings;  // what every assignment of the job carries
  v1::BundleRef bundle;
  std::vector<std::string> outputs;
  std::set<std::string> watchers;  // clients' routing ids
  bool finished = false;           // the assembler's shaders were cleaned up
  uint32_t writes = 0;             // frames handed to the writer and not yet back
  bool ending = false;             // the job ended: finishJob once `writes` is 0
  // Set when the job is cancelled: queued writes are skipped, the Proc phase sees it.
  std::shared_ptr<std::atomic<bool>> cancelled = std::make_shared<std::atomic<bool>>(false);
  std::map<int32_t, FrameTail> tails;  // frames being rendered: their slabs' end times
  std::string owner;  // the key name that submitted it (docs/keys.md); "" without keys
  JobProgress progress;  // its slabs' render times and frames' assembly times (the HTTP side)
};

// What the result intake (result_intake.h) made of one worker's result, for the loop to book.
struct IntakeDone {
  std::string worker;
  SlabKey key;
  uint32_t attempt = 0;
  uint32_t y0 = 0, y1 = 0;
  Status refused;      // not OK: the result does not fit the job (the slab failed on that worker)
  Status spoolFailed;  // not OK: its spool file could not be written (the frame fails)
  SlabDelivery slab;   // decoded, its rows left in `file`, when both are OK
  std::filesystem::path file;  // its spool file
  SlabResultFileInfo info;
  uint64_t payloadBytes = 0, wireBytes = 0;  // for wire_traffic.h, counted when it is booked
  double renderSeconds = 0;  // the worker's trace + resolve + encode time (master_metrics.h)
};

// A submit checked: the job's record and what the scheduler gets (MasterServer::Impl::prepareJob).
struct PreparedJob {
  JobRecord record;
  JobSpec spec;
  bool planByCost = false;  // spec's slabs are equal stand-ins until the cut by cost replaces them
  bool cutByCost = false;   // ... and they were replaced (kept in the spool: slab_cut_file.h)
  // A manifest job's files and the blobs holding them, as the submit's check read them (what
  // the cut's probe links into its folder); empty for an older client's archive.
  std::vector<SceneFileBlob> sceneFiles;
};

// A submit whose cut by cost runs on the thread pool (master_planning.cpp): booked, and its
// client told the job's id, once the task is done.
struct PlanningJob {
  std::string route;
  uint64_t request = 0;
  v1::JobSubmit submit;
  PreparedJob prepared;
  std::unique_ptr<SlabPlanTask> task;
};

struct MasterServer::Impl {
  MasterOptions options;
  zmq::context_t context{1};
  zmq::socket_t socket{context, zmq::socket_type::router};
  proto::WireLimits limits;
  // CURVE (master_access.cpp): the allow-list in force and its ZAP thread, when keyed; the
  // sender of the message being handled (role and key name: an admin "" without keys).
  std::shared_ptr<KeyRing> keyRing = std::make_shared<KeyRing>();
  std::unique_ptr<ZapHandler> zap;  // after `context`: joined before the context closes
  bool keyed = false;
  struct Sender {
    PeerRole role = PeerRole::kAdmin;
    std::string name;
  } sender;
  std::set<std::string> refusalsLogged;  // "route kind": a refusal is logged once per peer and kind
  SteadyClock clock;
  Scheduler scheduler{clock};
  std::optional<ContentStore> bundles;  // <spool>/bundles: whole archives (content_store.h)
  std::optional<ContentStore> blobs;    // <spool>/blobs: manifests and the files they list
  std::optional<OutputRoots> outputRoots;  // where jobs' outputs may go (output_root.h)
  // Blobs an offered manifest lists and the master lacks: hash -> size. Uploads of anything else
  // are refused (a client cannot fill the spool with blobs no manifest asked for).
  std::map<Sha256, uint64_t> wantedBlobs;
  std::unique_ptr<JobJournal> journal;  // <spool>/journal.sqlite (job_journal.h)
  // Its one writer thread from the loop's first change on (journal_writer.h); bind()'s resume
  // uses the journal directly before.
  std::unique_ptr<JournalWriter> journalWriter;
  std::map<std::string, JobRecord> jobs;
  // Jobs that ended before this run, as the journal kept them: what `status` and `watch`
  // answer for them (master_queries.cpp). Filled at bind(), read-only after.
  std::map<std::string, v1::JobStatus> endedBefore;
  const uint64_t runId = drawRunId();  // JobStatus.master_run: tells clients of a restart
  std::vector<PlanningJob> planning;  // submits waiting for their cut by cost, in arrival order
  uint64_t plansStarted = 0;          // names each plan's scratch folder
  std::map<std::string, std::string> routeOfWorker;  // worker id -> routing id
  std::map<std::string, std::string> workerOfRoute;
  std::map<std::string, v1::WorkerHello> helloOf;  // worker id -> its latest hello
  std::chrono::steady_clock::time_point lastHeartbeat{};
  std::string endpoint;
  WireCounters counters;
  mutable std::mutex logMutex;  // log() is called from the writer thread too
  FrameWriterQueue writer;      // after `jobs`: destroyed (joined) before the assemblers
  ResultIntake<IntakeDone> intake{options.resultIntakeCapacity};  // likewise
  // Workers with results at the intake (how many), the attempts there (a repeat is dropped),
  // and the credits of work requests held back until those results are booked.
  std::map<std::string, uint32_t> resultsAtIntake;
  std::set<std::pair<SlabKey, uint32_t>> attemptsAtIntake;
  std::map<std::string, uint32_t> heldCredits;
  // Clients' heavy steps, in arrival order (off_loop_lane.h); after what its steps use.
  static constexpr std::size_t kLaneCapacity = 16;
  OffLoopLane lane{kLaneCapacity};
  // Older workers' archive requests waiting for the archive being packed on the lane.
  struct ArchiveRequest {
    std::string route;
    v1::BundleChunkRequest request;
    uint64_t requestId = 0;
  };
  std::map<Sha256, std::vector<ArchiveRequest>> archivesPacking;
  // The HTTP side (master_http.cpp; docs/api.md): metrics counted where events happen, the
  // snapshots the loop publishes to the board, ended jobs' messages built once, the server.
  // `http` is last: destroyed (its threads joined) before what its routes read.
  MasterMetrics metrics;
  const std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  SnapshotBoard board;
  std::map<std::string, std::shared_ptr<const v1::JobStatus>> frozenJobs;
  std::chrono::steady_clock::time_point lastSnapshot{};
  std::string httpToken;  // read at bind(); empty: none asked for
  std::unique_ptr<HttpRoutes> httpRoutes;
  std::unique_ptr<HttpServer> http;

  explicit Impl(MasterOptions o) : options(std::move(o)), scheduler(clock, SchedulerConfig{options.deadAfter}) {}

  void log(const std::string& line) const {
    std::lock_guard<std::mutex> lock(logMutex);
    if (options.log) options.log(line);
  }
  void send(const std::string& route, proto::WireMessage&& m) {
    const uint64_t bytes = messageBytes(m) + route.size();
    counters.wire += bytes;
    counters.sent += bytes;
    if (proto::WireStatus st = proto::sendTo(socket, route, std::move(m)); !st.ok()) log(st.error().message);
  }
  void sendError(const std::string& route, v1::ErrorReply::Code code, const std::string& text, uint64_t request) {
    proto::WireMessage m;
    m.envelope.set_request_id(request);
    m.envelope.mutable_error()->set_code(code);
    m.envelope.mutable_error()->set_message(firstLine(text));
    send(route, std::move(m));
  }

  // The loop (master_server.cpp).
  Status drainMessages();
  void stopAll();          // what run() does when it returns  // what arrived, up to 256 messages; an error only for the socket's own
  void handle(const std::string& route, proto::WireMessage&& m);

  // Workers (master_workers.cpp).
  std::string workerAt(const std::string& route) const;  // empty: no hello from that peer
  void onHello(const std::string& route, const v1::WorkerHello& h);
  void onWorkRequest(const std::string& route, uint32_t credits);
  void onHeartbeat(const std::string& route);
  void onResultFrom(const std::string& route, proto::WireMessage&& m);
  void onResult(const std::string& worker, proto::WireMessage&& m);
  void drainIntake();  // results decoded and spooled: booked with the scheduler (never blocks)
  void onIntakeDone(IntakeDone&& d);
  void resultBooked(const std::string& worker);  // lets its held work request through
  void sendAssignments();
  void sendCancel(const CancelSlab& c);
  void heartbeats();

  // Scene bundles (master_bundles.cpp).
  void onBundleRequest(const std::string& route, const v1::BundleChunkRequest& r, uint64_t request);
  void onBundleChunk(const std::string& route, proto::WireMessage&& m);
  void onBundleOffer(const std::string& route, proto::WireMessage&& m);
  void onBlobChunk(const std::string& route, proto::WireMessage&& m);
  void onBlobRequest(const std::string& route, const v1::BlobChunkRequest& r, uint64_t request);
  // A manifest job's bundle checked at submit: its manifest and every blob there.
  // The job's files and their blobs once the manifest checks out.
  Result<std::vector<SceneFileBlob>> checkManifestBundle(const v1::BundleRef& ref) const;
  // The archive an older worker asks for, packed from a job's manifest's blobs into `bundles`
  // (on the lane: it touches only the stores and log()).
  Status packArchive(const Sha256& archive, const Sha256& manifest);
  void startPacking(const Sha256& archive, const Sha256& manifest, ArchiveRequest&& waiting);
  void serveBundleChunk(const std::string& route, const v1::BundleChunkRequest& r, uint64_t request);

  // Jobs (master_jobs.cpp).
  // Thread contract: runs on the lane for a submit (on the loop before it serves, for a resume):
  // it reads only `s`, options, and the stores' thread-safe readers.
  Result<PreparedJob> prepareJob(const v1::JobSubmit& s) const;
  void onSubmit(const std::string& route, const v1::JobSubmit& s, uint64_t request);  // checked on the lane
  void onSubmitChecked(const std::string& route, const v1::JobSubmit& s, uint64_t request, Result<PreparedJob>&& prepared);
  // A check_only submit: its sizes against the limits, no job made (submit_check.cpp).
  void answerSubmitCheck(const std::string& route, const v1::JobSubmit& s, uint64_t request);
  // Schedules and journals a prepared job, then tells the client its id.
  void book(const std::string& route, const v1::JobSubmit& s, uint64_t request, PreparedJob&& p,
            const std::string& how);
  void onJobCancel(const std::string& route, const std::string& job, uint64_t request);
  void onWatch(const std::string& route, const std::string& job, uint64_t request);
  void processEvents();
  void writeFrame(const FrameComplete& f);  // hands the frame to the writer
  void drainWrites();                       // the writer's finished frames (never blocks)
  void onFrameWritten(FrameWritten&& w);
  void writeBack(const std::string& job);   // a write is over (journaled): the job may end
  void stopWrites();                        // at the end of run(): waits for the write in flight
  void notifyWatchers(const std::string& job, const std::string& message);
  void finishJob(const std::string& job);

  // The journal (master_journal.cpp): the jobs of an earlier run resumed at bind(); a job's
  // end journaled (failures logged: the job goes on, but would not survive a crash).
  Status resumeFromJournal();
  void journalJobEnd(const std::string& job, JournalJobState state, const std::string& error);
  void journalEndedStatus(const std::string& job);  // its last status, for status after a restart

  // Cuts by cost (master_planning.cpp): the probe started on the thread pool, the jobs whose
  // plans are done booked (never blocks; a failed plan keeps the equal stand-in slabs).
  void startPlanning(const std::string& route, const v1::JobSubmit& s, uint64_t request, PreparedJob&& p);
  void drainPlans();
  std::filesystem::path planningFolder() const;  // <spool>/planning: the probes' scratch

  // Keys and roles (master_access.cpp): CURVE set up at bind(); each message's sender looked
  // up from its User-Id and its kind checked against the role (false: refused, answered);
  // whether the sender may see or touch a job of `owner`.
  Status setUpKeys();
  bool admit(const std::string& route, const std::string& userId, const v1::Envelope& e);
  bool mayTouch(const std::string& owner) const { return sender.role == PeerRole::kAdmin || sender.name == owner; }
  std::string ownerOf(const std::string& job) const;  // of a live or an ended job
  // A keyed non-admin asking about a job not its own gets the same answer as for a job that
  // does not exist (no one learns which ids others have): true when refused (answered).
  bool refuseUnlessMine(const std::string& route, const std::string& job, uint64_t request);

  // The HTTP side (master_http.cpp): --http checked before the spool is touched, the server
  // started at the end of bind(); a snapshot published at most every options.snapshotEvery
  // (now: at once); what slabs and frames took, recorded as they are booked.
  Status checkHttp();
  Status startHttp();
  void publishSnapshot(bool now = false);
  void observeSlabDone(const IntakeDone& d);
  void observeFrameWritten(const FrameWritten& w);

  // Queries (master_queries.cpp): every job's status (this run's and the journal's, in id
  // order) for `status` replies; every worker's for `workers` replies and the HTTP snapshot.
  std::vector<v1::JobStatus> allJobStatuses() const;
  v1::WorkerList workerList() const;
  void replyStatus(const std::string& route, const std::string& job, uint64_t request);
  void replyWorkers(const std::string& route, uint64_t request);
  v1::JobStatus statusMessage(const JobStatus& s) const;
  static uint64_t drawRunId();  // random, never 0
  // The N of "jN" (submission order), for listing jobs of both runs in order.
  static uint64_t jobNumber(const std::string& id);
};

}  // namespace slabfarm::master
