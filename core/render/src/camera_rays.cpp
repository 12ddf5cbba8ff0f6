// CameraRays: film position -> camera-space ray -> world space.
#include "camera_rays.h"

#include <cmath>
#include <limits>
#include <string>

namespace slabfarm {

Result<CameraRays> CameraRays::make(const Camera& camera, const Mat4& world, std::uint32_t width,
                                    std::uint32_t height) {
  const std::string what = "camera '" + camera.name + "'";
  if (width == 0 || height == 0)
    return Status::invalidArgument(what + ": image size " + std::to_string(width) + "x" + std::to_string(height));
  const float d = determinant3(world);
  if (!(std::isfinite(d) && std::fabs(d) > 1e-12f))
    return Status::invalidArgument(what + ": world transform is singular or not finite");
  if (!(camera.znear >= 0) || !(camera.zfar > camera.znear))
    return Status::invalidArgument(what + ": clip range [" + std::to_string(camera.znear) + ", " +
                                   std::to_string(camera.zfar) + "] is empty");
  CameraRays c;
  c.world_ = world;
  c.worldInverse_ = inverseAffine(world);
  c.width_ = static_cast<float>(width);
  c.height_ = static_cast<float>(height);
  const float aspect = c.width_ / c.height_;
  c.ortho_ = camera.projection == Projection::kOrthographic;
  if (c.ortho_) {
    if (!(camera.ymag > 0 && std::isfinite(camera.ymag)))
      return Status::invalidArgument(what + ": orthographic ymag " + std::to_string(camera.ymag) + " not > 0");
    c.halfH_ = camera.ymag;
  } else {
    const float fov = camera.verticalFov(aspect);
    if (!(fov > 0 && fov < 3.14159f))
      return Status::invalidArgument(what + ": vertical field of view " + std::to_string(fov) + " rad not in (0, pi)");
    c.halfH_ = std::tan(fov / 2);
  }
  c.halfW_ = c.halfH_ * aspect;
  c.znear_ = camera.znear;
  c.zfar_ = camera.zfar;
  c.eye_ = transformPoint(c.world_, Vec3{0, 0, 0});
  c.farInfinite_ = std::isinf(c.zfar_);
  return c;
}

Ray CameraRays::at(float x, float y, float time) const {
  // Screen coordinates in [-1, 1], +y up.
  const float sx = 2 * x / width_ - 1;
  const float sy = 1 - 2 * y / height_;
  Ray r;
  r.time = time;
  Vec3 dirCam, orgCam;
  if (ortho_) {
    orgCam = {sx * halfW_, sy * halfH_, 0};
    dirCam = {0, 0, -1};
  } else {
    dirCam = {sx * halfW_, sy * halfH_, -1};  // z = -1: scaled by znear it lands on the near plane
  }
  r.origin = ortho_ ? transformPoint(world_, orgCam) : eye_;  // a pinhole's rays share its eye
  const Vec3 dirWorld = transformVector(world_, dirCam);
  const float len = length(dirWorld);  // world length of a camera-space step of 1 in depth
  r.direction = dirWorld / len;
  r.tnear = znear_ * len;
  r.tfar = farInfinite_ ? std::numeric_limits<float>::infinity() : zfar_ * len;
  return r;
}

bool CameraRays::project(Vec3 p, float& x, float& y) const {
  const Vec3 c = transformPoint(worldInverse_, p);
  float sx, sy;
  if (ortho_) {
    sx = c.x / halfW_;
    sy = c.y / halfH_;
  } else {
    if (!(c.z < 0)) return false;
    sx = c.x / (-c.z * halfW_);
    sy = c.y / (-c.z * halfH_);
  }
  x = (sx + 1) * 0.5f * width_;
  y = (1 - sy) * 0.5f * height_;
  return std::isfinite(x) && std::isfinite(y);
}

}  // namespace slabfarm
