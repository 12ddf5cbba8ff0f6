// MasterServer::Impl: jobs (master_loop.h; docs/master.md, "The socket loop"): a submit checked
// and scheduled, cancel and watch, the scheduler's events (a complete frame handed to the frame
// writer, and its write's end), watchers' progress, and the end of a job (after its writes).
#include <algorithm>
#include <filesystem>

#include "master_loop.h"
#include "submit_limits.h"
#include "thumbnail_spool.h"
#include "slabfarm/job_settings_wire.h"
#include "slabfarm/sha256.h"

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

// The slab height that stands in for a cut by cost until it is planned (and after a restart,
// or when planning fails: docs/slab-planning.md).
constexpr uint32_t kStandInSlabRows = 16;

// Every frame of the job cut into slabs of `rows` rows (the last one shorter), of equal cost.
std::vector<FrameSpec> framesOf(const RenderSettings& settings, uint32_t rows) {
  std::vector<FrameSpec> frames;
  for (int32_t f = settings.frameFirst; f <= settings.frameLast; ++f) {
    FrameSpec frame;
    frame.frame = f;
    for (uint32_t y0 = 0; y0 < settings.height; y0 += rows) frame.slabs.push_back({y0, std::min(settings.height, y0 + rows), 1.0});
    frames.push_back(std::move(frame));
  }
  return frames;
}

// The job's own shaders in `wire` named as the master loaded them, with the SHA-256 of the
// master's copies, and the same identities for the scheduler (who may take the job).
Status nameJobShaders(const JobAssembler& assembler, const RenderSettings& settings, v1::JobSettings& wire,
                      std::vector<ShaderIdentity>& identities) {
  const auto& loaded = assembler.shaders();
  const size_t first = settings.layers.empty() ? 0 : 1;  // the standard shader comes first
  for (size_t i = 0; i < settings.shaders.size(); ++i) {
    const LayerShader& shader = *loaded[first + i];
    Result<Sha256> sha = sha256OfFile(shader.fileName());
    if (!sha.ok()) return sha.status();
    v1::ShaderUse* use = wire.mutable_shaders(int(i));
    use->set_name(shader.name());
    use->set_sha256(std::string(sha.value().begin(), sha.value().end()));
    identities.push_back(ShaderIdentity{shader.name(), sha.value(), shader.fileName()});
  }
  return Status::ok();
}

}  // namespace

// A submit checked and turned into the job's record and its scheduling spec: the same for a
// new submit and for a job the journal brings back (master_journal.cpp).
Result<PreparedJob> MasterServer::Impl::prepareJob(const v1::JobSubmit& s) const {
  if (Status st = checkSubmitLimits(s, options.limits); !st.isOk()) return st;  // before anything is read
  std::vector<SceneFileBlob> sceneFiles;
  if (!s.bundle().manifest_sha256().empty()) {
    Result<std::vector<SceneFileBlob>> checked = checkManifestBundle(s.bundle());
    if (!checked.ok()) return checked.status();
    sceneFiles = std::move(checked).value();
  } else {
    const std::optional<Sha256> hash = sha256FromBytes(s.bundle().sha256());
    if (!hash || !bundles->has(*hash))
      return Status::invalidArgument("submit: the scene bundle was not uploaded (send its bundle_chunks first)");
  }
  Result<RenderSettings> submitted = jobSubmitSettings(s);
  if (!submitted.ok()) return submitted.status();
  const RenderSettings& settings = submitted.value();
  if (Status st = validateRenderSettings(settings); !st.isOk()) return st;
  // Beneath an output root, its folder held open for the job's writes (output_root.h).
  Result<ResolvedOutput> output = outputRoots->resolve(s.output_pattern(), settings.frameFirst, settings.frameLast);
  if (!output.ok()) return output.status().withContext("submit");
  Result<std::unique_ptr<JobAssembler>> assembler =
      JobAssembler::create(settings, std::move(output).value(), options.shaderPath);
  if (!assembler.ok()) return assembler.status();
  PreparedJob p;
  p.record.bundle = s.bundle();
  // What the workers get: the settings as the client sent them (job_settings_wire.h) and the
  // job's own shaders named as the master loaded them, with the hashes of the master's copies
  // (workers load their own and compare).
  p.record.settings = jobSettingsToWire(settings);
  p.spec.priority = s.priority();
  if (Status st = nameJobShaders(*assembler.value(), settings, p.record.settings, p.spec.shaders); !st.isOk()) return st;
  // A slab_rows the job gives, or the master's --slab-rows, keeps equal slabs; else the cut by
  // cost replaces these stand-ins once planned (onSubmit).
  const uint32_t rows = settings.slabRows > 0 ? settings.slabRows : options.defaultSlabRows;
  p.planByCost = rows == 0;
  p.spec.frames = framesOf(settings, rows > 0 ? rows : kStandInSlabRows);
  p.record.assembler = std::move(assembler).value();
  p.record.submitted = std::chrono::steady_clock::now();
  p.sceneFiles = std::move(sceneFiles);
  return p;
}

// The check reads files, loads and hashes shaders: on the lane (off_loop_lane.h), behind the
// client's uploads that came before the submit.
void MasterServer::Impl::onSubmit(const std::string& route, const v1::JobSubmit& s, uint64_t request) {
  if (s.check_only()) return answerSubmitCheck(route, s, request);  // sizes only: cheap
  auto submit = std::make_shared<const v1::JobSubmit>(s);
  // The sender is the loop's per-message state: the owner is read now, not when the check ends.
  const bool queued = lane.submit([this, route, request, submit, owner = sender.name]() -> OffLoopLane::Then {
    if (options.beforeSubmitCheck) options.beforeSubmitCheck();
    auto prepared = std::make_shared<Result<PreparedJob>>(prepareJob(*submit));
    if (prepared->ok()) prepared->value().record.owner = owner;  // the submitting key's (docs/keys.md)
    return [this, route, request, submit, prepared] { onSubmitChecked(route, *submit, request, std::move(*prepared)); };
  });
  if (!queued) sendError(route, v1::ErrorReply::REFUSED, "submit: the master is stopping", request);
}

void MasterServer::Impl::onSubmitChecked(const std::string& route, const v1::JobSubmit& s, uint64_t request,
                                         Result<PreparedJob>&& prepared) {
  auto refuse = [&](const std::string& why) { sendError(route, v1::ErrorReply::REFUSED, why, request); };
  if (!prepared.ok()) return refuse(prepared.status().message());
  prepared.value().record.atSubmit = counters;  // the loop's own: read here, not on the lane
  if (prepared.value().planByCost) return startPlanning(route, s, request, std::move(prepared).value());
  book(route, s, request, std::move(prepared).value(), "");
}

void MasterServer::Impl::book(const std::string& route, const v1::JobSubmit& s, uint64_t request, PreparedJob&& p,
                              const std::string& how) {
  auto refuse = [&](const std::string& why) { sendError(route, v1::ErrorReply::REFUSED, why, request); };
  Result<std::string> id = scheduler.submit(p.spec);
  if (!id.ok()) return refuse(id.status().message());
  // The cut's file (fsynced) before the journal's row, in the same change on the journal's
  // thread: a restart finds the cut of every job it resumes (a failure costs only the re-render
  // of unfinished frames' kept slabs after a restart).
  std::vector<SlabSpec> cut = p.cutByCost ? p.spec.frames[0].slabs : std::vector<SlabSpec>{};
  jobs[id.value()] = std::move(p.record);
  jobs[id.value()].progress.lay(p.spec);
  const std::string what = std::to_string(p.spec.frames.size()) + " frames of " +
                           std::to_string(p.spec.frames.empty() ? 0 : p.spec.frames[0].slabs.size()) + " slabs" + how;
  // Journaled before the client hears the id: a job a client was told of survives a crash. The
  // job is scheduled meanwhile; its slabs' rows commit after its own (one writer, in order).
  journalWriter->submit([this, job = id.value(), s, owner = jobs[id.value()].owner, cut = std::move(cut)](JobJournal& j) {
                          if (!cut.empty())
                            if (Status st = writeSlabCut(j.resultsFolder() / job / "cut", cut); !st.isOk())
                              log("job " + job + ": the cut by cost is not kept for a restart: " + st.message());
                          return j.addJob(job, s, owner);
                        },
                        [this, job = id.value(), route, request, what](const Status& st) {
                          if (!st.isOk()) {
                            log("job " + job + " refused: " + st.message());
                            (void)scheduler.cancelJob(job);
                            sendError(route, v1::ErrorReply::REFUSED, "submit: " + st.message(), request);
                            return;
                          }
                          log("job " + job + " submitted: " + what);
                          proto::WireMessage m;
                          m.envelope.set_request_id(request);
                          m.envelope.mutable_submitted()->set_job_id(job);
                          send(route, std::move(m));
                        });
}

void MasterServer::Impl::onJobCancel(const std::string& route, const std::string& job, uint64_t request) {
  if (refuseUnlessMine(route, job, request)) return;
  if (Status st = scheduler.cancelJob(job); !st.isOk()) {
    sendError(route, v1::ErrorReply::UNKNOWN_JOB, st.message(), request);
    return;
  }
  processEvents();
  replyStatus(route, job, request);
}

void MasterServer::Impl::onWatch(const std::string& route, const std::string& job, uint64_t request) {
  if (refuseUnlessMine(route, job, request)) return;
  auto it = jobs.find(job);
  if (it == jobs.end()) {
    // A job that ended before a restart: its final status, which ends the client's watch.
    if (endedBefore.count(job)) return replyStatus(route, job, request);
    sendError(route, v1::ErrorReply::UNKNOWN_JOB, "job " + job + ": unknown", request);
    return;
  }
  it->second.watchers.insert(route);
  replyStatus(route, it->first, request);  // where it stands now; progress events follow
}

void MasterServer::Impl::processEvents() {
  for (Event& event : scheduler.takeEvents()) {
    if (auto* c = std::get_if<CancelSlab>(&event)) {
      sendCancel(*c);
    } else if (auto* f = std::get_if<FrameComplete>(&event)) {
      writeFrame(*f);
    } else if (auto* d = std::get_if<JobDone>(&event)) {
      log("job " + d->job + " done");
      journalJobEnd(d->job, JournalJobState::kDone, "");
      finishJob(d->job);
    } else if (auto* x = std::get_if<JobFailed>(&event)) {
      log("job " + x->job + " failed: " + x->error);
      journalJobEnd(x->job, JournalJobState::kFailed, x->error);
      finishJob(x->job);
    } else if (auto* k = std::get_if<JobCancelled>(&event)) {
      log("job " + k->job + " cancelled");
      if (auto it = jobs.find(k->job); it != jobs.end()) it->second.cancelled->store(true);
      journalJobEnd(k->job, JournalJobState::kCancelled, "");
      finishJob(k->job);
    } else if (auto* w = std::get_if<WorkerDied>(&event)) {
      log("worker " + w->worker + " is silent: dead, " + std::to_string(w->requeued.size()) + " slabs re-queued");
      metrics.slabRequeues += w->requeued.size();
    } else if (auto* r = std::get_if<SlabRequeued>(&event)) {
      log(describe(r->slab) + " re-queued: " + r->reason);
      ++metrics.slabRequeues;
    }
  }
}

// A complete frame goes to the writer thread (frame_writer_queue.h): its slabs leave the
// assembler here, so results of other frames are still kept on this thread meanwhile; the
// write itself (shader files, Proc phase, PSD through the job's assembler) would keep the loop
// deaf for seconds on a big frame. Writes run one at a time in completion order, so a job's
// Proc calls stay serial and the output is what the loop wrote itself before.
void MasterServer::Impl::writeFrame(const FrameComplete& f) {
  JobRecord& job = jobs.at(f.job);
  ++job.writes;
  // How close together its slabs ended (the `tail` bench/farm reads; docs/slab-planning.md).
  if (auto tail = job.tails.find(f.frame); tail != job.tails.end()) {
    if (tail->second.wallSeconds() > 0) log("job " + f.job + ": " + tail->second.line(f.frame));
    job.tails.erase(tail);
  }
  FrameWrite w;
  w.job = f.job;
  w.frame = f.frame;
  w.write = [this, assembler = job.assembler.get(), cancelled = job.cancelled, id = f.job, frame = f.frame,
             slabs = job.assembler->takeFrame(f.frame)]() mutable -> Result<std::string> {
    if (options.beforeFrameWrite) options.beforeFrameWrite(id, frame);
    // A cancelled job's spool files go with its end: a write that starts after it reads nothing.
    if (cancelled->load())
      return Status::cancelled("frame " + std::to_string(frame) + ": not written: the job was cancelled");
    return assembler->writeFrame(
        frame, std::move(slabs), [cancelled] { return cancelled->load(); }, [this](const std::string& l) { log(l); },
        thumbnailPath(options.spool, id, frame));  // the monitor's (docs/monitor.md)
  };
  writer.submit(std::move(w));
}

void MasterServer::Impl::drainWrites() {
  for (FrameWritten& w : writer.takeFinished()) onFrameWritten(std::move(w));
}

// What a write's end means, on the loop's thread; the time it took counts as the master's
// share of the job (wire_traffic.h).
void MasterServer::Impl::onFrameWritten(FrameWritten&& w) {
  auto it = jobs.find(w.job);
  if (it == jobs.end()) return;
  counters.assemblySeconds += w.seconds;
  if (w.path.ok()) {
    observeFrameWritten(w);
    // The frame's row commits before the log line and the scheduler: once "wrote" is said, a
    // restart never writes the frame again. The write counts as pending until then.
    journalWriter->submit([job = w.job, frame = w.frame, path = w.path.value()](JobJournal& j) {
      return j.frameWritten(job, frame, path);
    }, [this, job = w.job, frame = w.frame, path = w.path.value()](const Status& st) {
      if (!st.isOk()) log("job " + job + ": " + st.message());
      auto at = jobs.find(job);
      if (at == jobs.end()) return;
      at->second.outputs.push_back(path);
      log("job " + job + ": wrote " + path);
      (void)scheduler.frameWritten(job, frame);
      notifyWatchers(job, "wrote " + path);
      writeBack(job);
    });
    return;
  }
  log("job " + w.job + ": " + w.path.status().message());
  journalWriter->submit([job = w.job, frame = w.frame, error = w.path.status().message()](JobJournal& j) {
    return j.frameFailed(job, frame, error);
  }, [this, job = w.job](const Status& st) {
    if (!st.isOk()) log("job " + job + ": " + st.message());
  });
  (void)scheduler.frameFailed(w.job, w.frame, w.path.status().message());
  writeBack(w.job);
}

// A frame's write is over (written and journaled, or failed): the job may end now.
void MasterServer::Impl::writeBack(const std::string& job) {
  auto it = jobs.find(job);
  if (it == jobs.end()) return;
  --it->second.writes;
  if (it->second.ending && it->second.writes == 0) finishJob(job);
}

// The master is stopping: the write in flight finishes (no half-written frame), the queued
// ones are dropped and said so.
void MasterServer::Impl::stopWrites() {
  for (FrameWrite& w : writer.stop()) {
    log("job " + w.job + ": frame " + std::to_string(w.frame) + " not written: the master is stopping");
    if (auto it = jobs.find(w.job); it != jobs.end()) --it->second.writes;
  }
  drainWrites();
}

void MasterServer::Impl::notifyWatchers(const std::string& job, const std::string& message) {
  auto it = jobs.find(job);
  if (it == jobs.end() || it->second.watchers.empty()) return;
  const std::optional<JobStatus> s = scheduler.jobStatus(job);
  for (const std::string& route : it->second.watchers) {
    proto::WireMessage m;
    v1::ProgressEvent* p = m.envelope.mutable_progress();
    p->set_job_id(job);
    if (s) {
      p->set_slabs_done(s->slabsDone);
      p->set_slabs_total(s->slabsTotal);
    }
    p->set_message(message);
    send(route, std::move(m));
  }
}

// The job ended (done, failed, cancelled): its share of the traffic is logged, its shaders
// clean up, its watchers get the final status (a `status` message whose job state is final
// ends a watch). With frames still at the writer (a cancel, another frame failing) all that
// waits for the last of them (onFrameWritten): the shaders are in use until then.
void MasterServer::Impl::finishJob(const std::string& job) {
  auto it = jobs.find(job);
  if (it == jobs.end() || it->second.finished) return;
  if (it->second.writes > 0) {
    if (!it->second.ending)
      log("job " + job + ": ends once its frame writes are back (" + std::to_string(it->second.writes) + " pending)");
    it->second.ending = true;
    return;
  }
  it->second.finished = true;
  journalEndedStatus(job);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.submitted).count();
  log(trafficLine(job, counters, it->second.atSubmit, wall));
  if (Status st = it->second.assembler->finish(); !st.isOk()) log("job " + job + ": " + st.message());
  for (const std::string& route : it->second.watchers) replyStatus(route, job, 0);
  it->second.watchers.clear();
}

}  // namespace slabfarm::master
