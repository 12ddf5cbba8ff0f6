// DemoSceneFile: a temporary .sfdemo file standing for the built-in demo scene, so that a demo
// job can go through the farm (workers build the same scene from it; docs/demo-scene.md). The
// folder holding it is removed when the object goes. Made only when `wanted`.
#pragma once

#include <filesystem>

#include "slabfarm/status.h"

namespace slabfarm::cli {

class DemoSceneFile {
 public:
  explicit DemoSceneFile(bool wanted);
  ~DemoSceneFile();
  DemoSceneFile(const DemoSceneFile&) = delete;
  DemoSceneFile& operator=(const DemoSceneFile&) = delete;

  const Status& status() const { return status_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path folder_, path_;
  Status status_;
};

}  // namespace slabfarm::cli
