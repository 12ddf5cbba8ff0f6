// UTF-8 <-> UTF-16 conversion for names stored in files (PSD 'luni' blocks, resources).
// Pure functions; thread-safe.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace slabfarm {

// nullopt when text is not valid UTF-8 (overlong forms, surrogates, truncated sequences).
std::optional<std::u16string> utf8ToUtf16(std::string_view text);
// Unpaired surrogates become U+FFFD.
std::string utf16ToUtf8(std::u16string_view text);
// One '_' per non-printable-ASCII code point; at most maxBytes bytes (PSD Pascal names).
std::string asciiFallback(std::string_view utf8, size_t maxBytes = 255);

}  // namespace slabfarm
