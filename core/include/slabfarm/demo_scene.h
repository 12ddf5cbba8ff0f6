// The built-in demo scene (`slabfarm render --demo`): a small set that makes every standard layer
// show something without any input file — a ground, an opaque Phong sphere, a mirror sphere, a
// refractive glass sphere, two Phong-transparent panes one behind the other, a brick-textured
// box on a checker mat, an emissive lamp, a sphere sliding through time 0 (motion blur), fog, and
// a generated lat-long sky (sun disc where the sun light comes from). docs/demo-scene.md lists
// which object shows which layer.
// Textures are PNG bytes generated in memory (Scene::textures[].encoded); nothing is read or
// written. Deterministic: every call returns the same scene, byte for byte.
// Thread contract: pure; safe from any thread.
#pragma once

#include "slabfarm/scene.h"

namespace slabfarm {

// Sizes of the generated textures (pixels), in Scene::textures order.
// `slabfarm render --demo` without a job file renders every standard layer with the shutter
// open this fraction of a frame, so the moving sphere shows motion blur.
constexpr float kDemoShutter = 0.5f;
constexpr int kDemoBrickTextureSize = 256;                   // square, brick box
constexpr int kDemoCheckerWidth = 448, kDemoCheckerHeight = 320;  // 7 x 5 tiles, checker mat
constexpr int kDemoEnvironmentWidth = 512, kDemoEnvironmentHeight = 256;  // lat-long sky

Scene makeDemoScene();

}  // namespace slabfarm
