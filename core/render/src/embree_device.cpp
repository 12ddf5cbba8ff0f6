// EmbreeDevice: config string, ISA pinning and reporting, errors into Status, FTZ/DAZ.
#include "embree_device.h"

#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <mutex>

namespace slabfarm {
namespace {

// Embree 3.13's ISA names, lowest first. Embree itself maps an unknown name to SSE2 without a
// word, so the names are checked here.
constexpr std::array<const char*, 5> kIsas = {"sse2", "sse4.2", "avx", "avx2", "avx512"};

int isaRank(const std::string& name) {
  for (std::size_t i = 0; i < kIsas.size(); ++i)
    if (name == kIsas[i]) return static_cast<int>(i);
  return -1;
}

// The first error of each thread since its last takeError(); Embree reports an error on the
// thread whose API call raised it, so per-thread slots keep concurrent builds apart.
thread_local RTCError tErrorCode = RTC_ERROR_NONE;
thread_local std::string tErrorText;

const char* errorName(RTCError code) {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "error";
}

void onEmbreeError(void* /*userPtr*/, RTCError code, const char* text) {
  if (code == RTC_ERROR_NONE || tErrorCode != RTC_ERROR_NONE) return;
  tErrorCode = code;
  tErrorText = std::string(errorName(code)) + (text && *text ? std::string(" (") + text + ")" : "");
}

std::mutex gProcessMutex;
std::weak_ptr<EmbreeDevice> gProcessDevice;

}  // namespace

Result<EmbreeDeviceOptions> parseEmbreeDeviceOptions(const std::string& text) {
  EmbreeDeviceOptions o;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find(',', pos);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(pos, end - pos);
    pos = end + 1;
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos) return Status::invalidArgument("embree options: '" + item + "': expected key=value");
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    if (key == "threads") {
      std::uint32_t n = 0;
      const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
      if (ec != std::errc() || p != value.data() + value.size() || n > 1024)
        return Status::invalidArgument("embree options: threads='" + value + "': expected 0..1024");
      o.threads = n;
    } else if (key == "max_isa") {
      if (isaRank(value) < 0)
        return Status::invalidArgument("embree options: max_isa='" + value +
                                       "': expected sse2, sse4.2, avx, avx2 or avx512");
      o.maxIsa = value;
    } else {
      return Status::invalidArgument("embree options: unknown key '" + key + "' (threads, max_isa)");
    }
  }
  return o;
}

std::string cpuBestEmbreeIsa() {
  __builtin_cpu_init();
  // Embree's AVX512 target is Skylake-X (F, CD, DQ, BW, VL); AVX2 needs FMA and BMI too.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512vl"))
    return "avx512";
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
      __builtin_cpu_supports("bmi2"))
    return "avx2";
  if (__builtin_cpu_supports("avx")) return "avx";
  if (__builtin_cpu_supports("sse4.2")) return "sse4.2";
  return "sse2";
}

Result<std::shared_ptr<EmbreeDevice>> EmbreeDevice::create(const EmbreeDeviceOptions& options) {
  const int pin = isaRank(options.maxIsa);
  if (pin < 0) return Status::invalidArgument("embree device: max_isa '" + options.maxIsa + "' unknown");
  std::shared_ptr<EmbreeDevice> d(new EmbreeDevice());
  d->options_ = options;
  // start_threads: pay the pool's start-up now rather than inside the first timed commit.
  d->config_ = "threads=" + std::to_string(options.threads) + ",max_isa=" + options.maxIsa + ",start_threads=1";
  d->device_ = rtcNewDevice(d->config_.c_str());
  if (!d->device_)
    return Status::unsupported("embree device '" + d->config_ + "': " + errorName(rtcGetDeviceError(nullptr)));
  rtcSetDeviceErrorFunction(d->device_, onEmbreeError, nullptr);
  const int cpu = isaRank(cpuBestEmbreeIsa());
  d->isa_ = kIsas[static_cast<std::size_t>(std::min(pin, cpu))];
  d->nativePacket16_ = rtcGetDeviceProperty(d->device_, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
  // Our CPU check and Embree's own must agree on whether AVX-512 kernels run.
  if (d->nativePacket16_ != (d->isa_ == "avx512"))
    d->isa_ += d->nativePacket16_ ? " (embree: native ray16)" : " (embree: no native ray16)";
  if (!rtcGetDeviceProperty(d->device_, RTC_DEVICE_PROPERTY_RAY_MASK_SUPPORTED) ||
      !rtcGetDeviceProperty(d->device_, RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED))
    return Status::unsupported("embree device: this Embree build lacks ray masks or filter functions");
  if (Status s = d->takeError("embree device"); !s.isOk()) return s;
  return d;
}

Result<std::shared_ptr<EmbreeDevice>> EmbreeDevice::process(const EmbreeDeviceOptions& options) {
  std::lock_guard<std::mutex> lock(gProcessMutex);
  if (std::shared_ptr<EmbreeDevice> d = gProcessDevice.lock()) {
    if (d->options_.threads != options.threads || d->options_.maxIsa != options.maxIsa)
      return Status::invalidArgument("embree device: already created with '" + d->config_ +
                                     "'; one device per process");
    return d;
  }
  Result<std::shared_ptr<EmbreeDevice>> r = create(options);
  if (r.ok()) gProcessDevice = r.value();
  return r;
}

EmbreeDevice::~EmbreeDevice() {
  if (device_) rtcReleaseDevice(device_);
}

Status EmbreeDevice::takeError(const std::string& what) const {
  if (tErrorCode == RTC_ERROR_NONE) {
    // Errors raised without our callback (none expected) still sit in the device's slot.
    const RTCError code = rtcGetDeviceError(device_);
    if (code == RTC_ERROR_NONE) return Status::ok();
    return Status::invalidArgument(what + ": embree: " + errorName(code));
  }
  const RTCError code = tErrorCode;
  const std::string text = tErrorText;
  tErrorCode = RTC_ERROR_NONE;
  tErrorText.clear();
  rtcGetDeviceError(device_);  // clears the device's copy too
  const std::string m = what + ": embree: " + text;
  switch (code) {
    case RTC_ERROR_OUT_OF_MEMORY: return Status::ioError(m);
    case RTC_ERROR_UNSUPPORTED_CPU: return Status::unsupported(m);
    default: return Status::invalidArgument(m);
  }
}

void enableFlushDenormalsToZero() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

bool flushDenormalsToZeroEnabled() {
  return _MM_GET_FLUSH_ZERO_MODE() == _MM_FLUSH_ZERO_ON && _MM_GET_DENORMALS_ZERO_MODE() == _MM_DENORMALS_ZERO_ON;
}

namespace {
constexpr unsigned kDenormalModeBits = _MM_FLUSH_ZERO_MASK | _MM_DENORMALS_ZERO_MASK;
}

FlushDenormalsToZeroScope::FlushDenormalsToZeroScope() : savedModeBits_(_mm_getcsr() & kDenormalModeBits) {
  enableFlushDenormalsToZero();
}

FlushDenormalsToZeroScope::~FlushDenormalsToZeroScope() {
  _mm_setcsr((_mm_getcsr() & ~kDenormalModeBits) | savedModeBits_);
}

}  // namespace slabfarm
