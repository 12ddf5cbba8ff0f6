#include "submit_limits.h"

#include <algorithm>
#include <string>

#include "slabfarm/job_settings_wire.h"

namespace slabfarm::master {
namespace {

constexpr uint64_t kMaxPayloadFrame = uint64_t(512) << 20;  // the codec's default: a slab result's rows

}  // namespace

Status checkSubmitLimits(const v1::JobSubmit& s, const MasterLimits& limits) {
  Result<RenderSettings> settings = jobSubmitSettings(s);
  if (!settings.ok()) return settings.status();
  const RenderSettings& r = settings.value();
  if (Status st = validateRenderSettings(r); !st.isOk()) return st;
  if (Status st = checkJobLimits(r, limits.job); !st.isOk()) return st;
  // A slab height the job sets is a slab result the message limit must carry (raw rows at
  // most); the master's own cuts keep them within MasterOptions::maxResultBytes.
  if (r.slabRows > 0) {
    RenderSettings slab = r;
    slab.height = std::min(r.slabRows, r.height);
    if (const uint64_t bytes = frameBytes(slab); bytes > limits.maxMessageBytes)
      return Status::invalidArgument("slab_rows " + std::to_string(r.slabRows) + ", size " + std::to_string(r.width) +
                                     "x" + std::to_string(r.height) + ": a slab result of up to " +
                                     std::to_string(bytes) + " bytes exceeds max-message-bytes (" +
                                     byteCountText(limits.maxMessageBytes) + ")");
  }
  const v1::BundleRef& b = s.bundle();
  for (const auto& [what, bytes] : {std::pair{"scene bundle", b.size()}, std::pair{"bundle manifest", b.manifest_size()}})
    if (bytes > limits.maxBundleBytes)
      return Status::invalidArgument(std::string("submit: a ") + what + " of " + std::to_string(bytes) +
                                     " bytes exceeds max-bundle-bytes (" + byteCountText(limits.maxBundleBytes) + ")");
  return Status::ok();
}

proto::WireLimits wireLimitsOf(const MasterLimits& limits) {
  proto::WireLimits w;
  w.maxTotalBytes = size_t(limits.maxMessageBytes);
  w.maxFrameBytes = size_t(std::min(limits.maxMessageBytes, kMaxPayloadFrame));
  return w;
}

}  // namespace slabfarm::master
