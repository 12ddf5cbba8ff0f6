// The worker's bound on one slab (worker_limits.h): at half the memory accepted, one byte over
// refused, and sizes that would overflow saturate.
#include "worker_limits.h"

#include <gtest/gtest.h>

#include <limits>

#include "slabfarm/job_limits.h"

namespace slabfarm::worker {
namespace {

TEST(WorkerLimits, SlabBytesAreStoredSubpixelsPlusRawResultRows) {
  RenderSettings s;
  s.width = 640;
  s.height = 360;
  RenderSettings rows = s;
  rows.height = 16;
  EXPECT_EQ(slabBytes(s, 16), 16 * subpixelRowBytes(s) + frameBytes(rows));
}

TEST(WorkerLimits, HalfTheMemoryAtTheBoundary) {
  RenderSettings s;
  const uint64_t bytes = slabBytes(s, 64);
  EXPECT_TRUE(checkSlabLimits(s, 64, 2 * bytes).isOk());
  const Status st = checkSlabLimits(s, 64, 2 * bytes - 1);
  ASSERT_FALSE(st.isOk());
  EXPECT_NE(st.message().find("a slab of 64 rows, size 640x360, subpixels 4: " + std::to_string(bytes) + " bytes"),
            std::string::npos)
      << st.message();
}

TEST(WorkerLimits, AnAbsurdSlabSaturates) {
  RenderSettings s;
  s.width = s.height = 300000;
  s.subpixels = 8;
  s.layers.assign(1000000, LayerContent::kDiffuse);
  EXPECT_EQ(slabBytes(s, 300000), std::numeric_limits<uint64_t>::max());
  EXPECT_FALSE(checkSlabLimits(s, 300000, std::numeric_limits<uint64_t>::max()).isOk());
}

TEST(WorkerLimits, AFetchedSceneFileIsAQuarterOfTheMemoryAtMost) {
  EXPECT_EQ(fetchLimits(uint64_t(4) << 30).maxBytes, uint64_t(1) << 30);
  EXPECT_EQ(fetchLimits(uint64_t(256) << 30).maxBytes, uint64_t(4) << 30);  // the format's own cap
}

}  // namespace
}  // namespace slabfarm::worker
