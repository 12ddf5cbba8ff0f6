// A long seeded simulation of a farm on a fake clock: workers crash (and say hello again), hang
// past the dead time and then deliver late results, fail slabs at random, refuse a job, get
// end-of-frame duplicates; jobs arrive late, one is cancelled, one has a slab that fails
// everywhere. After every step the book must be consistent (checkConsistency: every unfinished
// slab queued or running, in-flight sets matching); every assignment must go to a worker the
// scheduler considers alive, that did not refuse the job, and that the slab has not failed on;
// every slab of every completed frame is accepted exactly once; every job ends.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <random>
#include <set>

#include "scheduler_test_support.h"

namespace slabfarm::master::testing {
namespace {

struct Stats {
  int assignments = 0, duplicates = 0, deaths = 0, lateWins = 0, duplicateResults = 0, unknownResults = 0;
  int failures = 0, refusals = 0, cancels = 0, framesWritten = 0, framesFailed = 0;
  int jobsDone = 0, jobsFailed = 0, jobsCancelled = 0;
  std::string trace;  // every assignment and event, to compare two runs
};

class Farm {
 public:
  explicit Farm(uint32_t seed) : rng_(seed), sched_(clock_) {}

  Stats run() {
    const ShaderIdentity glow = shader("glow", 0x42);
    for (int i = 1; i <= 6; ++i) {
      Worker w;
      w.id = "w";
      w.id += std::to_string(i);
      w.maxInFlight = 1 + uint32_t(pick(3));
      if (i != 5) w.shaders = {glow};  // w5 lacks glow: never gets the glow job
      w.refusesGlow = (i == 6);         // w6 says it has glow but refuses the job
      workers_.push_back(w);
    }
    for (Worker& w : workers_) sayHello(w);

    // Jobs: {submit time (steps), priority, shader?, poisoned?, cancel at step (0: never)}.
    struct Plan { int at; int32_t priority; bool glow; bool poisoned; int cancelAt; };
    const std::vector<Plan> plans = {{0, 0, false, false, 0}, {0, 5, true, false, 0},  {40, 1, false, true, 0},
                                     {80, 5, false, false, 0}, {120, 0, false, false, 400}, {300, 9, true, false, 0}};
    std::map<int, std::string> cancelAt;
    size_t planned = 0;
    for (int step = 0; step < kMaxSteps; ++step) {
      while (planned < plans.size() && plans[planned].at == step) {
        const Plan& p = plans[planned++];
        const std::string id = submit(p.priority, p.glow ? std::vector<ShaderIdentity>{glow} : std::vector<ShaderIdentity>{});
        if (p.poisoned) poisonedJob_ = id;
        if (p.glow) glowJobs_.insert(id);
        if (p.cancelAt) cancelAt[p.cancelAt] = id;
      }
      if (auto it = cancelAt.find(step); it != cancelAt.end()) {
        if (sched_.cancelJob(it->second).isOk()) cancelled_.insert(it->second);
      }
      clock_.advance(std::chrono::milliseconds(kStepMs));
      for (Worker& w : workers_) act(w);
      sched_.tick();
      handleEvents();
      for (const Assignment& a : sched_.dispatch()) deliver(a);
      handleEvents();
      Status s = sched_.checkConsistency();
      EXPECT_TRUE(s.isOk()) << "step " << step << ": " << s.message();
      if (!s.isOk()) return stats_;
      if (planned == plans.size() && ended_.size() == plans.size()) break;
    }
    EXPECT_EQ(ended_.size(), plans.size()) << "jobs still running after " << kMaxSteps << " steps";
    checkEnd();
    return stats_;
  }

 private:
  static constexpr int kStepMs = 50;
  static constexpr int kMaxSteps = 40 * 60 * 1000 / kStepMs;  // 40 simulated minutes

  struct Task {
    Assignment a;
    Clock::time_point finishAt;
    bool fails = false;
  };
  enum class Mode { kUp, kHung, kCrashed };
  struct Worker {
    std::string id;
    uint32_t maxInFlight = 1;
    std::vector<ShaderIdentity> shaders;
    bool refusesGlow = false;
    Mode mode = Mode::kUp;
    Clock::time_point modeUntil{}, nextBeat{};
    std::vector<Task> tasks;
    std::vector<std::string> toRefuse;
  };

  uint32_t pick(uint32_t n) { return uint32_t(rng_() % n); }
  bool chance(double p) { return double(rng_() % 1000000) < p * 1e6; }

  std::string submit(int32_t priority, std::vector<ShaderIdentity> shaders) {
    JobSpec spec;
    spec.priority = priority;
    spec.shaders = std::move(shaders);
    const uint32_t frames = 3 + pick(6);
    for (uint32_t f = 0; f < frames; ++f) {
      FrameSpec frame;
      frame.frame = int32_t(10 + f * 2);
      const uint32_t slabs = 4 + pick(13);
      for (uint32_t s = 0; s < slabs; ++s) frame.slabs.push_back({s * 8, (s + 1) * 8, double(1 + pick(20))});
      spec.frames.push_back(std::move(frame));
    }
    Result<std::string> id = sched_.submit(spec);
    EXPECT_TRUE(id.ok());
    for (const FrameSpec& f : spec.frames) frameSlabs_[{id.value(), f.frame}] = uint32_t(f.slabs.size());
    trace("submit " + id.value());
    return id.value();
  }

  void sayHello(Worker& w) {
    said(w.id);
    ASSERT_TRUE(sched_.hello({w.id, 4, w.maxInFlight, w.shaders}).isOk());
    inHello_ = true;
    handleEvents();  // a hello while alive is a restart: its WorkerDied comes first
    inHello_ = false;
    schedAlive_.insert(w.id);
    w.nextBeat = clock_.now() + std::chrono::seconds(1);
  }

  void act(Worker& w) {
    const auto now = clock_.now();
    if (w.mode == Mode::kCrashed) {
      if (now < w.modeUntil) return;
      w.mode = Mode::kUp;
      sayHello(w);  // a restarted daemon starts with nothing
    }
    if (w.mode == Mode::kHung) {
      if (now < w.modeUntil) return;
      w.mode = Mode::kUp;  // back: late results go out below
    }
    if (chance(0.002)) {  // crash: everything in flight is gone
      w.mode = Mode::kCrashed;
      w.modeUntil = now + std::chrono::milliseconds(500 + pick(5000));
      w.tasks.clear();
      w.toRefuse.clear();
      return;
    }
    if (chance(0.002)) {  // hang: silent, but the renders go on
      w.mode = Mode::kHung;
      w.modeUntil = now + std::chrono::milliseconds(2000 + pick(4000));
      return;
    }
    if (now >= w.nextBeat) {
      w.nextBeat = now + std::chrono::seconds(1);
      said(w.id);
      if (!sched_.heartbeat(w.id)) sayHello(w);  // the master forgot it: the loop asks for a hello
    }
    for (const std::string& job : w.toRefuse) {
      ++stats_.refusals;
      refused_[job].insert(w.id);
      said(w.id);
      sched_.workerRefused(w.id, job, "shader 'glow': this worker's glow.so differs");
      handleEvents();
    }
    w.toRefuse.clear();
    for (size_t i = 0; i < w.tasks.size();) {
      if (w.tasks[i].finishAt > now) {
        ++i;
        continue;
      }
      const Task t = w.tasks[i];
      w.tasks.erase(w.tasks.begin() + long(i));
      report(w, t);
      handleEvents();  // as the socket loop does after each message (may cancel more tasks)
    }
    const uint32_t busy = uint32_t(w.tasks.size());
    if (busy < w.maxInFlight) {
      said(w.id);
      if (!sched_.requestWork(w.id, w.maxInFlight - busy)) sayHello(w);
    }
  }

  void report(Worker& w, const Task& t) {
    const SlabKey& k = t.a.slab;
    const bool jobEnded = ended_.contains(k.job);
    said(w.id);
    if (t.fails) {
      const ReportOutcome o = sched_.slabFailed(w.id, k, t.a.attempt, k.job == poisonedJob_ ? "poisoned" : "flaky");
      trace("failed " + describe(k) + " " + w.id + " " + reportOutcomeName(o));
      if (o == ReportOutcome::kAccepted) {
        ++stats_.failures;
        failedOn_[k].insert(w.id);
      }
      if (o == ReportOutcome::kUnknown) {
        EXPECT_TRUE(jobEnded || ended_.contains(k.job)) << describe(k);
      }
      return;
    }
    const bool wasDead = !schedAlive_.contains(w.id) || lostAttempts_.contains({k, t.a.attempt});
    const ReportOutcome o = sched_.slabDone(w.id, k, t.a.attempt);
    trace("done " + describe(k) + " " + w.id + " " + reportOutcomeName(o));
    switch (o) {
      case ReportOutcome::kAccepted:
        EXPECT_FALSE(jobEnded) << describe(k);
        EXPECT_EQ(++accepted_[k], 1) << describe(k) << " accepted twice";
        if (wasDead) ++stats_.lateWins;
        break;
      case ReportOutcome::kDuplicate:
        EXPECT_EQ(accepted_[k], 1) << describe(k) << ": duplicate of nothing";
        ++stats_.duplicateResults;
        break;
      case ReportOutcome::kUnknown:
        EXPECT_TRUE(jobEnded) << describe(k) << ": unknown while its job runs";
        ++stats_.unknownResults;
        break;
    }
  }

  void deliver(const Assignment& a) {
    ++stats_.assignments;
    stats_.duplicates += a.duplicate;
    trace("assign " + describe(a.slab) + " #" + std::to_string(a.attempt) + " -> " + a.worker);
    EXPECT_TRUE(schedAlive_.contains(a.worker)) << describe(a.slab) << " to dead " << a.worker;
    EXPECT_FALSE(refused_[a.slab.job].contains(a.worker)) << describe(a.slab) << " to refusing " << a.worker;
    EXPECT_FALSE(failedOn_[a.slab].contains(a.worker)) << describe(a.slab) << " again to " << a.worker;
    EXPECT_FALSE(ended_.contains(a.slab.job));
    Worker& w = *std::find_if(workers_.begin(), workers_.end(), [&](const Worker& x) { return x.id == a.worker; });
    EXPECT_FALSE(glowJobs_.contains(a.slab.job) && w.id == "w5") << "w5 lacks glow";
    if (w.mode == Mode::kCrashed) return;  // lost on the wire
    if (w.refusesGlow && glowJobs_.contains(a.slab.job)) {
      w.toRefuse.push_back(a.slab.job);
      return;
    }
    Task t;
    t.a = a;
    t.finishAt = clock_.now() + std::chrono::milliseconds(200 + pick(3000));
    t.fails = (a.slab.job == poisonedJob_ && a.slab.frame == 12 && a.slab.slab == 1) || chance(0.03);
    w.tasks.push_back(t);
  }

  // Until none is left: writing a frame can end its job.
  void handleEvents() {
    for (std::vector<Event> events; !(events = sched_.takeEvents()).empty();)
      for (const Event& e : events) handle(e);
  }

  void handle(const Event& e) {
    {
      if (const auto* c = std::get_if<CancelSlab>(&e)) {
        ++stats_.cancels;
        trace("cancel " + describe(c->slab) + " " + c->worker);
        for (Worker& w : workers_) {
          if (w.id != c->worker) continue;
          std::erase_if(w.tasks, [&](const Task& t) { return t.a.slab == c->slab && t.a.attempt == c->attempt; });
        }
      } else if (const auto* fc = std::get_if<FrameComplete>(&e)) {
        trace("complete " + fc->job + " " + std::to_string(fc->frame));
        const uint32_t n = frameSlabs_.at({fc->job, fc->frame});
        for (uint32_t i = 0; i < n; ++i)
          EXPECT_EQ(accepted_[(SlabKey{fc->job, fc->frame, i})], 1) << fc->job << " frame " << fc->frame << " slab " << i;
        if (chance(0.02)) {
          ++stats_.framesFailed;
          EXPECT_TRUE(sched_.frameFailed(fc->job, fc->frame, "disk full").isOk());
        } else {
          ++stats_.framesWritten;
          EXPECT_TRUE(sched_.frameWritten(fc->job, fc->frame).isOk());
        }
      } else if (const auto* d = std::get_if<WorkerDied>(&e)) {
        ++stats_.deaths;
        trace("died " + d->worker);
        schedAlive_.erase(d->worker);
        if (!inHello_) {  // silence: declared dead within one tick of deadAfter
          const auto silent = clock_.now() - lastSaid_.at(d->worker);
          EXPECT_GE(silent, std::chrono::seconds(3)) << d->worker;
          EXPECT_LT(silent, std::chrono::seconds(3) + std::chrono::milliseconds(kStepMs)) << d->worker;
        }
        for (Worker& w : workers_)
          if (w.id == d->worker)
            for (const Task& t : w.tasks) lostAttempts_.insert({t.a.slab, t.a.attempt});
      } else if (const auto* done = std::get_if<JobDone>(&e)) {
        ++stats_.jobsDone;
        trace("job done " + done->job);
        ended_.insert(done->job);
        for (const auto& [key, n] : frameSlabs_) {
          if (key.first != done->job) continue;
          for (uint32_t i = 0; i < n; ++i) EXPECT_EQ(accepted_[(SlabKey{done->job, key.second, i})], 1);
        }
        EXPECT_EQ(sched_.jobStatus(done->job)->slabsDone, sched_.jobStatus(done->job)->slabsTotal);
      } else if (const auto* f = std::get_if<JobFailed>(&e)) {
        ++stats_.jobsFailed;
        trace("job failed " + f->job + ": " + f->error);
        ended_.insert(f->job);
        EXPECT_FALSE(f->error.empty());
      } else if (const auto* c2 = std::get_if<JobCancelled>(&e)) {
        ++stats_.jobsCancelled;
        ended_.insert(c2->job);
      } else if (const auto* r = std::get_if<SlabRequeued>(&e)) {
        trace("requeued " + describe(r->slab));
      }
    }
  }

  void checkEnd() {
    for (const std::string& job : ended_) {
      std::optional<JobStatus> st = sched_.jobStatus(job);
      ASSERT_TRUE(st.has_value());
      EXPECT_TRUE(st->phase == JobPhase::kDone || st->phase == JobPhase::kFailed || st->phase == JobPhase::kCancelled);
      EXPECT_EQ(st->slabsInFlight, 0u);
    }
    // The poisoned slab fails on 3 workers (or every one alive) unless a flaky frame or disk
    // failure ended its job first.
    std::optional<JobStatus> p = sched_.jobStatus(poisonedJob_);
    EXPECT_EQ(p->phase, JobPhase::kFailed);
    EXPECT_TRUE(p->error.rfind("frame 12 slab 1 (rows 8-16) failed on ", 0) == 0 || p->error.find("disk full") != std::string::npos ||
                p->error.find("flaky") != std::string::npos)
        << p->error;
    for (const std::string& job : cancelled_) EXPECT_EQ(sched_.jobStatus(job)->phase, JobPhase::kCancelled);
    for (const WorkerStatus& w : sched_.workers()) EXPECT_EQ(w.slabsInFlight, 0u) << w.id;
  }

  void said(const std::string& worker) { lastSaid_[worker] = clock_.now(); }
  void trace(const std::string& line) { stats_.trace += line + "\n"; }

  std::mt19937 rng_;
  FakeClock clock_;
  Scheduler sched_;
  std::vector<Worker> workers_;
  Stats stats_;
  std::set<std::string> schedAlive_, ended_, cancelled_, glowJobs_;
  std::string poisonedJob_;
  std::map<std::pair<std::string, int32_t>, uint32_t> frameSlabs_;
  std::map<SlabKey, int> accepted_;
  std::map<SlabKey, std::set<std::string>> failedOn_;
  std::map<std::string, std::set<std::string>> refused_;
  std::set<std::pair<SlabKey, uint32_t>> lostAttempts_;
  std::map<std::string, Clock::time_point> lastSaid_;
  bool inHello_ = false;
};

TEST(SchedulerSimulation, RandomFarmKeepsEveryInvariant) {
  Stats total;
  for (uint32_t seed = 1; seed <= 30; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    Stats s = Farm(seed).run();
    if (::testing::Test::HasFailure()) return;
    total.assignments += s.assignments;
    total.duplicates += s.duplicates;
    total.deaths += s.deaths;
    total.lateWins += s.lateWins;
    total.duplicateResults += s.duplicateResults;
    total.unknownResults += s.unknownResults;
    total.failures += s.failures;
    total.refusals += s.refusals;
    total.cancels += s.cancels;
    total.framesWritten += s.framesWritten;
    total.jobsDone += s.jobsDone;
    total.jobsFailed += s.jobsFailed;
    total.jobsCancelled += s.jobsCancelled;
  }
  std::printf("simulation: %d assignments (%d duplicates), %d deaths, %d late wins, %d duplicate and %d unknown "
              "results, %d failures, %d refusals, %d cancels, %d frames written, jobs %d done %d failed %d cancelled\n",
              total.assignments, total.duplicates, total.deaths, total.lateWins, total.duplicateResults,
              total.unknownResults, total.failures, total.refusals, total.cancels, total.framesWritten,
              total.jobsDone, total.jobsFailed, total.jobsCancelled);
  // The simulation is only worth something if it went down every path.
  EXPECT_GT(total.duplicates, 0);
  EXPECT_GT(total.deaths, 0);
  EXPECT_GT(total.lateWins, 0);
  EXPECT_GT(total.duplicateResults, 0);
  EXPECT_GT(total.unknownResults, 0);
  EXPECT_GT(total.failures, 0);
  EXPECT_GT(total.refusals, 0);
  EXPECT_GT(total.cancels, 0);
  EXPECT_GT(total.jobsDone, 0);
  EXPECT_GT(total.jobsCancelled, 0);
}

TEST(SchedulerSimulation, SameSeedSameRun) {
  const std::string a = Farm(11).run().trace;
  const std::string b = Farm(11).run().trace;
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace slabfarm::master::testing
