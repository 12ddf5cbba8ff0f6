// Blend formulas per mode (slabfarm/blend_math.h).
#include "slabfarm/blend_math.h"

#include <algorithm>
#include <cmath>

#include "slabfarm/blend_mode.h"

namespace slabfarm {
namespace {

constexpr float kEpsilon = 1e-9f;  // keeps the divisions of dodge, burn and divide finite

float screen(float b, float s) { return b + s - b * s; }
float hardLight(float b, float s) { return s <= 0.5f ? b * 2 * s : screen(b, 2 * s - 1); }

float colorDodge(float b, float s) {
  if (b == 0) return 0;
  if (s >= 1) return 1;
  return std::min(1.0f, b / (1 - s + kEpsilon));
}
float colorBurn(float b, float s) {
  if (b >= 1) return 1;
  if (s == 0) return 0;
  return 1 - std::min(1.0f, (1 - b) / (s + kEpsilon));
}
float softLight(float b, float s) {
  if (s <= 0.5f) return b - (1 - 2 * s) * b * (1 - b);
  const float d = b <= 0.25f ? ((16 * b - 12) * b + 4) * b : std::sqrt(std::max(b, 0.0f));
  return b + (2 * s - 1) * (d - b);
}
float vividLight(float b, float s) {
  if (s <= 0) return 0;
  if (s >= 1) return 1;
  if (s <= 0.5f) return 1 - std::min(1.0f, (1 - b) / (2 * s + kEpsilon));
  return std::min(1.0f, b / (2 * (1 - s) + kEpsilon));
}

// One channel of a separable mode; false when `key` is not separable.
bool separable(uint32_t key, float b, float s, float& out) {
  switch (key) {
    case fourCC("norm"): case fourCC("diss"): out = s; return true;
    case fourCC("mul "): out = b * s; return true;
    case fourCC("scrn"): out = screen(b, s); return true;
    case fourCC("over"): out = hardLight(s, b); return true;
    case fourCC("dark"): out = std::min(b, s); return true;
    case fourCC("lite"): out = std::max(b, s); return true;
    case fourCC("div "): out = colorDodge(b, s); return true;
    case fourCC("idiv"): out = colorBurn(b, s); return true;
    case fourCC("lddg"): out = b + s; return true;
    case fourCC("lbrn"): out = b + s - 1; return true;
    case fourCC("hLit"): out = hardLight(b, s); return true;
    case fourCC("sLit"): out = softLight(b, s); return true;
    case fourCC("vLit"): out = vividLight(b, s); return true;
    case fourCC("lLit"): out = b + 2 * s - 1; return true;  // dodge above half, burn below
    case fourCC("pLit"): out = s > 0.5f ? std::max(b, 2 * s - 1) : std::min(b, 2 * s); return true;
    case fourCC("hMix"): out = (b + s > 1 || (b + s == 1 && b > 0.5f)) ? 1.0f : 0.0f; return true;
    case fourCC("diff"): out = std::fabs(b - s); return true;
    case fourCC("smud"): out = b + s - 2 * b * s; return true;
    case fourCC("fsub"): out = b - s; return true;
    case fourCC("fdiv"): out = b / (s + kEpsilon); return true;
    default: return false;
  }
}

// The non-separable helpers of the PDF specification (Lum, ClipColor, SetLum, Sat, SetSat).
float lum(const float c[3]) { return 0.3f * c[0] + 0.59f * c[1] + 0.11f * c[2]; }

void clipColor(float c[3]) {
  const float l = lum(c);
  const float lo = std::min({c[0], c[1], c[2]}), hi = std::max({c[0], c[1], c[2]});
  for (int i = 0; i < 3; ++i) {
    if (lo < 0) c[i] = l + (c[i] - l) * l / (l - lo + kEpsilon);
    if (hi > 1) c[i] = l + (c[i] - l) * (1 - l) / (hi - l + kEpsilon);
    c[i] = std::clamp(c[i], 0.0f, 1.0f);
  }
}
void setLum(const float c[3], float l, float out[3]) {
  const float d = l - lum(c);
  for (int i = 0; i < 3; ++i) out[i] = c[i] + d;
  clipColor(out);
}
float sat(const float c[3]) { return std::max({c[0], c[1], c[2]}) - std::min({c[0], c[1], c[2]}); }
void setSat(const float c[3], float s, float out[3]) {
  int order[3] = {0, 1, 2};  // min, mid, max
  std::sort(order, order + 3, [&](int a, int b) { return c[a] < c[b]; });
  const float lo = c[order[0]], mid = c[order[1]], hi = c[order[2]];
  out[0] = out[1] = out[2] = 0;
  if (hi > lo) {
    out[order[1]] = (mid - lo) * s / (hi - lo);
    out[order[2]] = s;
  }
}

}  // namespace

bool canBlend(uint32_t key) {
  float unused;
  if (separable(key, 0, 0, unused)) return true;
  switch (key) {
    case fourCC("hue "): case fourCC("sat "): case fourCC("colr"): case fourCC("lum "):
    case fourCC("dkCl"): case fourCC("lgCl"): return true;
    default: return false;
  }
}

void blendPixel(uint32_t key, const float cb[3], const float cs[3], float out[3]) {
  if (separable(key, cb[0], cs[0], out[0])) {
    separable(key, cb[1], cs[1], out[1]);
    separable(key, cb[2], cs[2], out[2]);
    return;
  }
  float t[3];
  switch (key) {
    case fourCC("hue "): setSat(cs, sat(cb), t); setLum(t, lum(cb), out); return;
    case fourCC("sat "): setSat(cb, sat(cs), t); setLum(t, lum(cb), out); return;
    case fourCC("colr"): setLum(cs, lum(cb), out); return;
    case fourCC("lum "): setLum(cb, lum(cs), out); return;
    case fourCC("dkCl"): std::copy(cs, cs + 3, out); if (lum(cs) >= lum(cb)) std::copy(cb, cb + 3, out); return;
    case fourCC("lgCl"): std::copy(cs, cs + 3, out); if (lum(cs) <= lum(cb)) std::copy(cb, cb + 3, out); return;
    default: std::copy(cb, cb + 3, out); return;  // not reached: canBlend(key) is required
  }
}

void blendOver(uint32_t key, float cb[3], const float cs[3], float alpha) {
  float b[3];
  blendPixel(key, cb, cs, b);
  for (int i = 0; i < 3; ++i) cb[i] = cb[i] + alpha * (b[i] - cb[i]);
}

}  // namespace slabfarm
