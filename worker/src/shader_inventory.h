// The shader inventory: which layer shaders this worker offers (name + SHA-256 of the NAME.so
// the loader would pick). Whether they are the ones a job asks for is checkShaders
// (slabfarm/shader_identity.h); docs/worker.md.
// Pure functions of the folders' files; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "slabfarm/layer_shader.h"
#include "slabfarm/shader_identity.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

// Every NAME.so in the folders of shaderSearchDirectories(searchPath) (what LayerShader::load
// searches), the first folder holding a name winning as in the loader; sorted by name. Missing
// folders are skipped; an unreadable .so the loader would pick is an error naming it.
Result<std::vector<ShaderIdentity>> shaderIdentities(const ShaderSearchPath& searchPath);

}  // namespace slabfarm::worker
