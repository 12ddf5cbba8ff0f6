// SlabCrashRecord: the one page the worker daemon and its slab process share (a memfd both map,
// docs/sandbox.md): the slab process's crash handler writes there which shader's call was
// running on the faulting thread, and the daemon reads it after the process died — a dying
// process cannot be trusted to send a message, but a store into shared memory before it dies
// survives it.
//
// Ownership: each side maps the page itself. Thread contract: the daemon clears it before a
// slab is sent and reads it only after waitpid reported the death; the handler is the only
// writer meanwhile (a second crashing thread may overwrite it: either name is a shader that
// crashed).
#pragma once

#include <cstddef>

namespace slabfarm::worker {

struct SlabCrashRecord {
  char shader[248];  // the running shader's name, NUL-terminated (truncated); empty: none
  int signal;        // the signal the handler saw
};
inline constexpr size_t kSlabCrashRecordBytes = 4096;
static_assert(sizeof(SlabCrashRecord) <= kSlabCrashRecordBytes);

}  // namespace slabfarm::worker
