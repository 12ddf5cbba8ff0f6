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

#include <filesystem>

#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm {

// Sizes of the generated textures (pixels), in Scene::textures order.
// `slabfarm render --demo` without a job file renders every standard layer with the shutter
// open this fraction of a frame, so the moving sphere shows motion blur.
constexpr float kDemoShutter = 0.5f;
constexpr int kDemoBrickTextureSize = 256;                   // square, brick box
constexpr int kDemoCheckerWidth = 448, kDemoCheckerHeight = 320;  // 7 x 5 tiles, checker mat
constexpr int kDemoEnvironmentWidth = 512, kDemoEnvironmentHeight = 256;  // lat-long sky

Scene makeDemoScene();

// A scene file that stands for the built-in demo (so that it can travel to a farm's workers,
// which build the same scene from it): any file named *.sfdemo whose first line is
// kDemoSceneFileLine. loadScene() reads it as makeDemoScene().
inline constexpr const char* kDemoSceneFileLine = "slabfarm built-in demo scene";
inline constexpr const char* kDemoSceneFileExtension = ".sfdemo";
// Writes such a file at `path`.
Status writeDemoSceneFile(const std::filesystem::path& path);

}  // namespace slabfarm
