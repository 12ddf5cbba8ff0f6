// The settings table as markdown (slabfarm/render_settings_doc.h).
#include "slabfarm/render_settings_doc.h"

#include <string_view>

#include "slabfarm/render_setting_table.h"

namespace slabfarm {
namespace {

// Text in a table cell: a '|' would end the cell.
std::string cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string code(std::string_view text) { return "`" + cell(text) + "`"; }

// "`size` (or `width` + `height`)" and "string; `width`, `height`: integer".
void addParts(const RenderSettingDescriptor& whole, std::string& key, std::string& type) {
  std::string names, types;
  for (const RenderSettingDescriptor& part : renderSettingTable()) {
    if (part.partOf == nullptr || std::string_view(part.partOf) != whole.name) continue;
    key += names.empty() ? " (or " : " + ";
    key += code(part.name);
    names += (names.empty() ? "" : ", ") + code(part.name);
    types = tomlTypeName(part.toml);
  }
  if (names.empty()) return;
  key += ")";
  type += "; " + names + ": " + types;
}

}  // namespace

std::string renderSettingsMarkdown() {
  std::string out =
      "| key | flag | TOML type | default | values | what |\n"
      "|---|---|---|---|---|---|\n";
  for (const RenderSettingDescriptor& row : renderSettingTable()) {
    if (row.partOf != nullptr) continue;  // listed with the setting it is part of
    std::string key = code(row.name), type = tomlTypeName(row.toml);
    addParts(row, key, type);
    const std::string flag = code(std::string(row.flag) + " " + row.flagValue);
    const std::string shownDefault = row.defaultShown != nullptr ? cell(row.defaultShown)
                                                             : code(renderSettingDefault(row));
    out += "| " + key + " | " + flag + " | " + type + " | " + shownDefault + " | " +
           cell(renderSettingValues(row)) + " | " + cell(row.doc) + " |\n";
  }
  return out;
}

}  // namespace slabfarm
