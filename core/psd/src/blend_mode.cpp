// Blend-mode key table (docs/psd-format.md §3.2).
#include "slabfarm/blend_mode.h"

#include <array>

namespace slabfarm {
namespace {

constexpr std::array<BlendMode, 28> kModes{{
    {fourCC("pass"), "pass-through"}, {fourCC("norm"), "normal"},
    {fourCC("diss"), "dissolve"},     {fourCC("dark"), "darken"},
    {fourCC("mul "), "multiply"},     {fourCC("idiv"), "color-burn"},
    {fourCC("lbrn"), "linear-burn"},  {fourCC("dkCl"), "darker-color"},
    {fourCC("lite"), "lighten"},      {fourCC("scrn"), "screen"},
    {fourCC("div "), "color-dodge"},  {fourCC("lddg"), "linear-dodge"},
    {fourCC("lgCl"), "lighter-color"}, {fourCC("over"), "overlay"},
    {fourCC("sLit"), "soft-light"},   {fourCC("hLit"), "hard-light"},
    {fourCC("vLit"), "vivid-light"},  {fourCC("lLit"), "linear-light"},
    {fourCC("pLit"), "pin-light"},    {fourCC("hMix"), "hard-mix"},
    {fourCC("diff"), "difference"},   {fourCC("smud"), "exclusion"},
    {fourCC("fsub"), "subtract"},     {fourCC("fdiv"), "divide"},
    {fourCC("hue "), "hue"},          {fourCC("sat "), "saturation"},
    {fourCC("colr"), "color"},        {fourCC("lum "), "luminosity"},
}};

}  // namespace

std::string fourCCString(uint32_t code) {
  std::string s(4, ' ');
  for (int i = 0; i < 4; ++i) {
    char c = char((code >> (24 - 8 * i)) & 0xFF);
    s[size_t(i)] = (c >= 0x20 && c < 0x7F) ? c : '?';
  }
  return s;
}

std::span<const BlendMode> blendModes() { return kModes; }

bool isBlendKey(uint32_t key) { return !blendModeName(key).empty(); }

std::string_view blendModeName(uint32_t key) {
  for (const BlendMode& m : kModes)
    if (m.key == key) return m.name;
  return {};
}

std::optional<uint32_t> parseBlendMode(std::string_view text) {
  for (const BlendMode& m : kModes)
    if (m.name == text) return m.key;
  if (text.empty() || text.size() > 4) return std::nullopt;
  char k[5] = {' ', ' ', ' ', ' ', 0};
  for (size_t i = 0; i < text.size(); ++i) k[i] = text[i];
  uint32_t key = fourCC(k);
  if (isBlendKey(key)) return key;
  return std::nullopt;
}

}  // namespace slabfarm
