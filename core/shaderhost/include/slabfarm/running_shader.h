// RunningShader: which layer shader's entry point this thread is inside, for the worker's slab
// process (docs/sandbox.md): its crash handler reads runningShaderName() on the faulting thread
// and names that shader in the slab's failure ("shader \"crash\" crashed: SIGSEGV").
// LayerShader sets it around every call into a plug-in; calls nest (a callback that re-enters a
// shader restores the outer name).
//
// Ownership: the name is the LayerShader's (it outlives the call). Thread contract: each thread
// sees only its own value; reading it is async-signal-safe (a thread_local pointer, no lock).
#pragma once

namespace slabfarm {

// The running shader's name on this thread, or nullptr outside every shader call.
const char* runningShaderName() noexcept;

class RunningShader {
 public:
  explicit RunningShader(const char* name) noexcept;
  ~RunningShader();
  RunningShader(const RunningShader&) = delete;
  RunningShader& operator=(const RunningShader&) = delete;

 private:
  const char* previous_;
};

}  // namespace slabfarm
