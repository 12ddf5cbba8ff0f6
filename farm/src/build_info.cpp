// BuildInfo (build_info.h): gathers base's and proto's answers.
#include "slabfarm/build_info.h"

#include "slabfarm/proto/library_versions.h"
#include "slabfarm/version.h"

namespace slabfarm {

BuildInfo thisBuild(const std::string& embreeIsa) {
  BuildInfo info;
  info.version = slabfarmVersion();
  info.gitCommit = slabfarmGitCommit();
  info.buildType = slabfarmBuildType();
  info.embreeIsa = embreeIsa.empty() ? "unknown" : embreeIsa;
  info.zmqVersion = proto::zmqLibraryVersion();
  info.protobufVersion = proto::protobufLibraryVersion();
  return info;
}

std::vector<std::pair<std::string, std::string>> buildInfoFields(const BuildInfo& info) {
  return {{"version", info.version},       {"commit", info.gitCommit},   {"build_type", info.buildType},
          {"embree_isa", info.embreeIsa}, {"libzmq", info.zmqVersion}, {"protobuf", info.protobufVersion}};
}

}  // namespace slabfarm
