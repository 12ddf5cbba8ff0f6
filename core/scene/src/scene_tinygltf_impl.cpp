// The one translation unit that compiles tinygltf's implementation (see scene_tinygltf.h).
#define TINYGLTF_IMPLEMENTATION
#include "scene_tinygltf.h"
