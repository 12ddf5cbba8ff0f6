// Text helpers shared by every library: the one-line form of a message that came from outside
// (a worker's error, a library's diagnostics), hex digits and URI percent-decoding.
// Pure functions; thread-safe.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace slabfarm {

// The longest line a one-line field or log line takes from outside (status fields, the
// farm's error texts): long enough for any real message, short enough for a terminal.
inline constexpr size_t kMaxLineBytes = 1000;

// The first line of `text` that is not blank, without the white space around it (a line ends
// at '\n' or '\r'); at most `maxBytes` bytes: a longer line is cut at a UTF-8 character
// boundary and ends in "..." (within the limit, so a protobuf string field stays valid UTF-8).
// `fallback` when every line is blank.
// REQUIRES: maxBytes >= 4.
std::string firstLine(std::string_view text, std::string_view fallback = {}, size_t maxBytes = kMaxLineBytes);

// 0..15 for a hex digit of either case; -1 for anything else.
int hexDigitValue(char c);

// `%XX` (two hex digits) replaced by the byte it names; anything else, a lone '%' included, as
// it is. How glTF's importer and the scene-bundle packer both read a `uri`, so they name the
// same file.
std::string percentDecode(std::string_view uri);

}  // namespace slabfarm
