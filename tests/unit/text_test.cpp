// firstLine, hexDigitValue and percentDecode (slabfarm/text.h): the one-line form of outside messages, and the
// one URI decoding the glTF importer and the bundle packer share.
#include "slabfarm/text.h"

#include <gtest/gtest.h>

namespace slabfarm {
namespace {

TEST(FirstLineTest, TheFirstLineThatIsNotBlankTrimmed) {
  EXPECT_EQ(firstLine("segfault in glow\nstack: ..."), "segfault in glow");
  EXPECT_EQ(firstLine("one\r\ntwo"), "one");
  EXPECT_EQ(firstLine("one\rtwo"), "one");
  EXPECT_EQ(firstLine("\n  \n\t  the reason  \nmore"), "the reason");
  EXPECT_EQ(firstLine("plain"), "plain");
}

TEST(FirstLineTest, BlankTextGivesTheFallback) {
  EXPECT_EQ(firstLine(""), "");
  EXPECT_EQ(firstLine(" \n\r\n\t", "(no error text)"), "(no error text)");
  EXPECT_EQ(firstLine("", "tinygltf could not read the file"), "tinygltf could not read the file");
  EXPECT_EQ(firstLine("x", "fallback"), "x");
}

TEST(FirstLineTest, LongLinesAreCutToTheLimitWithAnEllipsis) {
  EXPECT_EQ(firstLine(std::string(kMaxLineBytes, 'a')), std::string(kMaxLineBytes, 'a'));
  const std::string cut = firstLine(std::string(5000, 'a') + "\nb");
  EXPECT_EQ(cut.size(), kMaxLineBytes);
  EXPECT_EQ(cut, std::string(kMaxLineBytes - 3, 'a') + "...");
  EXPECT_EQ(firstLine("abcdefghij", "", 8), "abcde...");
}

TEST(FirstLineTest, ACutNeverSplitsAUtf8Character) {
  // "é" is two bytes: a cut after 5 bytes of "aaaaéé" would split the first one.
  EXPECT_EQ(firstLine("aaaa\xc3\xa9\xc3\xa9xyz", "", 8), "aaaa...");
  EXPECT_EQ(firstLine("aaa\xc3\xa9\xc3\xa9xyz", "", 8), "aaa\xc3\xa9...");
}

TEST(HexDigitValueTest, EitherCase) {
  EXPECT_EQ(hexDigitValue('0'), 0);
  EXPECT_EQ(hexDigitValue('9'), 9);
  EXPECT_EQ(hexDigitValue('a'), 10);
  EXPECT_EQ(hexDigitValue('F'), 15);
  for (char c : {'g', 'G', ' ', '%', '\0'}) EXPECT_EQ(hexDigitValue(c), -1) << int(c);
}

TEST(PercentDecodeTest, HexEscapesOnly) {
  EXPECT_EQ(percentDecode("my%20tex.png"), "my tex.png");
  EXPECT_EQ(percentDecode("d%C3%A9j%c3%a0.png"), "d\xc3\xa9j\xc3\xa0.png");
  EXPECT_EQ(percentDecode("100%"), "100%");
  EXPECT_EQ(percentDecode("a%2"), "a%2");
  EXPECT_EQ(percentDecode("%zz%41"), "%zzA");
  EXPECT_EQ(percentDecode("%41"), "A");
  EXPECT_EQ(percentDecode(""), "");
}

}  // namespace
}  // namespace slabfarm
