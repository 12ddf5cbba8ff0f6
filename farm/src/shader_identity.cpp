// Whether a worker holds the shaders a job requires (slabfarm/shader_identity.h).
#include "slabfarm/shader_identity.h"

#include <algorithm>

namespace slabfarm {

Status checkShaders(const std::vector<ShaderIdentity>& required, const std::vector<ShaderIdentity>& available) {
  for (const ShaderIdentity& r : required) {
    auto it = std::find_if(available.begin(), available.end(), [&](const ShaderIdentity& a) { return a.name == r.name; });
    if (it == available.end())
      return Status::unsupported("shader '" + r.name + "': this worker has no " + r.name + ".so");
    if (it->sha256 != r.sha256)
      return Status::unsupported("shader '" + r.name + "': this worker's " + r.name + ".so differs (sha256 " +
                                 shortHex(r.sha256) + ".. vs " + shortHex(it->sha256) + "..)");
  }
  return Status::ok();
}

}  // namespace slabfarm
