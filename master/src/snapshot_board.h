// SnapshotBoard: where the loop publishes the latest MasterSnapshot and the HTTP threads pick it
// up. Publishing swaps one shared pointer under a mutex (nanoseconds on the loop); a reader
// keeps the snapshot it got alive for as long as it serialises it.
// Ownership: holds the latest snapshot; readers share it. Thread contract: any thread.
#pragma once

#include <memory>
#include <mutex>

#include "master_snapshot.h"

namespace slabfarm::master {

class SnapshotBoard {
 public:
  void publish(std::shared_ptr<const MasterSnapshot> snapshot);
  // The latest published snapshot; an empty one before the first publication.
  std::shared_ptr<const MasterSnapshot> latest() const;

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const MasterSnapshot> latest_ = std::make_shared<const MasterSnapshot>();
};

}  // namespace slabfarm::master
