// ShaderSpec: which layer shader a job applies and with what parameters — a setting, as a job
// file's [[shader]] table, a `--shader NAME|PATH[:key=value,...]` flag and the wire carry it.
// The shader host (layer_shader.h) loads what a spec names.
// Plain copyable data; parseShaderSpec is pure.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "slabfarm/status.h"

namespace slabfarm {

// "NAME:key=value,key2=value2" (or "PATH:..."): what a job or --shader names.
struct ShaderSpec {
  std::string nameOrPath;
  std::vector<std::pair<std::string, std::string>> params;  // in the text's order
};
// Splits at the first ':' and then at ',' and each item's first '='. Errors: empty name,
// an item without '=' or with an empty key, a repeated key.
Result<ShaderSpec> parseShaderSpec(std::string_view text);

// What parseShaderSpec guarantees, for a spec built otherwise (read from the wire): a name, and
// parameters whose text form "NAME:key=value,..." reads back the same — each with a key, no ','
// in keys or values, no '=' in keys, no key twice. Errors: "shader: no name", "shader 'glow':
// a parameter without a key", "shader 'glow': parameter 'a=b': keys and values must not contain
// ',' (nor keys '=')", "shader 'glow': parameter 'radius' given twice".
Status checkShaderSpec(const ShaderSpec& spec);

// Whether a spec names a file (contains '/' or ends in ".so") rather than a name to search.
bool shaderSpecIsPath(std::string_view nameOrPath);

}  // namespace slabfarm
