// Benchmark content: rendered-looking layers and their composite (see bench_layers.h).
#include "bench_layers.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <thread>

namespace slabfarm::bench {
namespace {

// splitmix64: turns (seed, layer, row) into independent stream seeds, so each row's grain is
// fixed by its coordinates and not by which thread rendered it.
uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// A float in [lo, hi) from one draw of a parameter stream.
double uniform(uint64_t& state, double lo, double hi) {
  state = splitmix64(state);
  return lo + (hi - lo) * double(state >> 11) * 0x1p-53;
}

// Runs fn(0..n-1) on every core; items are claimed one by one (layers or row bands).
void parallelFor(int n, const std::function<void(int)>& fn) {
  const int threads = std::clamp(int(std::thread::hardware_concurrency()), 1, std::max(n, 1));
  std::atomic<int> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (int i = next++; i < n; i = next++) fn(i);
    });
  }
  for (auto& th : pool) th.join();
}

// One colour channel's smooth gradient: a linear ramp in 16.16 fixed point folded into a
// triangle wave, so it spans the whole 0..255 range without hard wrap-around edges.
struct Gradient {
  int64_t base = 0, dx = 0, dy = 0;
  uint8_t at(int64_t rowStart, uint32_t x) const {
    const int64_t t = ((rowStart + dx * x) >> 16) & 511;
    return uint8_t(t < 256 ? t : 511 - t);
  }
};

Gradient randomGradient(uint64_t& state, uint32_t size) {
  // 0.3 to 1.5 triangle periods (512 levels each) across the canvas, in either direction.
  const double perPixel = 512.0 * 65536.0 / size;
  Gradient g;
  g.base = int64_t(uniform(state, 0, 512 * 65536.0));
  g.dx = int64_t(uniform(state, -1.5, 1.5) * perPixel);
  g.dy = int64_t(uniform(state, -1.5, 1.5) * perPixel);
  return g;
}

void renderLayer(RgbaPlanes& out, uint32_t size, int index, uint64_t seed) {
  uint64_t params = splitmix64(seed ^ (uint64_t(index) << 40));
  const Gradient gradient[3] = {randomGradient(params, size), randomGradient(params, size),
                                randomGradient(params, size)};
  // Silhouette: an ellipse over most of the canvas with a soft edge 1/64 of the canvas wide
  // (64 px at 4096); the background layer (index 0) is opaque everywhere.
  const bool background = index == 0;
  const double cx = uniform(params, 0.4, 0.6) * size, cy = uniform(params, 0.4, 0.6) * size;
  const double rx = uniform(params, 0.55, 0.75) * size, ry = uniform(params, 0.55, 0.75) * size;
  const double edge = std::max(1.0, size / 64.0) / std::min(rx, ry);  // in ellipse radii
  const double inner = std::max(0.0, 1.0 - edge);
  const double invRx = 1.0 / rx, invRy = 1.0 / ry;

  const size_t n = size_t(size) * size;
  out.size = size;
  for (auto* plane : {&out.red, &out.green, &out.blue, &out.alpha}) plane->resize(n);

  for (uint32_t y = 0; y < size; ++y) {
    uint64_t grain = splitmix64(seed ^ (uint64_t(index) << 40) ^ (uint64_t(y) << 8) ^ 0x5EED);
    const double fy = (y + 0.5 - cy) * invRy;
    int64_t rowStart[3];
    for (int c = 0; c < 3; ++c) rowStart[c] = gradient[c].base + gradient[c].dy * y;
    const size_t row = size_t(y) * size;
    for (uint32_t x = 0; x < size; ++x) {
      uint8_t a = 255;
      if (!background) {
        const double fx = (x + 0.5 - cx) * invRx;
        const double d2 = fx * fx + fy * fy;
        if (d2 >= 1.0) {
          a = 0;
        } else if (d2 > inner * inner) {
          const double t = (1.0 - std::sqrt(d2)) / (1.0 - inner);  // 0 at the rim, 1 inside
          a = uint8_t(std::lround(255.0 * t * t * (3.0 - 2.0 * t)));  // smoothstep
        }
      }
      out.alpha[row + x] = a;
      if (a == 0) {  // renderers leave uncovered pixels at zero colour
        out.red[row + x] = out.green[row + x] = out.blue[row + x] = 0;
        continue;
      }
      // Grain of -3..+3 levels per channel (triangular), like a path tracer's residual noise.
      grain ^= grain << 13;
      grain ^= grain >> 7;
      grain ^= grain << 17;
      uint8_t* dst[3] = {&out.red[row + x], &out.green[row + x], &out.blue[row + x]};
      for (int c = 0; c < 3; ++c) {
        const int noise = int((grain >> (4 * c)) & 3) + int((grain >> (4 * c + 2)) & 3) - 3;
        *dst[c] = uint8_t(std::clamp(int(gradient[c].at(rowStart[c], x)) + noise, 0, 255));
      }
    }
  }
}

}  // namespace

std::vector<RgbaPlanes> renderBenchLayers(uint32_t size, int count, uint64_t seed) {
  std::vector<RgbaPlanes> layers(size_t(std::max(count, 0)));
  parallelFor(count, [&](int i) { renderLayer(layers[size_t(i)], size, i, seed); });
  return layers;
}

RgbaPlanes compositeOver(const std::vector<RgbaPlanes>& layers) {
  RgbaPlanes out;
  if (layers.empty()) return out;
  const uint32_t size = layers.front().size;
  const size_t n = size_t(size) * size;
  out.size = size;
  for (auto* plane : {&out.red, &out.green, &out.blue, &out.alpha}) plane->resize(n);

  constexpr uint32_t kBandRows = 64;
  const int bands = int((size + kBandRows - 1) / kBandRows);
  parallelFor(bands, [&](int band) {
    // Premultiplied accumulation of one row at a time: C = c*a + C*(1-a), A = a + A*(1-a).
    std::vector<float> r(size), g(size), b(size), a(size);
    const uint32_t y0 = uint32_t(band) * kBandRows, y1 = std::min(size, y0 + kBandRows);
    for (uint32_t y = y0; y < y1; ++y) {
      const size_t row = size_t(y) * size;
      std::fill(r.begin(), r.end(), 0.f);
      std::fill(g.begin(), g.end(), 0.f);
      std::fill(b.begin(), b.end(), 0.f);
      std::fill(a.begin(), a.end(), 0.f);
      for (const RgbaPlanes& layer : layers) {
        for (uint32_t x = 0; x < size; ++x) {
          const float as = layer.alpha[row + x] * (1.f / 255.f), keep = 1.f - as;
          r[x] = layer.red[row + x] * as + r[x] * keep;
          g[x] = layer.green[row + x] * as + g[x] * keep;
          b[x] = layer.blue[row + x] * as + b[x] * keep;
          a[x] = as + a[x] * keep;
        }
      }
      for (uint32_t x = 0; x < size; ++x) {
        const float inv = a[x] > 0.f ? 1.f / a[x] : 0.f;
        out.red[row + x] = uint8_t(std::lround(std::min(255.f, r[x] * inv)));
        out.green[row + x] = uint8_t(std::lround(std::min(255.f, g[x] * inv)));
        out.blue[row + x] = uint8_t(std::lround(std::min(255.f, b[x] * inv)));
        out.alpha[row + x] = uint8_t(std::lround(a[x] * 255.f));
      }
    }
  });
  return out;
}

}  // namespace slabfarm::bench
