// The MacRoman table of Pascal layer names (mac_roman.h): spot checks against Apple's
// ROMAN.TXT across the high half, ASCII unchanged, and the whole table as UTF-8.
#include "mac_roman.h"

#include <gtest/gtest.h>

#include <set>
#include <vector>

namespace slabfarm {
namespace {

TEST(MacRomanTest, HighHalfFollowsApplesTable) {
  EXPECT_EQ(macRomanCodePoint(0x80), u'\u00C4');  // Ä
  EXPECT_EQ(macRomanCodePoint(0x83), u'\u00C9');  // É
  EXPECT_EQ(macRomanCodePoint(0x85), u'\u00D6');  // Ö
  EXPECT_EQ(macRomanCodePoint(0x8E), u'\u00E9');  // é
  EXPECT_EQ(macRomanCodePoint(0x9F), u'\u00FC');  // ü
  EXPECT_EQ(macRomanCodePoint(0xA5), u'\u2022');  // •
  EXPECT_EQ(macRomanCodePoint(0xA7), u'\u00DF');  // ß
  EXPECT_EQ(macRomanCodePoint(0xBD), u'\u03A9');  // Ω (not the ohm sign)
  EXPECT_EQ(macRomanCodePoint(0xC6), u'\u2206');  // ∆ (increment, not Greek delta)
  EXPECT_EQ(macRomanCodePoint(0xCA), u'\u00A0');  // no-break space
  EXPECT_EQ(macRomanCodePoint(0xD2), u'\u201C');  // “
  EXPECT_EQ(macRomanCodePoint(0xD3), u'\u201D');  // ”
  EXPECT_EQ(macRomanCodePoint(0xD4), u'\u2018');  // ‘
  EXPECT_EQ(macRomanCodePoint(0xD5), u'\u2019');  // ’
  EXPECT_EQ(macRomanCodePoint(0xDB), u'\u20AC');  // € (Mac OS 8.5+; was the currency sign)
  EXPECT_EQ(macRomanCodePoint(0xDE), u'\uFB01');  // ﬁ
  EXPECT_EQ(macRomanCodePoint(0xF0), u'\uF8FF');  // the Apple logo (private use)
  EXPECT_EQ(macRomanCodePoint(0xF5), u'\u0131');  // ı
  EXPECT_EQ(macRomanCodePoint(0xFF), u'\u02C7');  // ˇ
}

TEST(MacRomanTest, AsciiIsUnchangedAndTheHighHalfIsOneToOne) {
  for (int b = 0; b < 0x80; ++b) EXPECT_EQ(macRomanCodePoint(uint8_t(b)), char16_t(b)) << b;
  std::set<char16_t> seen;
  for (int b = 0x80; b < 0x100; ++b) {
    const char16_t cp = macRomanCodePoint(uint8_t(b));
    EXPECT_GE(cp, 0xA0) << b;  // no C1 controls, no ASCII
    EXPECT_FALSE(cp >= 0xD800 && cp <= 0xDFFF) << b;
    seen.insert(cp);
  }
  EXPECT_EQ(seen.size(), 128u);
}

TEST(MacRomanTest, DecodesNamesToUtf8) {
  const std::vector<uint8_t> oel = {0x85, 'l', 'f', 'a', 'r', 'b', 'e', ' ', 0xDB};
  EXPECT_EQ(macRomanToUtf8(oel), "\u00D6lfarbe \u20AC");
  const std::vector<uint8_t> quoted = {0xD2, 'a', 0xD3, 0xCA, 0xF0};
  EXPECT_EQ(macRomanToUtf8(quoted), "\u201Ca\u201D\u00A0\uF8FF");
  EXPECT_EQ(macRomanToUtf8({}), "");
}

}  // namespace
}  // namespace slabfarm
