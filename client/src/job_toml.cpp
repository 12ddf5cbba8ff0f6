// jobToml: render settings as job-file TOML (job_toml.h).
#include "job_toml.h"

#include <cinttypes>
#include <cstdio>
#include <limits>

namespace slabfarm::client {
namespace {

// How the job-file parser types each [render] key (docs/render-settings.md). Every other key
// is written as a string; the round-trip test catches a new integer setting missing here.
enum class TomlType { kString, kInteger, kNumber };

TomlType tomlTypeOf(const std::string& name) {
  for (const char* k : {"subpixels", "slab_rows", "passes", "ray_depth", "depth", "threads", "seed"})
    if (name == k) return TomlType::kInteger;
  if (name == "fps" || name == "shutter") return TomlType::kNumber;
  return TomlType::kString;
}

}  // namespace

std::string tomlString(std::string_view text) {
  std::string out = "\"";
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", unsigned(c));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

Result<std::string> jobToml(const RenderSettings& settings) {
  if (settings.seed > uint64_t(std::numeric_limits<int64_t>::max())) {
    return Status::invalidArgument("seed " + std::to_string(settings.seed) +
                                   ": a job file holds at most " +
                                   std::to_string(std::numeric_limits<int64_t>::max()));
  }
  std::string out = "# written by slabfarm submit (docs/farm.md)\n[render]\n";
  for (const std::string& name : renderSettingNames()) {
    const std::string text = renderSettingText(settings, name);
    // An empty camera means "the scene's first": the parser's default, so leave the key out.
    if (name == "camera" && text.empty()) continue;
    out += name + " = ";
    out += tomlTypeOf(name) == TomlType::kString ? tomlString(text) : text;
    out += '\n';
  }
  for (const ShaderSpec& shader : settings.shaders) {
    out += "\n[[shader]]\nname = " + tomlString(shader.nameOrPath) + "\n";
    if (shader.params.empty()) continue;
    out += "params = { ";
    for (size_t i = 0; i < shader.params.size(); ++i) {
      out += (i ? ", " : "") + tomlString(shader.params[i].first) + " = " +
             tomlString(shader.params[i].second);
    }
    out += " }\n";
  }
  return out;
}

}  // namespace slabfarm::client
