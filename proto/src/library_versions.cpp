// The wire libraries' versions (library_versions.h).
#include "slabfarm/proto/library_versions.h"

#include <google/protobuf/stubs/common.h>
#include <zmq.h>

namespace slabfarm::proto {

std::string zmqLibraryVersion() {
  int major = 0, minor = 0, patch = 0;
  zmq_version(&major, &minor, &patch);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
}

std::string protobufLibraryVersion() {
  return google::protobuf::internal::VersionString(GOOGLE_PROTOBUF_VERSION);
}

}  // namespace slabfarm::proto
