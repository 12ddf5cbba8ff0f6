// firstLine, hexDigitValue and percentDecode (slabfarm/text.h).
#include "slabfarm/text.h"

#include <cassert>

namespace slabfarm {
namespace {

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

}  // namespace

int hexDigitValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string firstLine(std::string_view text, std::string_view fallback, size_t maxBytes) {
  assert(maxBytes >= 4);
  std::string_view line;
  while (!text.empty()) {
    const size_t end = text.find_first_of("\r\n");
    line = text.substr(0, end);
    text = end == std::string_view::npos ? std::string_view() : text.substr(end + 1);
    while (!line.empty() && isSpace(line.front())) line.remove_prefix(1);
    while (!line.empty() && isSpace(line.back())) line.remove_suffix(1);
    if (!line.empty()) break;
  }
  if (line.empty()) return std::string(fallback);
  if (line.size() <= maxBytes) return std::string(line);
  size_t cut = maxBytes - 3;
  while (cut > 0 && (static_cast<unsigned char>(line[cut]) & 0xC0) == 0x80) --cut;  // not mid-character
  return std::string(line.substr(0, cut)) + "...";
}

std::string percentDecode(std::string_view uri) {
  std::string out;
  out.reserve(uri.size());
  for (size_t i = 0; i < uri.size(); ++i) {
    const int hi = uri[i] == '%' && i + 2 < uri.size() ? hexDigitValue(uri[i + 1]) : -1;
    const int lo = hi >= 0 ? hexDigitValue(uri[i + 2]) : -1;
    if (lo >= 0) {
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else {
      out.push_back(uri[i]);
    }
  }
  return out;
}

}  // namespace slabfarm
