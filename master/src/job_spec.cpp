#include "job_spec.h"

#include <cmath>
#include <set>

namespace slabfarm::master {

namespace {

std::string rows(const SlabSpec& s) {
  return "rows [" + std::to_string(s.y0) + ", " + std::to_string(s.y1) + ")";
}

}  // namespace

Status validateJobSpec(const JobSpec& spec) {
  if (spec.frames.empty()) return Status::invalidArgument("job: no frames");
  std::set<int32_t> seen;
  for (const FrameSpec& f : spec.frames) {
    const std::string where = "job: frame " + std::to_string(f.frame);
    if (!seen.insert(f.frame).second) return Status::invalidArgument(where + ": listed twice");
    if (f.slabs.empty()) return Status::invalidArgument(where + ": no slabs");
    uint32_t next = 0;
    for (size_t i = 0; i < f.slabs.size(); ++i) {
      const SlabSpec& s = f.slabs[i];
      const std::string slab = where + " slab " + std::to_string(i) + ": ";
      if (s.y0 >= s.y1) return Status::invalidArgument(slab + rows(s) + ": empty");
      if (s.y0 != next)
        return Status::invalidArgument(slab + rows(s) + ": must start at row " + std::to_string(next));
      if (!std::isfinite(s.cost) || s.cost < 0)
        return Status::invalidArgument(slab + "cost " + std::to_string(s.cost) + ": must be finite and >= 0");
      next = s.y1;
    }
  }
  std::set<std::string> names;
  for (size_t i = 0; i < spec.shaders.size(); ++i) {
    const ShaderIdentity& sh = spec.shaders[i];
    if (sh.name.empty()) return Status::invalidArgument("job: shader " + std::to_string(i) + ": empty name");
    if (!names.insert(sh.name).second)
      return Status::invalidArgument("job: shader '" + sh.name + "': listed twice");
  }
  return Status::ok();
}

}  // namespace slabfarm::master
