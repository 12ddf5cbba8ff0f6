// CurrentCall: sets a thread_local "call in progress" pointer for one scope and restores the
// previous value after it. The API's host callbacks (HostLayerCreateProc, HostLayerShade,
// HostLayersReadProc, HostLayersWriteSlabLineProc, ...) take no context argument, so each finds
// its call through a thread_local that the host sets around the one shader call that hands the
// callback out; the API allows callbacks only on that thread and during that call.
// Thread contract: touches only the calling thread's variable; nests.
#pragma once

namespace slabfarm {

template <class Call>
class CurrentCall {
 public:
  CurrentCall(Call*& slot, Call* call) : slot_(slot), previous_(slot) { slot_ = call; }
  ~CurrentCall() { slot_ = previous_; }
  CurrentCall(const CurrentCall&) = delete;
  CurrentCall& operator=(const CurrentCall&) = delete;

 private:
  Call*& slot_;
  Call* previous_;
};

}  // namespace slabfarm
