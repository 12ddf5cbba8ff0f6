// The versions of the wire's two libraries, for `slabfarm --version` and the master's status
// (docs/packaging.md "Version"): libzmq as the process loaded it (zmq_version, so a .deb on a
// newer Debian reports the library it runs with) and protobuf as compiled (the headers'
// GOOGLE_PROTOBUF_VERSION: libprotobuf refuses to run with another major/minor at start-up).
// Pure functions: thread-safe.
#pragma once

#include <string>

namespace slabfarm::proto {

std::string zmqLibraryVersion();       // "4.3.4"
std::string protobufLibraryVersion();  // "3.21.12"

}  // namespace slabfarm::proto
