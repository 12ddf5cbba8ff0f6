// Job files and the value parsers shared with the command line (docs/render-settings.md).
// toml++ throws on syntax errors; the throw is caught here and never leaves this file.
#include "slabfarm/render_job.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <system_error>
#include <utility>

namespace slabfarm {
namespace {

Status bad(std::string reason) { return Status::invalidArgument(std::move(reason)); }

// A whole decimal integer, nothing around it ("+3", " 3", "3x" are not).
template <class T>
bool parseInteger(std::string_view text, T& value, bool& overflow) {
  overflow = false;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, value);
  if (r.ptr != end || text.empty()) return false;
  if (r.ec == std::errc::result_out_of_range) overflow = true;
  return r.ec == std::errc() || overflow;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

constexpr std::string_view kIntegerReason = "must be a whole number";

// Integer settings of unsigned 32-bit fields. A value the field cannot hold (negative, too
// large) is stored as UINT32_MAX, which every such setting rejects, so the range message
// comes from checkRenderSetting like any other out-of-range value.
Status applyUnsigned(RenderSettings& s, std::string_view name, std::string_view text,
                     uint32_t RenderSettings::*field) {
  int64_t v = 0;
  bool overflow = false;
  if (!parseInteger(text, v, overflow)) return bad(std::string(kIntegerReason));
  RenderSettings next = s;
  next.*field = overflow || v < 0 || v > int64_t(std::numeric_limits<uint32_t>::max())
                    ? std::numeric_limits<uint32_t>::max()
                    : uint32_t(v);
  if (Status st = checkRenderSetting(next, name); !st.isOk()) return st;
  s = std::move(next);
  return Status::ok();
}

Status applyFloat(RenderSettings& s, std::string_view name, std::string_view text,
                  float RenderSettings::*field) {
  float v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || r.ptr != end ||
      (r.ec != std::errc() && r.ec != std::errc::result_out_of_range)) {
    return bad("must be a number");
  }
  // Out of float's range: keep the direction so the range check names the limit.
  if (r.ec == std::errc::result_out_of_range) v = text.front() == '-' ? -INFINITY : INFINITY;
  RenderSettings next = s;
  next.*field = v;
  if (Status st = checkRenderSetting(next, name); !st.isOk()) return st;
  s = std::move(next);
  return Status::ok();
}

// The reason of parsePixelFilter's message, without its "filter '<text>': " prefix (our caller
// names the key and the value already).
Status filterReason(const Status& st, std::string_view text) {
  const std::string prefix = "filter '" + std::string(text) + "': ";
  const std::string& m = st.message();
  return bad(m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
}

std::string knownLayerNames() {
  std::string names;
  for (int c = int(LayerContent::kDiffuse); c <= int(LayerContent::kMotionBlur); ++c)
    names += std::string(layerContentName(LayerContent(c))) + ", ";
  return names + "or all, default, none";
}

// ---- job files ----

uint32_t lineOf(const toml::node& node) { return node.source().begin.line; }
uint32_t lineOf(const toml::key& key) { return key.source().begin.line; }

std::string tomlQuoted(std::string_view text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      static const char* kHex = "0123456789abcdef";
      out += "\\u00";
      out += kHex[(c >> 4) & 0xf];
      out += kHex[c & 0xf];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// A TOML value as it would be written, on one line, for messages.
std::string valueText(const toml::node& node) {
  if (const auto* v = node.as_integer()) return std::to_string(v->get());
  if (const auto* v = node.as_floating_point()) {
    const double d = v->get();
    if (std::isnan(d)) return "nan";
    if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, d);
    std::string text(buf, r.ptr);
    // TOML floats always show as floats ("24.0", not "24").
    if (text.find_first_of(".e") == std::string::npos) text += ".0";
    return text;
  }
  if (const auto* v = node.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = node.as_string()) return tomlQuoted(v->get());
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

enum class ValueKind { kInteger, kNumber, kString, kStringOrInteger, kStringOrStrings };

struct RenderKey {
  const char* name;
  ValueKind kind;
};

constexpr RenderKey kRenderKeys[] = {
    {"size", ValueKind::kString},         {"width", ValueKind::kInteger},
    {"height", ValueKind::kInteger},      {"subpixels", ValueKind::kInteger},
    {"filter", ValueKind::kString},       {"slab_rows", ValueKind::kInteger},
    {"frames", ValueKind::kStringOrInteger}, {"fps", ValueKind::kNumber},
    {"shutter", ValueKind::kNumber},      {"passes", ValueKind::kInteger},
    {"ray_depth", ValueKind::kInteger},   {"depth", ValueKind::kInteger},
    {"format", ValueKind::kString},       {"transfer", ValueKind::kString},
    {"layers", ValueKind::kStringOrStrings}, {"groups", ValueKind::kString},
    {"threads", ValueKind::kInteger},
    {"seed", ValueKind::kInteger},        {"camera", ValueKind::kString},
};

const RenderKey* findRenderKey(std::string_view name) {
  for (const RenderKey& k : kRenderKeys) {
    if (name == k.name) return &k;
  }
  return nullptr;
}

// The value's text form for applyRenderSetting, or the type error's reason (empty text and
// `reason` set).
bool textOf(const toml::node& node, ValueKind kind, std::string& text, std::string& reason) {
  auto floatText = [](double d) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, d);
    return std::string(buf, r.ptr);
  };
  switch (kind) {
    case ValueKind::kInteger:
      if (const auto* v = node.as_integer()) {
        text = std::to_string(v->get());
        return true;
      }
      reason = "must be an integer";
      return false;
    case ValueKind::kNumber:
      if (const auto* v = node.as_integer()) {
        text = std::to_string(v->get());
        return true;
      }
      if (const auto* v = node.as_floating_point()) {
        text = floatText(v->get());
        return true;
      }
      reason = "must be a number";
      return false;
    case ValueKind::kString:
      if (const auto* v = node.as_string()) {
        text = v->get();
        return true;
      }
      reason = "must be a string";
      return false;
    case ValueKind::kStringOrInteger:
      if (const auto* v = node.as_string()) {
        text = v->get();
        return true;
      }
      if (const auto* v = node.as_integer()) {
        text = std::to_string(v->get());
        return true;
      }
      reason = "must be a string such as \"1-24\" or an integer";
      return false;
    case ValueKind::kStringOrStrings:
      if (const auto* v = node.as_string()) {
        text = v->get();
        return true;
      }
      if (const auto* a = node.as_array()) {
        for (size_t i = 0; i < a->size(); ++i) {
          const auto* s = a->get(i)->as_string();
          if (s == nullptr) {
            reason = "must be a string or an array of strings";
            return false;
          }
          // A name with a comma inside would pass as two names: not a name at all.
          if (s->get().find(',') != std::string::npos || trim(s->get()).empty()) {
            reason = "element " + tomlQuoted(s->get()) + " is not a layer name";
            return false;
          }
          text += (i ? "," : "") + s->get();
        }
        if (a->empty()) text = "none";  // [] asks for no layers, like "none"
        return true;
      }
      reason = "must be a string or an array of strings";
      return false;
  }
  return false;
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
    const RenderKey* known = findRenderKey(name);
    if (known == nullptr) return errors.at(lineOf(*key), "unknown key " + dotted);
    std::string text, reason;
    if (!textOf(*node, known->kind, text, reason)) return errors.value(*node, dotted, reason);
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
    if (Status st = applyRenderSetting(settings, name, text); !st.isOk())
      return errors.value(*node, dotted, st.message());
  }
  return Status::ok();
}

}  // namespace

Result<ImageSize> parseImageSize(std::string_view text) {
  const size_t x = text.find_first_of("xX");
  uint32_t w = 0, h = 0;
  bool wOver = false, hOver = false;
  if (x == std::string_view::npos || !parseInteger(text.substr(0, x), w, wOver) ||
      !parseInteger(text.substr(x + 1), h, hOver)) {
    return bad("expected WIDTHxHEIGHT such as 1920x1080");
  }
  const std::string range = "must be 1.." + std::to_string(kMaxImageSide);
  if (wOver || w < 1 || w > kMaxImageSide) return bad("width " + range);
  if (hOver || h < 1 || h > kMaxImageSide) return bad("height " + range);
  return ImageSize{w, h};
}

Result<FrameRange> parseFrameRange(std::string_view text) {
  const size_t dash = text.find('-');
  const std::string_view firstText = text.substr(0, dash);
  const std::string_view lastText =
      dash == std::string_view::npos ? firstText : text.substr(dash + 1);
  int32_t first = 0, last = 0;
  bool firstOver = false, lastOver = false;
  if (!parseInteger(firstText, first, firstOver) || !parseInteger(lastText, last, lastOver) ||
      firstText.front() == '-' || lastText.front() == '-') {
    return bad("expected FIRST-LAST or FRAME such as 1-24 or 7 (frame numbers 0 or more)");
  }
  if (firstOver || lastOver) {
    return bad("frame numbers must be at most " +
               std::to_string(std::numeric_limits<int32_t>::max()));
  }
  if (first > last) return bad("the first frame is after the last");
  return FrameRange{first, last};
}

Result<std::vector<LayerContent>> parseLayerList(std::string_view text) {
  if (trim(text).empty()) return bad("empty list (none asks for no layers)");
  bool want[kLayerContentCount] = {};
  bool none = false, others = false;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    std::string item(trim(text.substr(start, comma - start)));
    start = comma + 1;
    std::replace(item.begin(), item.end(), '-', '_');
    if (item.empty()) return bad("empty name in the list");
    if (item == "none") {
      none = true;
      continue;
    }
    others = true;
    if (item == "default" || item == "all") {
      for (LayerContent c : item == "all" ? allStandardLayers() : defaultLayers())
        want[int(c)] = true;
      continue;
    }
    int found = -1;
    for (int c = 0; c < kLayerContentCount; ++c) {
      if (item == layerContentName(LayerContent(c))) found = c;
    }
    if (found == int(LayerContent::kCustom))
      return bad("'custom' is not a standard content (custom layers come from shaders)");
    if (found < 0) return bad("unknown layer '" + item + "' (" + knownLayerNames() + ")");
    want[found] = true;
  }
  if (none && others) return bad("none cannot be combined with layer names");
  std::vector<LayerContent> layers;
  for (int c = 0; c < kLayerContentCount; ++c) {
    if (want[c]) layers.push_back(LayerContent(c));
  }
  return layers;
}

Result<int> parseDepth(std::string_view text) {
  if (text == "8") return 8;
  if (text == "16") return 16;
  if (text == "32") return 32;
  return bad("must be 8, 16 or 32");
}

Result<PsdFormat> parsePsdFormat(std::string_view text) {
  if (text == "psd") return PsdFormat::kPsd;
  if (text == "psb") return PsdFormat::kPsb;
  if (text == "auto") return PsdFormat::kAutomatic;
  return bad("must be psd, psb or auto");
}

Result<LayerTransfer> parseTransfer(std::string_view text) {
  if (text == "srgb") return LayerTransfer::kSrgb;
  if (text == "linear") return LayerTransfer::kLinear;
  return bad("must be srgb or linear");
}

Status applyRenderSetting(RenderSettings& s, std::string_view name, std::string_view text) {
  if (name == "size") {
    Result<ImageSize> size = parseImageSize(text);
    if (!size.ok()) return size.status();
    s.width = size.value().width;
    s.height = size.value().height;
    return Status::ok();
  }
  if (name == "width") return applyUnsigned(s, name, text, &RenderSettings::width);
  if (name == "height") return applyUnsigned(s, name, text, &RenderSettings::height);
  if (name == "subpixels") {
    int64_t v = 0;
    bool overflow = false;
    if (!parseInteger(text, v, overflow)) return bad(std::string(kIntegerReason));
    RenderSettings next = s;
    // Anything past int's range is as wrong as 0: store 0 to get the range message.
    next.subpixels = overflow || v < 0 || v > kMaxSubpixels ? 0 : int(v);
    if (Status st = checkRenderSetting(next, name); !st.isOk()) return st;
    s.subpixels = next.subpixels;
    return Status::ok();
  }
  if (name == "filter") {
    Result<PixelFilter> f = parsePixelFilter(text);
    if (!f.ok()) return filterReason(f.status(), text);
    s.filter = f.value();
    return Status::ok();
  }
  if (name == "slab_rows") return applyUnsigned(s, name, text, &RenderSettings::slabRows);
  if (name == "frames") {
    Result<FrameRange> r = parseFrameRange(text);
    if (!r.ok()) return r.status();
    s.frameFirst = r.value().first;
    s.frameLast = r.value().last;
    return Status::ok();
  }
  if (name == "fps") return applyFloat(s, name, text, &RenderSettings::fps);
  if (name == "shutter") return applyFloat(s, name, text, &RenderSettings::shutter);
  if (name == "passes") return applyUnsigned(s, name, text, &RenderSettings::passes);
  if (name == "ray_depth") return applyUnsigned(s, name, text, &RenderSettings::rayDepth);
  if (name == "depth") {
    Result<int> d = parseDepth(text);
    if (!d.ok()) return d.status();
    s.depth = d.value();
    return Status::ok();
  }
  if (name == "format") {
    Result<PsdFormat> f = parsePsdFormat(text);
    if (!f.ok()) return f.status();
    s.format = f.value();
    return Status::ok();
  }
  if (name == "transfer") {
    Result<LayerTransfer> t = parseTransfer(text);
    if (!t.ok()) return t.status();
    s.transfer = t.value();
    return Status::ok();
  }
  if (name == "layers") {
    Result<std::vector<LayerContent>> l = parseLayerList(text);
    if (!l.ok()) return l.status();
    s.layers = std::move(l).value();
    return Status::ok();
  }
  if (name == "groups") {
    if (text == "none") s.groups = LayerGrouping::kNone;
    else if (text == "kind") s.groups = LayerGrouping::kByKind;
    else return bad("must be none or kind");
    return Status::ok();
  }
  if (name == "threads") return applyUnsigned(s, name, text, &RenderSettings::threads);
  if (name == "seed") {
    uint64_t v = 0;
    bool overflow = false;
    if (!text.empty() && text.front() == '-') return bad("must be 0 or more");
    if (!parseInteger(text, v, overflow)) return bad(std::string(kIntegerReason));
    if (overflow)
      return bad("must be at most " + std::to_string(std::numeric_limits<uint64_t>::max()));
    s.seed = v;
    return Status::ok();
  }
  if (name == "camera") {
    s.camera = std::string(text);
    return Status::ok();
  }
  return bad("unknown setting '" + std::string(name) + "'");
}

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
    } else if (findRenderKey(k) != nullptr) {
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
