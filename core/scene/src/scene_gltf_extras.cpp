// scenes[i].extras.slabfarm = {"fog": {...}, "ambient": [r, g, b], "environment": {...}}: what
// glTF has no standard for (docs/scene-import.md §7), read into the Scene's fog, ambient and
// environment. Errors name the key ("scene 0 extras.slabfarm.fog.density: not a number >= 0").
#include "scene_gltf_converter.h"

namespace slabfarm::scene_import {
namespace {

namespace tg = tinygltf;

// An array of 3 numbers >= 0.
Status colourAt(const tg::Value& v, const std::string& where, Vec3& out) {
  if (v.ArrayLen() != 3) return Status::corrupt(where + ": not an array of 3 numbers");
  float c[3];
  for (int i = 0; i < 3; ++i) {
    const tg::Value& e = v.Get(i);
    if (!e.IsNumber() || !(e.GetNumberAsDouble() >= 0))
      return Status::corrupt(where + ": component " + std::to_string(i) + " not a number >= 0");
    c[i] = static_cast<float>(e.GetNumberAsDouble());
  }
  out = {c[0], c[1], c[2]};
  return Status::ok();
}

Status readFog(const tg::Value& f, const std::string& who, Fog& fog) {
  if (!f.IsObject()) return Status::corrupt(who + ".fog: not an object");
  const std::string mode = f.Has("mode") && f.Get("mode").IsString() ? f.Get("mode").Get<std::string>() : "exponential";
  if (mode == "exponential") fog.mode = FogMode::kExponential;
  else if (mode == "exponential2") fog.mode = FogMode::kExponential2;
  else if (mode == "linear") fog.mode = FogMode::kLinear;
  else if (mode == "none") fog.mode = FogMode::kNone;
  else return Status::corrupt(who + ".fog.mode '" + mode + "': not exponential, exponential2, linear or none");
  fog.density = static_cast<float>(gltfNumber(f, "density", 0));
  fog.nearDistance = static_cast<float>(gltfNumber(f, "near", 0));
  fog.farDistance = static_cast<float>(gltfNumber(f, "far", 100));
  if (!(fog.density >= 0)) return Status::corrupt(who + ".fog.density: not a number >= 0");
  if (f.Has("color")) return colourAt(f.Get("color"), who + ".fog.color", fog.color);
  return Status::ok();
}

Status readEnvironment(const tg::Value& e, const std::string& who, Environment& environment) {
  if (!e.IsObject()) return Status::corrupt(who + ".environment: not an object");
  if (e.Has("color"))
    if (Status st = colourAt(e.Get("color"), who + ".environment.color", environment.color); !st.isOk()) return st;
  environment.intensity = static_cast<float>(gltfNumber(e, "intensity", 1));
  if (!(environment.intensity >= 0)) return Status::corrupt(who + ".environment.intensity: not a number >= 0");
  return Status::ok();
}

}  // namespace

Status GltfConverter::convertSceneExtras() {
  if (m_.scenes.empty()) return Status::ok();
  const int si = m_.defaultScene >= 0 ? m_.defaultScene : 0;
  const tg::Value& extras = m_.scenes[static_cast<std::size_t>(si)].extras;
  if (!extras.IsObject() || !extras.Has("slabfarm")) return Status::ok();
  const tg::Value& ours = extras.Get("slabfarm");
  const std::string who = "scene " + std::to_string(si) + " extras.slabfarm";
  if (!ours.IsObject()) return Status::corrupt(who + ": not an object");
  if (ours.Has("ambient"))
    if (Status st = colourAt(ours.Get("ambient"), who + ".ambient", scene_.ambient); !st.isOk()) return st;
  if (ours.Has("fog"))
    if (Status st = readFog(ours.Get("fog"), who, scene_.fog); !st.isOk()) return st;
  if (ours.Has("environment"))
    if (Status st = readEnvironment(ours.Get("environment"), who, scene_.environment); !st.isOk()) return st;
  return Status::ok();
}

}  // namespace slabfarm::scene_import
