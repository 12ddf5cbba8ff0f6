// WorkerRegistry: the master's view of each worker — what it said in its hello (threads, credit
// cap, shaders), whether it is alive, when it was last heard, the credits it has open and the
// slab attempts it has in flight. It decides liveness (expire) and capacity; which slab goes
// where is the Scheduler's business.
//
// Liveness: a worker is alive from its hello until it has been silent for `deadAfter`; a dead
// worker stays listed (for `slabfarm workers`) but gets nothing until it says hello again. Any
// message counts as heard (touch), also from a dead worker, which stays dead.
// Credits: a WorkRequest sets the worker's open credit level (not a delta: a repeated request
// does not pile up); each assignment uses one. With a cap from the hello, in flight + open
// credits never exceed it, so a request sent before the worker saw its last assignments cannot
// over-commit it.
//
// Ownership: holds its workers by value; Worker pointers stay valid until the registry dies
// (std::map nodes are stable, workers are never erased).
// Thread contract: not synchronised; one thread (the socket loop) uses it through the Scheduler.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "job_spec.h"
#include "slab_key.h"

namespace slabfarm::master {

struct WorkerInfo {
  std::string id;                        // stable per daemon (WorkerHello.worker_id)
  uint32_t threads = 0;
  uint32_t maxSlabsInFlight = 0;         // 0: no cap beyond the credits it asks for
  std::vector<ShaderIdentity> shaders;   // what its own shader path holds
};

// One attempt of one slab on one worker.
struct InFlightSlab {
  SlabKey slab;
  uint32_t attempt = 0;
  auto operator<=>(const InFlightSlab&) const = default;
  bool operator==(const InFlightSlab&) const = default;
};

struct WorkerStatus {
  std::string id;
  bool alive = false;
  uint32_t threads = 0;
  uint32_t slabsInFlight = 0;
  uint32_t credits = 0;               // open credits (usable only while alive)
  int64_t millisecondsSinceHeard = 0;
  std::vector<SlabKey> inFlight;      // its attempts' slabs, in key order (the HTTP side shows them)
};

class WorkerRegistry {
 public:
  using time_point = std::chrono::steady_clock::time_point;
  using duration = std::chrono::steady_clock::duration;

  struct Worker {
    WorkerInfo info;
    bool alive = false;
    time_point lastHeard{};
    uint32_t credits = 0;
    uint64_t readyOrder = 0;       // when it last asked for work: earlier askers are served first
    std::set<InFlightSlab> inFlight;

    // Slabs it may be given now: 0 unless alive; open credits, capped by maxSlabsInFlight.
    uint32_t capacity() const;
    // Whether it holds every one of `required` (same name, same SHA-256).
    bool hasShaders(const std::vector<ShaderIdentity>& required) const;
  };

  // Registers `info.id` or re-registers it (new capabilities, alive, no credits). Returns what
  // it had in flight if it was still alive: a hello means it restarted and forgot them.
  // REQUIRES: !info.id.empty().
  std::vector<InFlightSlab> hello(const WorkerInfo& info, time_point now);

  Worker* find(const std::string& id);
  const Worker* find(const std::string& id) const;

  // Records that `id` was heard. Returns whether it is known and alive.
  bool touch(const std::string& id, time_point now);
  // Sets the open credit level of an alive worker (and touches it). Returns false otherwise.
  bool setCredits(const std::string& id, uint32_t credits, time_point now);

  struct Death {
    std::string worker;
    std::vector<InFlightSlab> lost;  // its in-flight attempts, now cleared
  };
  // Declares dead every alive worker silent for `deadAfter` or more, in id order.
  std::vector<Death> expire(time_point now, duration deadAfter);
  // When the next alive worker would be declared dead if nobody speaks; none if none is alive.
  std::optional<time_point> nextExpiry(duration deadAfter) const;

  // Alive workers with capacity > 0, earliest asker first.
  std::vector<Worker*> ready();
  // Alive workers, in id order.
  std::vector<const Worker*> alive() const;

  // An assignment uses one credit and adds the attempt to the worker's in-flight set.
  // REQUIRES: w.capacity() > 0.
  static void assign(Worker& w, const InFlightSlab& s);
  // The attempt ended (result, failure, refusal, cancel); no-op if it was not in flight.
  void release(const std::string& id, const InFlightSlab& s);

  // Every worker ever seen, in id order.
  std::vector<WorkerStatus> status(time_point now) const;
  const std::map<std::string, Worker>& all() const { return workers_; }

 private:
  std::map<std::string, Worker> workers_;
  uint64_t nextReadyOrder_ = 1;
};

}  // namespace slabfarm::master
