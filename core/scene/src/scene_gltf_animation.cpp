// glTF animation -> Scene animations: translation, rotation and scale channels of nodes in the
// displayed scene, with their interpolation (LINEAR, STEP, CUBICSPLINE); morph weights are
// ignored with a warning.
#include <cmath>

#include "scene_gltf_accessor.h"
#include "scene_gltf_converter.h"

namespace slabfarm::scene_import {

namespace tg = tinygltf;

Status GltfConverter::convertAnimations() {
  for (std::size_t a = 0; a < m_.animations.size(); ++a) {
    const tg::Animation& ga = m_.animations[a];
    const std::string who = "animation " + std::to_string(a);
    Animation anim;
    anim.name = ga.name;
    for (std::size_t c = 0; c < ga.channels.size(); ++c)
      if (Status s = convertChannel(ga, c, who, anim); !s.isOk()) return s;
    if (!anim.channels.empty()) scene_.animations.push_back(std::move(anim));
  }
  return Status::ok();
}

// Channel `c` of `ga` appended to `anim`, unless it animates morph weights or a node outside
// the displayed scene.
Status GltfConverter::convertChannel(const tg::Animation& ga, std::size_t c, const std::string& who, Animation& anim) {
  const tg::AnimationChannel& ch = ga.channels[c];
  const std::string cwho = who + " channel " + std::to_string(c);
  AnimChannel out;
  if (ch.target_path == "translation") out.path = AnimPath::kTranslation;
  else if (ch.target_path == "rotation") out.path = AnimPath::kRotation;
  else if (ch.target_path == "scale") out.path = AnimPath::kScale;
  else if (ch.target_path == "weights") {
    warn("morph weight animation ignored");
    return Status::ok();
  } else return Status::corrupt(cwho + ": unknown target path '" + ch.target_path + "'");
  if (ch.target_node < 0 || static_cast<std::size_t>(ch.target_node) >= m_.nodes.size())
    return Status::corrupt(cwho + ": target node " + std::to_string(ch.target_node) + " does not exist");
  const std::int32_t node = nodeMap_[static_cast<std::size_t>(ch.target_node)];
  if (node < 0) return Status::ok();  // a node outside the displayed scene
  out.node = static_cast<std::uint32_t>(node);
  if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= ga.samplers.size())
    return Status::corrupt(cwho + ": sampler " + std::to_string(ch.sampler) + " does not exist");
  const tg::AnimationSampler& s = ga.samplers[static_cast<std::size_t>(ch.sampler)];
  if (s.interpolation == "LINEAR" || s.interpolation.empty()) out.interpolation = Interpolation::kLinear;
  else if (s.interpolation == "STEP") out.interpolation = Interpolation::kStep;
  else if (s.interpolation == "CUBICSPLINE") out.interpolation = Interpolation::kCubicSpline;
  else return Status::corrupt(cwho + ": unknown interpolation '" + s.interpolation + "'");
  if (Status st = readKeys(s, cwho, out); !st.isOk()) return st;
  anim.channels.push_back(std::move(out));
  return Status::ok();
}

// The sampler's key times (finite, increasing) and values (with CUBICSPLINE's tangents: three
// values a key), as many components as the channel's path takes.
Status GltfConverter::readKeys(const tg::AnimationSampler& s, const std::string& cwho, AnimChannel& out) {
  std::vector<double> in, values;
  if (Status st = readAccessorAs(m_, s.input, 1, in); !st.isOk()) return st.withContext(cwho);
  const int comps = out.path == AnimPath::kRotation ? 4 : 3;
  if (Status st = readAccessorAs(m_, s.output, comps, values); !st.isOk()) return st.withContext(cwho);
  const std::size_t stride = out.interpolation == Interpolation::kCubicSpline ? 3 : 1;
  if (in.empty() || values.size() != in.size() * stride * static_cast<std::size_t>(comps))
    return Status::corrupt(cwho + ": " + std::to_string(in.size()) + " key times but " +
                           std::to_string(values.size() / static_cast<std::size_t>(comps)) + " output values");
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (!std::isfinite(in[k]) || (k > 0 && in[k] < in[k - 1]))
      return Status::corrupt(cwho + ": key times must be finite and increasing");
    out.times.push_back(static_cast<float>(in[k]));
  }
  for (std::size_t k = 0; k < values.size(); k += static_cast<std::size_t>(comps))
    out.values.push_back({static_cast<float>(values[k]), static_cast<float>(values[k + 1]),
                          static_cast<float>(values[k + 2]), comps == 4 ? static_cast<float>(values[k + 3]) : 0.0f});
  return Status::ok();
}

}  // namespace slabfarm::scene_import
