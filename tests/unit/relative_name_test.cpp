// Relative names: what a bundle entry or a staged file may be called.
#include "slabfarm/relative_name.h"

#include <gtest/gtest.h>

namespace slabfarm {
namespace {

TEST(RelativeNameTest, PlainRelativeNamesPass) {
  for (const char* ok : {"a", "scene.gltf", "tex/wood.png", "a b/c d.bin", "..a/b..", "a/.hidden", "dé/jà.png"})
    EXPECT_TRUE(checkRelativeName(ok).isOk()) << ok;
  EXPECT_TRUE(checkRelativeName(std::string(255, 'x') + "/" + std::string(255, 'y')).isOk());
}

TEST(RelativeNameTest, EverythingElseIsRefusedWithTheReason) {
  const std::pair<std::string, std::string> bad[] = {
      {"", "name '': empty"},
      {"/abs", "name '/abs': absolute"},
      {"..", "name '..': a '..' component"},
      {"a/../b", "name 'a/../b': a '..' component"},
      {"a/..", "name 'a/..': a '..' component"},
      {".", "name '.': a '.' component"},
      {"a/./b", "name 'a/./b': a '.' component"},
      {"a//b", "name 'a//b': an empty component"},
      {"a/", "name 'a/': an empty component"},
      {"a\\b", "name 'a\\b': a '\\'"},
      {std::string("a\0b", 3), "name 'a?b': a control character"},
      {"a\x7f", "name 'a?': a control character"},
      {std::string(256, 'x'), "a component longer than 255 bytes"},
      {std::string(600, 'x') + "/" + std::string(600, 'y'), "longer than 1024 bytes"},
  };
  for (const auto& [name, why] : bad) {
    const Status s = checkRelativeName(name);
    ASSERT_FALSE(s.isOk()) << name;
    EXPECT_NE(s.message().find(why), std::string::npos) << s.message();
    EXPECT_EQ(s.message().find('\n'), std::string::npos);
  }
}

}  // namespace
}  // namespace slabfarm
