// MacRoman, the 8-bit code page Photoshop stores legacy Pascal layer names in
// (docs/psd-format.md §3.4), decoded to Unicode with Apple's mapping (ROMAN.TXT: 0xDB is the
// euro sign, 0xF0 the Apple logo U+F8FF). Private to the PSD reader.
// Pure functions over constant data; thread-safe.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace slabfarm {

// The code point of one MacRoman byte; 0x00..0x7F are ASCII. Always in the BMP.
char16_t macRomanCodePoint(uint8_t byte);

// Every byte has a mapping, so the result is always valid UTF-8.
std::string macRomanToUtf8(std::span<const uint8_t> bytes);

}  // namespace slabfarm
