// ShaderIdentity: a layer shader by name and by the SHA-256 of its .so. A farm job names shaders;
// each worker loads its own files, so the hashes are what makes every slab of a frame come from
// the same code: two workers "have glow" only if the bytes match (docs/worker.md). The master
// records the identities a job requires and the ones each worker offers; the worker checks an
// assignment's requirement against what it holds.
// Plain values; checkShaders is a pure function.
#pragma once

#include <string>
#include <vector>

#include "slabfarm/sha256.h"
#include "slabfarm/status.h"

namespace slabfarm {

struct ShaderIdentity {
  std::string name;  // what a job names (--shader NAME): the file name without ".so"
  Sha256 sha256{};   // of the file
  std::string file;  // where this process found it; empty when it came over the wire
  // The same shader: the same name and the same bytes (where it lies is not part of it).
  bool operator==(const ShaderIdentity& other) const { return name == other.name && sha256 == other.sha256; }
};

// OK when every required shader is available with the same hash; otherwise the first problem,
// one line: "shader 'glow': this worker has no glow.so" or "shader 'glow': this worker's
// glow.so differs (sha256 ab12cd34.. vs cd34ab12..)" (required first, this worker's second).
Status checkShaders(const std::vector<ShaderIdentity>& required, const std::vector<ShaderIdentity>& available);

}  // namespace slabfarm
