// Facts about the machine this worker runs on, for its default id and its hello.
// Pure functions of the host; thread-safe.
#pragma once

#include <cstdint>
#include <string>

namespace slabfarm::worker {

// gethostname(), or "localhost" when it has none.
std::string thisHostName();
// Physical memory in bytes, 0 when the system does not say.
uint64_t thisHostMemory();

}  // namespace slabfarm::worker
