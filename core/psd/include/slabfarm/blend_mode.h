// Photoshop blend-mode keys: the four-char codes stored in PSD layer records.
//
// A key is a big-endian four-char code in a UInt32 ('norm' = 0x6E6F726D), the same form as
// the Multi-Layers API's layerModePS field. Pure functions and constant tables; thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace slabfarm {

constexpr uint32_t fourCC(const char (&s)[5]) {
  return (uint32_t(uint8_t(s[0])) << 24) | (uint32_t(uint8_t(s[1])) << 16) |
         (uint32_t(uint8_t(s[2])) << 8) | uint32_t(uint8_t(s[3]));
}
std::string fourCCString(uint32_t code);  // 'mul ' -> "mul " (non-printables as '?')

struct BlendMode {
  uint32_t key;
  std::string_view name;  // lower-case with dashes: "linear-dodge"
};

// The 27 layer blend modes and pass-through (groups only), in Photoshop's menu order.
std::span<const BlendMode> blendModes();
constexpr uint32_t kBlendNormal = fourCC("norm");
constexpr uint32_t kBlendPassThrough = fourCC("pass");
constexpr uint32_t kBlendMultiply = fourCC("mul ");
constexpr uint32_t kBlendLinearDodge = fourCC("lddg");

bool isBlendKey(uint32_t key);
// Accepts a mode name ("multiply") or a key ("mul ", trailing spaces optional: "mul").
std::optional<uint32_t> parseBlendMode(std::string_view text);
std::string_view blendModeName(uint32_t key);  // "" when not a blend key

}  // namespace slabfarm
