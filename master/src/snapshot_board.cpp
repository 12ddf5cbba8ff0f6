// SnapshotBoard (snapshot_board.h).
#include "snapshot_board.h"

#include <utility>

namespace slabfarm::master {

void SnapshotBoard::publish(std::shared_ptr<const MasterSnapshot> snapshot) {
  std::lock_guard<std::mutex> lock(mutex_);
  latest_.swap(snapshot);
  // The old snapshot is released here, after the lock: a reader may still hold it.
}

std::shared_ptr<const MasterSnapshot> SnapshotBoard::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

}  // namespace slabfarm::master
