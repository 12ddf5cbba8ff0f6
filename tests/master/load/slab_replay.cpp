// SlabReplay (slab_replay.h).
#include "slab_replay.h"

#include <algorithm>
#include <utility>

#include "slabfarm/demo_scene.h"
#include "slabfarm/frame_renderer.h"
#include "slabfarm/slab_result_wire.h"

namespace slabfarm::master::load {

Result<SlabReplay> SlabReplay::render(const RenderSettings& settings) {
  if (settings.slabRows == 0) return Status::invalidArgument("slab replay: the job's slab_rows must be set");
  Result<std::unique_ptr<FrameRenderer>> made = FrameRenderer::create(makeDemoScene(), settings);
  if (!made.ok()) return made.status();
  FrameRenderer& renderer = *made.value();
  SlabReplay out;
  out.perspective_ = renderer.perspective();
  const auto& layers = renderer.layers().layers();
  for (size_t i = 0; i < layers.size(); ++i)
    if (slabCarriesLayer(layers[i])) out.carried_.push_back(uint32_t(i));
  for (int32_t frame = settings.frameFirst; frame <= settings.frameLast; ++frame) {
    if (Status st = renderer.setFrame(frame); !st.isOk()) return st;
    for (uint32_t y0 = 0; y0 < settings.height; y0 += settings.slabRows) {
      const uint32_t y1 = std::min(settings.height, y0 + settings.slabRows);
      Result<SlabResult> slab = renderer.renderSlab(y0, y1);
      if (!slab.ok()) return slab.status();
      out.slabs_.emplace(std::tuple{frame, y0, y1}, std::move(slab).value());
    }
  }
  return out;
}

std::optional<proto::WireMessage> SlabReplay::answer(const v1::SlabAssignment& a) const {
  auto it = slabs_.find({a.frame(), a.y0(), a.y1()});
  if (it == slabs_.end()) return std::nullopt;
  SlabDelivery d;
  d.frame = a.frame();
  d.slabIndex = a.slab_index();
  d.result = it->second;  // encodeSlabResult consumes its rows
  d.perspective = perspective_;
  return encodeSlabResult(a, std::move(d), carried_);
}

}  // namespace slabfarm::master::load
