// Parsing a shader spec (slabfarm/shader_spec.h).
#include "slabfarm/shader_spec.h"

#include <functional>
#include <set>

#include "slabfarm/relative_name.h"

namespace slabfarm {

Result<ShaderSpec> parseShaderSpec(std::string_view text) {
  const std::string quoted = "shader spec '" + std::string(text) + "': ";
  ShaderSpec spec;
  const size_t colon = text.find(':');
  spec.nameOrPath = std::string(text.substr(0, colon));
  if (spec.nameOrPath.empty()) return Status::invalidArgument(quoted + "no shader name or path");
  if (colon == std::string_view::npos) return spec;
  std::string_view rest = text.substr(colon + 1);
  std::set<std::string, std::less<>> seen;
  while (true) {
    const size_t comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos)
      return Status::invalidArgument(quoted + "parameter '" + std::string(item) +
                                     "' is not key=value");
    const std::string key(item.substr(0, eq));
    if (key.empty())
      return Status::invalidArgument(quoted + "parameter '" + std::string(item) + "' has no key");
    if (!seen.insert(key).second)
      return Status::invalidArgument(quoted + "parameter '" + key + "' given twice");
    spec.params.emplace_back(key, std::string(item.substr(eq + 1)));
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return spec;
}

Status checkShaderSpec(const ShaderSpec& spec) {
  if (spec.nameOrPath.empty()) return Status::invalidArgument("shader: no name");
  const std::string shader = "shader " + quotedName(spec.nameOrPath) + ": ";
  std::set<std::string, std::less<>> seen;
  for (const auto& [key, value] : spec.params) {
    if (key.empty()) return Status::invalidArgument(shader + "a parameter without a key");
    if (key.find_first_of(",=") != std::string::npos || value.find(',') != std::string::npos)
      return Status::invalidArgument(shader + "parameter " + quotedName(key) +
                                     ": keys and values must not contain ',' (nor keys '=')");
    if (!seen.insert(key).second)
      return Status::invalidArgument(shader + "parameter " + quotedName(key) + " given twice");
  }
  return Status::ok();
}

bool shaderSpecIsPath(std::string_view s) {
  return s.find('/') != std::string_view::npos ||
         (s.size() >= 3 && s.substr(s.size() - 3) == ".so");
}

}  // namespace slabfarm
