// TextureSampler: the scene's textures through OpenImageIO's TextureSystem — filtered,
// mip-mapped lookups of material textures and of the lat-long environment map.
//
// Files are read where Scene::textures points; textures embedded in the scene (encoded PNG/JPEG
// bytes) are read from memory. A texture that cannot be read becomes a warning and samples as
// opaque white (so a missing file never fails a render, as other renderers do); the warning
// names the texture and the reason. 8-bit colour images are sRGB (glTF) and are decoded to linear
// after filtering; float images are taken as linear.
// Ownership: owns its TextureSystem (not OIIO's shared one, so renders in one process do not
// share caches or options). Thread contract: sample() and environment() are const and safe from
// any number of threads; creation is single-threaded.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "slabfarm/math.h"
#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm {

class TextureSampler {
 public:
  // Opens every texture of the scene (files checked now, so warnings are known up front).
  static Result<std::unique_ptr<TextureSampler>> create(const Scene& scene);
  ~TextureSampler();
  TextureSampler(const TextureSampler&) = delete;
  TextureSampler& operator=(const TextureSampler&) = delete;

  // Linear RGBA of Scene::textures[texture] at uv (glTF convention: v = 0 is the image's top
  // row; repeat wrap), filtered over the footprint given by the uv derivatives per pixel
  // (zero derivatives = a point lookup of the finest level). An invalid index gives (1,1,1,1).
  Vec4 sample(int32_t texture, Vec2 uv, Vec2 duvdx, Vec2 duvdy) const;
  // Linear RGB of the lat-long texture in the direction (environmentUv of scene.h).
  Vec3 environment(int32_t texture, Vec3 direction) const;

  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  struct Impl;
  TextureSampler();
  std::unique_ptr<Impl> impl_;
  std::vector<std::string> warnings_;
};

}  // namespace slabfarm
