// Shader identities: which layer shaders this worker offers (name + SHA-256 of the NAME.so the
// loader would pick), and whether they are the ones a job asks for. A farm job names shaders;
// each worker loads its own files, so the hashes are what makes every slab of a frame come
// from the same code (docs/worker.md).
// Pure functions of the folders' files; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "slabfarm/sha256.h"
#include "slabfarm/layer_shader.h"
#include "slabfarm/status.h"

namespace slabfarm::worker {

struct ShaderIdentity {
  std::string name;  // what a job names (--shader NAME): the file name without ".so"
  Sha256 sha256{};   // of the file
  std::string file;  // the .so it came from; empty in a job's requirement
};

// Every NAME.so in the folders of shaderSearchDirectories(searchPath) (what LayerShader::load
// searches), the first folder holding a name winning as in the loader; sorted by name. Missing
// folders are skipped; an unreadable .so the loader would pick is an error naming it.
Result<std::vector<ShaderIdentity>> shaderIdentities(const ShaderSearchPath& searchPath);

// OK when every required shader is available with the same hash; otherwise the first problem,
// one line: "shader 'glow': this worker has no glow.so" or "shader 'glow': this worker's
// glow.so differs (sha256 ab12cd34.. vs cd34ab12..)" (required first, this worker's second).
Status checkShaders(const std::vector<ShaderIdentity>& required, const std::vector<ShaderIdentity>& available);

}  // namespace slabfarm::worker
