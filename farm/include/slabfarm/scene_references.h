// Scene references: the files a scene file needs besides itself, found the way the importers
// find them (core's loadScene) — a glTF's external buffers and images, an OBJ's mtllib files,
// and every external texture the loaded Scene uses (Scene::textures[i].path). These are what a
// scene bundle must carry for a worker to load the same scene (docs/worker.md).
// Pure function of the files; thread-safe.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "slabfarm/scene.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct SceneReference {
  std::filesystem::path file;  // absolute, lexically normal; may not exist
  std::string what;            // for messages: "image 1 'tex/wood.png'", "mtllib 'a.mtl'"
};

struct SceneReferences {
  std::vector<SceneReference> files;  // each file once, in the order found
};

// `sceneFile` must be absolute; `scene` is loadScene(sceneFile)'s result. A reference written as
// an absolute path is an error (a worker would read that path on its own machine, not the
// bundled copy): "scene.gltf: image 0 uri '/mnt/wood.png': an absolute path; ...". Assimp's
// fallback (an absolute texture path that does not exist, replaced by the file of that name
// beside the scene) is the beside file, which is relative and fine.
Result<SceneReferences> sceneReferences(const std::filesystem::path& sceneFile, const Scene& scene);

}  // namespace slabfarm
