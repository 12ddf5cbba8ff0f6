// SlabReplay: every slab of a small job rendered beforehand with core, exactly as a worker
// renders it (FrameRenderer::renderSlab, the layers slabCarriesLayer), so that simulated
// workers (simulated_workers.h) answer their assignments with results the master accepts and
// stitches into the in-process render's bytes, at no render cost while the load runs.
//
// Ownership: owns the rendered slabs; answer() copies one into a new message.
// Thread contract: render() on one thread; afterwards answer() is const and may be called
// from any thread.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <tuple>
#include <vector>

#include "slabfarm/proto/wire_codec.h"
#include "slabfarm/render_settings.h"
#include "slabfarm/slab_result.h"
#include "slabfarm/status.h"
#include "slabfarm/v1/farm.pb.h"

namespace slabfarm::master::load {

class SlabReplay {
 public:
  // Frames settings.frameFirst..frameLast of the demo scene, rows in slabs of settings.slabRows
  // (which must be set: the master slices the same way).
  static Result<SlabReplay> render(const RenderSettings& settings);

  // The `result` message for the assignment (its frame and rows), or nullopt for rows this
  // replay did not render.
  std::optional<proto::WireMessage> answer(const v1::SlabAssignment& assignment) const;
  size_t slabs() const { return slabs_.size(); }

 private:
  std::map<std::tuple<int32_t, uint32_t, uint32_t>, SlabResult> slabs_;  // (frame, y0, y1)
  std::vector<uint32_t> carried_;  // registry indices whose rows travel
  bool perspective_ = true;
};

}  // namespace slabfarm::master::load
