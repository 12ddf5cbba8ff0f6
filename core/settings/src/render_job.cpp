// Reading job files (slabfarm/render_job.h, docs/render-settings.md): the [render] keys are
// the settings table's rows. toml++ throws on syntax errors; the throw is caught here and never
// leaves this file.
#include "slabfarm/render_job.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <limits>
#include <system_error>
#include <utility>

#include "setting_text.h"
#include "slabfarm/job_toml.h"
#include "slabfarm/render_setting_table.h"

namespace slabfarm {
namespace {

using settings_text::shortestText;
using settings_text::trimBlanks;

Status bad(std::string reason) { return Status::invalidArgument(std::move(reason)); }

// ---- job files ----

uint32_t lineOf(const toml::node& node) { return node.source().begin.line; }
uint32_t lineOf(const toml::key& key) { return key.source().begin.line; }

// A string as TOML would write it, for messages: every control character as \u00XX, so that a
// tab or a newline shows.
std::string messageString(std::string_view text) { return tomlString(text, false); }

// A TOML value as it would be written, on one line, for messages.
std::string valueText(const toml::node& node) {
  if (const auto* v = node.as_integer()) return std::to_string(v->get());
  if (const auto* v = node.as_floating_point()) {
    const double d = v->get();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    std::string text = shortestText(d);
    // TOML floats always show as floats ("24.0", not "24").
    if (text.find_first_of(".e") == std::string::npos) text += ".0";
    return text;
  }
  if (const auto* v = node.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = node.as_string()) return messageString(v->get());
  if (const auto* v = node.as_array()) {
    std::string text = "[";
    for (size_t i = 0; i < v->size(); ++i) text += (i ? ", " : "") + valueText(*v->get(i));
    return text + "]";
  }
  if (node.is_table()) return "{...}";
  return "a date/time";
}

// What the job parser's messages need: the file name, and per entry its dotted key and line.
class JobErrors {
 public:
  explicit JobErrors(const std::string& name) : name_(name) {}
  Status at(uint32_t line, const std::string& message) const {
    return bad(line > 0 ? name_ + ":" + std::to_string(line) + ": " + message
                        : name_ + ": " + message);
  }
  // "job.toml:4: render.subpixels = 9: must be 1..8"
  Status value(const toml::node& node, const std::string& key, const std::string& reason) const {
    return at(lineOf(node), key + " = " + valueText(node) + ": " + reason);
  }

 private:
  const std::string& name_;
};

// A table's entries in file order, so the first error reported is the first in the file
// (toml++ keeps keys sorted).
std::vector<std::pair<const toml::key*, const toml::node*>> entriesInFileOrder(
    const toml::table& table) {
  std::vector<std::pair<const toml::key*, const toml::node*>> entries;
  for (auto&& [k, v] : table) entries.emplace_back(&k, &v);
  std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
    const auto& pa = a.first->source().begin;
    const auto& pb = b.first->source().begin;
    return pa.line != pb.line ? pa.line < pb.line : pa.column < pb.column;
  });
  return entries;
}

// A layers array as the list text ("diffuse,uv"; [] is "none").
Result<std::string> listText(const toml::array& list) {
  if (list.empty()) return std::string("none");  // [] asks for no layers, like "none"
  std::string text;
  for (size_t i = 0; i < list.size(); ++i) {
    const auto* s = list.get(i)->as_string();
    if (s == nullptr) return bad("must be a string or an array of strings");
    // A name with a comma inside would pass as two names: not a name at all.
    if (s->get().find(',') != std::string::npos || trimBlanks(s->get()).empty())
      return bad("element " + messageString(s->get()) + " is not a layer name");
    text += (i ? "," : "") + s->get();
  }
  return text;
}

// The value's text form for its row's parser, or why its TOML type is wrong.
Result<std::string> textOf(const toml::node& node, TomlType type) {
  const auto* str = node.as_string();
  const auto* integer = node.as_integer();
  switch (type) {
    case TomlType::kInteger:
      if (integer != nullptr) return std::to_string(integer->get());
      return bad("must be an integer");
    case TomlType::kNumber:
      if (integer != nullptr) return std::to_string(integer->get());
      if (const auto* f = node.as_floating_point()) return shortestText(f->get());
      return bad("must be a number");
    case TomlType::kString:
      if (str != nullptr) return str->get();
      return bad("must be a string");
    case TomlType::kStringOrInteger:
      if (str != nullptr) return str->get();
      if (integer != nullptr) return std::to_string(integer->get());
      return bad("must be a string such as \"1-24\" or an integer");
    case TomlType::kStringOrStrings:
      if (str != nullptr) return str->get();
      if (const auto* list = node.as_array()) return listText(*list);
      return bad("must be a string or an array of strings");
  }
  return bad("has a type this reader does not know");
}

std::filesystem::path resolved(const std::filesystem::path& baseDir, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() || baseDir.empty() ? p : baseDir / p;
}

Status parseRenderTable(const toml::table& table, RenderSettings& settings,
                        const JobErrors& errors) {
  uint32_t sizeLine = 0;  // where render.size was set, to report width/height beside it
  uint32_t sideLine = 0;  // where render.width or render.height was set
  for (const auto& [key, node] : entriesInFileOrder(table)) {
    const std::string name(key->str());
    const std::string dotted = "render." + name;
    const RenderSettingDescriptor* row = findRenderSetting(name);
    if (row == nullptr) return errors.at(lineOf(*key), "unknown key " + dotted);
    Result<std::string> text = textOf(*node, row->toml);
    if (!text.ok()) return errors.value(*node, dotted, text.status().message());
    if (name == "size") {
      if (sideLine > 0) {
        return errors.value(*node, dotted,
                            "render.width/height (line " + std::to_string(sideLine) +
                                ") already set; give size or width and height");
      }
      sizeLine = lineOf(*key);
    } else if (name == "width" || name == "height") {
      if (sizeLine > 0) {
        return errors.value(*node, dotted,
                            "render.size (line " + std::to_string(sizeLine) +
                                ") already sets it; give size or width and height");
      }
      sideLine = lineOf(*key);
    }
    if (Status st = row->apply(settings, text.value()); !st.isOk())
      return errors.value(*node, dotted, st.message());
  }
  return Status::ok();
}

}  // namespace

// A [[shader]] table: name (a bundled or searched name, or a path relative to the job file)
// and params (a table whose values reach the shader as text, in file order).
Status parseShaderTable(const toml::table& table, const std::filesystem::path& baseDir,
                        RenderSettings& settings, const JobErrors& errors) {
  ShaderSpec spec;
  uint32_t line = lineOf(table);
  for (const auto& [key, node] : entriesInFileOrder(table)) {
    const std::string k(key->str());
    const std::string where = "shader." + k;
    if (k == "name") {
      const auto* v = node->as_string();
      if (v == nullptr || v->get().empty()) return errors.value(*node, where, "must be a shader name or path");
      // ':' starts the parameters in a shader spec (--shader NAME:k=v), which the name passes
      // through below and a job file written back must read the same (found by fuzz_job_toml).
      if (v->get().find(':') != std::string::npos)
        return errors.value(*node, where, "must not contain ':' (a shader's parameters go in params = { ... })");
      spec.nameOrPath = shaderSpecIsPath(v->get()) ? resolved(baseDir, v->get()).string() : v->get();
      line = lineOf(*key);
    } else if (k == "params") {
      const auto* params = node->as_table();
      if (params == nullptr) return errors.value(*node, where, "must be a table (params = { key = value })");
      for (const auto& [pk, pv] : entriesInFileOrder(*params)) {
        const std::string pname(pk->str());
        std::string text;
        if (const auto* str = pv->as_string()) text = str->get();
        else if (const auto* i = pv->as_integer()) text = std::to_string(i->get());
        else if (const auto* f = pv->as_floating_point()) text = valueText(*f);
        else if (const auto* b = pv->as_boolean()) text = b->get() ? "true" : "false";
        else return errors.value(*pv, "shader.params." + pname, "must be a string, number or true/false");
        if (text.find(',') != std::string::npos || pname.find_first_of(",=:") != std::string::npos)
          return errors.value(*pv, "shader.params." + pname, "keys and values must not contain ',' (nor keys '=' or ':')");
        spec.params.emplace_back(pname, text);
      }
    } else {
      return errors.at(lineOf(*key), "unknown key shader." + k + " (a [[shader]] has name and params)");
    }
  }
  if (spec.nameOrPath.empty()) return errors.at(line, "[[shader]] without name");
  // Through the same parser as --shader, so the same rules (repeated keys, empty keys) apply.
  std::string text = spec.nameOrPath;
  for (size_t i = 0; i < spec.params.size(); ++i)
    text += (i == 0 ? ":" : ",") + spec.params[i].first + "=" + spec.params[i].second;
  Result<ShaderSpec> parsed = parseShaderSpec(text);
  if (!parsed.ok()) return errors.at(line, parsed.status().message());
  settings.shaders.push_back(std::move(parsed).value());
  return Status::ok();
}

Result<RenderJob> parseRenderJob(std::string_view text, const std::string& name,
                                 const std::filesystem::path& baseDir) {
  const JobErrors errors(name);
  toml::table root;
  try {
    root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    return errors.at(e.source().begin.line, std::string(e.description()));
  }

  RenderJob job;
  job.settings.layers = defaultLayers();
  uint32_t sceneLine = 0, demoLine = 0;
  for (const auto& [key, node] : entriesInFileOrder(root)) {
    const std::string k(key->str());
    if (k == "scene" || k == "output") {
      const auto* s = node->as_string();
      if (s == nullptr) return errors.value(*node, k, "must be a string");
      if (s->get().empty()) return errors.value(*node, k, "must not be empty");
      if (k == "scene") {
        job.scene = resolved(baseDir, s->get());
        sceneLine = lineOf(*key);
      } else {
        job.output = resolved(baseDir, s->get()).string();
      }
    } else if (k == "demo") {
      const auto* b = node->as_boolean();
      if (b == nullptr) return errors.value(*node, k, "must be true or false");
      job.demo = b->get();
      if (job.demo) demoLine = lineOf(*key);
    } else if (k == "workers") {
      const auto* i = node->as_integer();
      if (i == nullptr) return errors.value(*node, k, "must be an integer");
      if (i->get() < 0 || i->get() > std::numeric_limits<int32_t>::max())
        return errors.value(*node, k, "must be 0 or more (0: this process)");
      job.workers = int(i->get());
    } else if (k == "render") {
      const auto* t = node->as_table();
      if (t == nullptr) return errors.value(*node, k, "must be a table ([render])");
      if (Status st = parseRenderTable(*t, job.settings, errors); !st.isOk()) return st;
    } else if (k == "shader") {
      const auto* list = node->as_array();
      if (list == nullptr || !list->is_array_of_tables())
        return errors.at(lineOf(*key), "shader must be [[shader]] tables (name = \"glow\", params = {...})");
      for (const toml::node& item : *list)
        if (Status st = parseShaderTable(*item.as_table(), baseDir, job.settings, errors); !st.isOk()) return st;
    } else if (k == "shader_path") {
      const auto* list = node->as_array();
      if (list == nullptr) return errors.value(*node, k, "must be a list of folders");
      for (const toml::node& item : *list) {
        const auto* dir = item.as_string();
        if (dir == nullptr || dir->get().empty()) return errors.value(item, k, "must be a folder name");
        job.settings.shaderPath.push_back(resolved(baseDir, dir->get()).string());
      }
    } else if (findRenderSetting(k) != nullptr) {
      return errors.at(lineOf(*key),
                       "unknown key " + k + " (render settings go in the [render] table)");
    } else {
      return errors.at(lineOf(*key), "unknown key " + k);
    }
  }
  if (sceneLine > 0 && demoLine > 0) {
    return errors.at(std::max(sceneLine, demoLine),
                     "scene and demo = true both set; give one");
  }
  return job;
}

Result<RenderJob> loadRenderJob(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Status::ioError(name + ": is a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return Status::ioError(name + ": cannot open: " + std::generic_category().message(errno));
  // Job files are a few hundred bytes; a huge file is not one (and would be read whole).
  constexpr std::streamsize kMaxJobBytes = 1 << 20;
  std::string text;
  text.resize(size_t(kMaxJobBytes) + 1);
  in.read(text.data(), kMaxJobBytes + 1);
  if (in.bad()) return Status::ioError(name + ": read failed");
  text.resize(size_t(in.gcount()));
  if (std::streamsize(text.size()) > kMaxJobBytes)
    return Status::invalidArgument(name + ": larger than 1 MiB: not a job file");
  return parseRenderJob(text, name, path.parent_path());
}

}  // namespace slabfarm
