// EmbreeDevice: the process's one Embree 3 device, its configuration and its error channel.
//
// Options come from the render settings (`threads=`, `max_isa=`); Embree's config string is
// built here, never typed by callers. The ISA is pinned (default avx2, docs/ray-tracing.md) so
// that every machine of a farm runs the same kernels and casts bit-identical rays; the effective
// ISA (the pin limited by what this CPU has) is reported for the render log.
// Embree errors never abort: the device's error callback records them per thread and
// takeError() turns the first one into a Status.
// Ownership: EmbreeDevice owns the RTCDevice (released in the destructor, after every RayScene,
// which holds a shared_ptr to it). Thread contract: handle(), isa() and takeError() may be called
// from any thread; process() is internally locked.
#pragma once

#include <embree3/rtcore.h>

#include <cstdint>
#include <memory>
#include <string>

#include "slabfarm/status.h"

namespace slabfarm {

struct EmbreeDeviceOptions {
  std::uint32_t threads = 0;   // Embree build threads; 0 = all cores
  std::string maxIsa = "avx2";  // sse2 | sse4.2 | avx | avx2 | avx512
};

// Parses "threads=N,max_isa=NAME" (either key optional, comma separated; empty = defaults).
// An unknown key or a bad value is an error naming it.
Result<EmbreeDeviceOptions> parseEmbreeDeviceOptions(const std::string& text);

class EmbreeDevice {
 public:
  // A new device. Prefer process(): Embree wants one device (one thread pool) per process.
  static Result<std::shared_ptr<EmbreeDevice>> create(const EmbreeDeviceOptions& options);
  // The process-wide device: created by the first call and shared while anyone holds it;
  // calls with other options meanwhile fail (the pool and the ISA stay fixed).
  static Result<std::shared_ptr<EmbreeDevice>> process(const EmbreeDeviceOptions& options);

  ~EmbreeDevice();
  EmbreeDevice(const EmbreeDevice&) = delete;
  EmbreeDevice& operator=(const EmbreeDevice&) = delete;

  RTCDevice handle() const { return device_; }
  const EmbreeDeviceOptions& options() const { return options_; }
  // The config string given to rtcNewDevice ("threads=2,max_isa=avx2,...").
  const std::string& config() const { return config_; }
  // The kernels Embree runs: min(max_isa, this CPU's best), e.g. "avx2".
  const std::string& isa() const { return isa_; }
  // True when rtcIntersect16 runs natively (AVX-512) rather than emulated.
  bool nativePacket16() const { return nativePacket16_; }

  // The first Embree error raised on the calling thread since the last call (then cleared),
  // with `what` as context; OK when none.
  Status takeError(const std::string& what) const;

 private:
  EmbreeDevice() = default;
  RTCDevice device_ = nullptr;
  EmbreeDeviceOptions options_;
  std::string config_;
  std::string isa_;
  bool nativePacket16_ = false;
};

// The best Embree ISA this CPU (and OS) supports, by Embree's feature sets.
std::string cpuBestEmbreeIsa();

// Sets flush-to-zero and denormals-are-zero in the calling thread's MXCSR, as Embree requires of
// every thread that traces (denormals slow traversal by orders of magnitude). Idempotent.
void enableFlushDenormalsToZero();
// True when both FTZ and DAZ are set on the calling thread.
bool flushDenormalsToZeroEnabled();

// FTZ and DAZ on the calling thread for one scope; the thread's previous FTZ/DAZ bits come back
// after it (pool threads run other work between render items). Thread contract: the scope
// must end on the thread that opened it.
class FlushDenormalsToZeroScope {
 public:
  FlushDenormalsToZeroScope();
  ~FlushDenormalsToZeroScope();
  FlushDenormalsToZeroScope(const FlushDenormalsToZeroScope&) = delete;
  FlushDenormalsToZeroScope& operator=(const FlushDenormalsToZeroScope&) = delete;

 private:
  unsigned savedModeBits_;
};

}  // namespace slabfarm
