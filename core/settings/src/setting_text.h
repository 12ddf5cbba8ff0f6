// Text helpers of the settings library's parsers and writers: whole decimal integers, the
// shortest text of a float, blanks around a list item. Private to core/settings.
// Thread contract: pure functions.
#pragma once

#include <charconv>
#include <string>
#include <string_view>
#include <system_error>

namespace slabfarm::settings_text {

// A whole decimal integer, nothing around it ("+3", " 3", "3x", "" are not). `overflow` says
// the digits are an integer T cannot hold (true is still returned: the caller names the range).
template <class T>
bool parseWholeNumber(std::string_view text, T& value, bool& overflow) {
  overflow = false;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, value);
  if (r.ptr != end || text.empty()) return false;
  if (r.ec == std::errc::result_out_of_range) overflow = true;
  return r.ec == std::errc() || overflow;
}

// The shortest text that reads back as the same value ("0.5", "24", "1e-05").
template <class T>
std::string shortestText(T value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, r.ptr);
}

inline std::string_view trimBlanks(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

}  // namespace slabfarm::settings_text
