// The shaders this worker offers (shader_inventory.h).
#include "shader_inventory.h"

#include <algorithm>
#include <filesystem>
#include <map>

namespace slabfarm::worker {

namespace fs = std::filesystem;

Result<std::vector<ShaderIdentity>> shaderIdentities(const ShaderSearchPath& searchPath) {
  std::map<std::string, std::string> files;  // name -> the file the loader would open
  for (const std::string& dir : shaderSearchDirectories(searchPath)) {
    std::error_code ec;
    std::vector<fs::path> here;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) here.push_back(it->path());
    std::sort(here.begin(), here.end());
    for (const fs::path& p : here) {
      const std::string fileName = p.filename().string();
      if (fileName.size() <= 3 || p.extension() != ".so") continue;
      // The loader's test (is_regular_file: a link to a regular file counts, as dlopen opens it).
      std::error_code ignored;
      if (!fs::is_regular_file(p, ignored)) continue;
      // The loader tries dir + "/" + name + ".so"; the same string, so the same file.
      files.emplace(fileName.substr(0, fileName.size() - 3), dir + "/" + fileName);
    }
  }
  std::vector<ShaderIdentity> out;
  for (const auto& [name, path] : files) {
    Result<Sha256> digest = sha256OfFile(path);
    if (!digest.ok()) return digest.status().withContext("shader '" + name + "'");
    out.push_back({name, digest.value(), path});
  }
  return out;
}

}  // namespace slabfarm::worker
