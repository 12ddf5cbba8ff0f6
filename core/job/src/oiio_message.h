// oiioOneLine: an OpenImageIO error message (it may hold several lines) as the one line our
// errors are (docs/bad-input.md), for the job library's writers that go through OpenImageIO.
// Thread contract: a pure function.
#pragma once

#include <algorithm>
#include <string>

namespace slabfarm {

inline std::string oiioOneLine(std::string text) {
  std::replace(text.begin(), text.end(), '\n', ' ');
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text.empty() ? "unknown error" : text;
}

}  // namespace slabfarm
