// Relative name checks (relative_name.h).
#include "slabfarm/relative_name.h"

namespace slabfarm {

std::string quotedName(std::string_view name) {
  std::string out = "'";
  const size_t shown = name.size() > 200 ? 200 : name.size();  // messages stay one short line
  for (size_t i = 0; i < shown; ++i) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    out.push_back(c < 0x20 || c == 0x7f ? '?' : char(c));
  }
  if (shown < name.size()) out += "...";
  return out + "'";
}

Status checkRelativeName(std::string_view name) {
  auto bad = [&](const std::string& why) { return Status::invalidArgument("name " + quotedName(name) + ": " + why); };
  if (name.empty()) return bad("empty");
  if (name.size() > kMaxRelativeNameBytes)
    return bad("longer than " + std::to_string(kMaxRelativeNameBytes) + " bytes");
  if (name.front() == '/') return bad("absolute");
  for (char ch : name) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) return bad("a control character");
    if (c == '\\') return bad("a '\\'");
  }
  size_t begin = 0;
  while (true) {
    const size_t slash = name.find('/', begin);
    const std::string_view part = name.substr(begin, slash == std::string_view::npos ? std::string_view::npos : slash - begin);
    if (part.empty()) return bad("an empty component");
    if (part == ".") return bad("a '.' component");
    if (part == "..") return bad("a '..' component");
    if (part.size() > kMaxNameComponentBytes)
      return bad("a component longer than " + std::to_string(kMaxNameComponentBytes) + " bytes");
    if (slash == std::string_view::npos) break;
    begin = slash + 1;
  }
  return Status::ok();
}

}  // namespace slabfarm
