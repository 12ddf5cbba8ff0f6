// DemoSceneFile (see demo_scene_file.h).
#include "demo_scene_file.h"

#include <unistd.h>

#include <string>
#include <system_error>

#include "slabfarm/demo_scene.h"

namespace slabfarm::cli {

DemoSceneFile::DemoSceneFile(bool wanted) {
  if (!wanted) return;
  std::error_code ec;
  folder_ = std::filesystem::temp_directory_path(ec) / ("slabfarm-demo-" + std::to_string(::getpid()));
  std::filesystem::create_directories(folder_, ec);
  if (ec) {
    status_ = Status::ioError(folder_.string() + ": " + ec.message());
    return;
  }
  path_ = folder_ / (std::string("demo") + kDemoSceneFileExtension);
  status_ = writeDemoSceneFile(path_);
}

DemoSceneFile::~DemoSceneFile() {
  std::error_code ec;
  if (!folder_.empty()) std::filesystem::remove_all(folder_, ec);
}

}  // namespace slabfarm::cli
