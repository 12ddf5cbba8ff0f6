// The files a scene needs (scene_references.h).
#include "slabfarm/scene_references.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>

#include "slabfarm/relative_name.h"
#include "slabfarm/text.h"

namespace slabfarm {

namespace fs = std::filesystem;

namespace {

std::string lowerExtension(const fs::path& file) {
  std::string e = file.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

std::string readAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The JSON text of a .gltf, or of a .glb's first chunk; empty when the file is neither.
std::string gltfJson(const fs::path& file, const std::string& bytes) {
  if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) {
    if (bytes.size() < 20) return {};
    uint32_t length = 0, type = 0;
    std::memcpy(&length, bytes.data() + 12, 4);  // little-endian on every host we build for
    std::memcpy(&type, bytes.data() + 16, 4);
    if (type != 0x4E4F534Au || length > bytes.size() - 20) return {};
    return bytes.substr(20, length);
  }
  return lowerExtension(file) == ".gltf" ? bytes : std::string();
}

class Collector {
 public:
  explicit Collector(fs::path sceneFile) : sceneFile_(std::move(sceneFile)), dir_(sceneFile_.parent_path()) {}

  void add(const fs::path& file, std::string what) {
    const fs::path normal = file.lexically_normal();
    if (normal == sceneFile_ || !seen_.insert(normal).second) return;
    out_.files.push_back({normal, std::move(what)});
  }
  // A reference as the scene file writes it, relative to the scene's folder.
  Status addRelative(const std::string& reference, const std::string& what) {
    if (fs::path(reference).is_absolute())
      return Status::invalidArgument(sceneFile_.string() + ": " + what + " " + quotedName(reference) +
                                     ": an absolute path; a farm scene must refer to its files "
                                     "relatively (copy the file beside the scene)");
    add(dir_ / reference, what + " " + quotedName(reference));
    return Status::ok();
  }

  const fs::path& sceneFile() const { return sceneFile_; }
  const fs::path& dir() const { return dir_; }
  SceneReferences take() { return std::move(out_); }

 private:
  fs::path sceneFile_, dir_;
  std::set<fs::path> seen_;
  SceneReferences out_;
};

// Every external buffer and image URI: tinygltf reads all of them, used by a material or not.
// glTF 2.0 lists them in arrays, glTF 1.0 (which core hands to Assimp) in objects.
Status addGltfUris(Collector& c, const std::string& jsonText) {
  const nlohmann::json doc = nlohmann::json::parse(jsonText, nullptr, false);
  if (!doc.is_object()) return Status::ok();  // loadScene read it, so this is not reached
  for (const char* key : {"buffers", "images"}) {
    const auto list = doc.find(key);
    if (list == doc.end() || !(list->is_array() || list->is_object())) continue;
    size_t index = 0;
    for (const auto& item : *list) {
      const std::string what = std::string(key == std::string("buffers") ? "buffer " : "image ") +
                               std::to_string(index++) + " uri";
      if (!item.is_object()) continue;
      const auto uri = item.find("uri");
      if (uri == item.end() || !uri->is_string()) continue;
      const std::string text = uri->get<std::string>();
      if (text.empty() || text.rfind("data:", 0) == 0) continue;
      // Decoded as core's glTF importer decodes it (text.h), so both find the same file.
      if (Status s = c.addRelative(percentDecode(text), what); !s.isOk()) return s;
    }
  }
  return Status::ok();
}

// mtllib lines, read as Assimp 5.2 reads them: the rest of the line is one file name, opened
// relative to the OBJ's folder; when one is missing Assimp falls back to `<name>.mtl` beside
// the OBJ, so that one goes along too when it exists.
Status addObjMaterialLibraries(Collector& c, const std::string& text) {
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (line.size() < 7 || line.substr(0, 6) != "mtllib" || (line[6] != ' ' && line[6] != '\t')) continue;
    line.remove_prefix(7);
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.remove_suffix(1);
    if (line.empty()) continue;
    std::string name(line);
    std::replace(name.begin(), name.end(), '\\', '/');
    // Assimp prefixes the OBJ's folder even to an absolute name, so it never opens one as
    // written: such a line ends in the fallback below, like Assimp.
    if (!fs::path(name).is_absolute()) c.add(c.dir() / name, "mtllib " + quotedName(name));
  }
  const std::string objName = c.sceneFile().filename().string();
  const fs::path fallback = c.dir() / (objName.substr(0, objName.size() - 3) + "mtl");
  std::error_code ec;
  if (fs::is_regular_file(fallback, ec)) c.add(fallback, "mtllib fallback " + quotedName(fallback.filename().string()));
  return Status::ok();
}

}  // namespace

Result<SceneReferences> sceneReferences(const fs::path& sceneFile, const Scene& scene) {
  Collector c(sceneFile.lexically_normal());
  const std::string bytes = readAll(sceneFile);
  const std::string json = gltfJson(sceneFile, bytes);
  const bool gltf = !json.empty();
  if (gltf) {
    if (Status s = addGltfUris(c, json); !s.isOk()) return s;
  } else if (lowerExtension(sceneFile) == ".obj") {
    if (Status s = addObjMaterialLibraries(c, bytes); !s.isOk()) return s;
  }
  for (size_t i = 0; i < scene.textures.size(); ++i) {
    const Texture& t = scene.textures[i];
    if (t.path.empty()) continue;
    const fs::path file = t.path.is_absolute() ? t.path : c.dir() / t.path;
    // glTF textures are the images above (their URIs were checked there); for Assimp's formats
    // Texture::name is the reference as written, so an absolute one that was used is refused.
    if (!gltf) {
      std::string written = t.name;
      std::replace(written.begin(), written.end(), '\\', '/');
      if (fs::path(written).is_absolute() && fs::path(written).lexically_normal() == file.lexically_normal())
        return Status::invalidArgument(sceneFile.string() + ": texture " + quotedName(t.name) +
                                       ": an absolute path; a farm scene must refer to its files "
                                       "relatively (copy the file beside the scene)");
    }
    c.add(file, "texture " + std::to_string(i) + " " + quotedName(t.name));
  }
  return c.take();
}

}  // namespace slabfarm
