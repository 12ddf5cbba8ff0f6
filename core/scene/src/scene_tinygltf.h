// Private: includes Debian's tinygltf 2.7 header with the one configuration every translation
// unit must share (the macros change TinyGLTF's members). Images stay encoded: no stb_image,
// no external image reads; textures are decoded later by the texture system (OpenImageIO).
// tinygltf uses nlohmann::json from nlohmann-json3-dev, as Debian's package expects.
#pragma once

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
