// CameraRays: world-space rays of a scene camera through film positions of an image.
//
// Film positions are in pixels of the output image: (0, 0) is the top-left corner of the top-left
// pixel, x to the right, y down; a pixel's centre is (x + 0.5, y + 0.5). The camera sits at its
// node's origin and looks down the node's -Z with +Y up (scene.h). Perspective uses the vertical
// full angle Camera::verticalFov(image aspect); orthographic uses ymag as the half height and
// ymag * image aspect as the half width (the image's aspect governs, as for perspective).
// Rays start on the near plane (tnear) and end on the far plane (tfar, may be infinite); their
// direction is unit length, so t is a world distance.
// Plain value, built once per frame and camera: pure and deterministic, safe from any thread.
#pragma once

#include <cstdint>

#include "ray_scene.h"
#include "slabfarm/math.h"
#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm {

class CameraRays {
 public:
  // `world`: the camera node's world transform at the ray time (worldTransforms()[camera.node]).
  static Result<CameraRays> make(const Camera& camera, const Mat4& world, std::uint32_t width, std::uint32_t height);
  // The ray through film position (x, y), carrying ray time `time` (shutter fraction).
  Ray at(float x, float y, float time = 0) const;
  // The film position (pixels) where world point p appears; false when p is not in front of
  // the camera (behind it, or on the eye plane of a perspective camera).
  bool project(Vec3 p, float& x, float& y) const;

 private:
  CameraRays() = default;
  Mat4 world_;
  Mat4 worldInverse_;
  bool ortho_ = false;
  float width_ = 1, height_ = 1;
  float halfW_ = 1, halfH_ = 1;  // perspective: tan of the half angles; ortho: half extents
  float znear_ = 0, zfar_ = 0;
  Vec3 eye_{0, 0, 0};  // world_ applied to the camera's origin: every perspective ray's origin
  bool farInfinite_ = false;
};

}  // namespace slabfarm
