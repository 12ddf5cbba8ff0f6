// jobToml: render settings as job-file TOML (slabfarm/job_toml.h).
#include "slabfarm/job_toml.h"

#include <cstdio>
#include <limits>

#include "setting_text.h"
#include "slabfarm/render_setting_table.h"

namespace slabfarm {
namespace {

// An integer row's text as a TOML integer, or why TOML cannot hold it.
Result<std::string> tomlInteger(const RenderSettingDescriptor& row, const std::string& text) {
  int64_t value = 0;
  bool overflow = false;
  if (settings_text::parseWholeNumber(text, value, overflow) && !overflow) return text;
  return Status::invalidArgument(std::string(row.name) + " " + text + ": a job file holds at most " +
                                 std::to_string(std::numeric_limits<int64_t>::max()));
}

}  // namespace

std::string tomlString(std::string_view text, bool shortEscapes) {
  std::string out = "\"";
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (shortEscapes && (c == '\n' || c == '\t' || c == '\r')) {
      out += c == '\n' ? "\\n" : c == '\t' ? "\\t" : "\\r";
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04X", unsigned(c));
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

Result<std::string> jobToml(const RenderSettings& settings) {
  std::string out = "# written by slabfarm (docs/render-settings.md)\n[render]\n";
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    if (row.partOf != nullptr) continue;  // written as the setting it is part of
    const std::string text = row.text(settings);
    std::string value;
    if (row.toml == TomlType::kInteger) {
      Result<std::string> integer = tomlInteger(row, text);
      if (!integer.ok()) return integer.status();
      value = integer.value();
    } else {
      // A number's shortest text ("24", "0.5", "1e-05") is a TOML integer or float.
      value = row.toml == TomlType::kNumber ? text : tomlString(text);
    }
    out += std::string(row.name) + " = " + value + "\n";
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

}  // namespace slabfarm
