// EmbreeDevice: option parsing, one device per process, ISA pinning and reporting, Embree errors
// as Status, FTZ/DAZ per thread.
#include <gtest/gtest.h>
#include <xmmintrin.h>
#include <pmmintrin.h>

#include <string>
#include <thread>

#include "embree_device.h"

namespace slabfarm {
namespace {

int rank(const std::string& isa) {
  const char* names[] = {"sse2", "sse4.2", "avx", "avx2", "avx512"};
  for (int i = 0; i < 5; ++i)
    if (isa == names[i]) return i;
  return -1;
}

TEST(RayDevice, ParsesOptions) {
  Result<EmbreeDeviceOptions> d = parseEmbreeDeviceOptions("");
  ASSERT_TRUE(d.ok());
  EXPECT_EQ(d.value().threads, 0u);
  EXPECT_EQ(d.value().maxIsa, "avx2");
  Result<EmbreeDeviceOptions> o = parseEmbreeDeviceOptions("threads=3,max_isa=sse4.2");
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o.value().threads, 3u);
  EXPECT_EQ(o.value().maxIsa, "sse4.2");
}

TEST(RayDevice, BadOptionsAreOneLineErrors) {
  for (const char* bad : {"threads=abc", "threads=-1", "max_isa=avx9", "colour=red", "threads"}) {
    Result<EmbreeDeviceOptions> r = parseEmbreeDeviceOptions(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument) << bad;
    EXPECT_EQ(r.status().message().find('\n'), std::string::npos);
  }
  EXPECT_NE(parseEmbreeDeviceOptions("max_isa=avx9").status().message().find("avx9"), std::string::npos);
  EmbreeDeviceOptions o;
  o.maxIsa = "knl";
  EXPECT_FALSE(EmbreeDevice::create(o).ok());
}

TEST(RayDevice, ProcessDeviceIsSharedAndPinned) {
  Result<std::shared_ptr<EmbreeDevice>> a = EmbreeDevice::process({});
  ASSERT_TRUE(a.ok()) << a.status().message();
  Result<std::shared_ptr<EmbreeDevice>> b = EmbreeDevice::process({});
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a.value().get(), b.value().get());
  EmbreeDeviceOptions other;
  other.maxIsa = "sse2";
  Result<std::shared_ptr<EmbreeDevice>> c = EmbreeDevice::process(other);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("one device per process"), std::string::npos);

  const EmbreeDevice& d = *a.value();
  EXPECT_NE(d.config().find("max_isa=avx2"), std::string::npos) << d.config();
  // Effective ISA: the pin, or less on a CPU without AVX2; never more.
  const int expected = std::min(rank("avx2"), rank(cpuBestEmbreeIsa()));
  EXPECT_EQ(rank(d.isa()), expected) << d.isa();
  EXPECT_FALSE(d.nativePacket16());  // AVX-512 kernels are pinned away
}

TEST(RayDevice, LowerPinIsReported) {
  EmbreeDeviceOptions o;
  o.maxIsa = "sse2";
  o.threads = 1;
  Result<std::shared_ptr<EmbreeDevice>> d = EmbreeDevice::create(o);
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d.value()->isa(), "sse2");
  EXPECT_FALSE(d.value()->nativePacket16());
  EXPECT_EQ(d.value()->config().rfind("threads=1,max_isa=sse2", 0), 0u) << d.value()->config();
}

TEST(RayDevice, EmbreeErrorsBecomeStatus) {
  Result<std::shared_ptr<EmbreeDevice>> r = EmbreeDevice::process({});
  ASSERT_TRUE(r.ok());
  const EmbreeDevice& d = *r.value();
  EXPECT_TRUE(d.takeError("before").isOk());
  // An invalid call: Embree reports it to the callback instead of aborting.
  RTCGeometry g = rtcNewGeometry(d.handle(), static_cast<RTCGeometryType>(9999));
  EXPECT_EQ(g, nullptr);
  const Status s = d.takeError("bad geometry");
  ASSERT_FALSE(s.isOk());
  EXPECT_EQ(s.message().rfind("bad geometry: embree: ", 0), 0u) << s.message();
  EXPECT_TRUE(d.takeError("after").isOk());  // taken: cleared
}

TEST(RayDevice, FlushDenormalsToZeroPerThread) {
  std::thread t([] {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_OFF);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_OFF);
    EXPECT_FALSE(flushDenormalsToZeroEnabled());
    volatile float tiny = 1e-39f;  // a denormal
    volatile float one = 1.0f;
    EXPECT_GT(tiny * one, 0.0f);
    enableFlushDenormalsToZero();
    EXPECT_TRUE(flushDenormalsToZeroEnabled());
    EXPECT_EQ(tiny * one, 0.0f);  // DAZ: the denormal input reads as zero
  });
  t.join();
}

}  // namespace
}  // namespace slabfarm
