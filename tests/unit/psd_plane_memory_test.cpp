// checkPsdPlaneMemory (psd_channel_decode.h; docs/limits.md): decoded planes of at most half of
// the machine's memory pass, one plane more fails with the sizes, before anything is allocated.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "psd_byte_cursor.h"
#include "psd_channel_decode.h"
#include "slabfarm/machine_memory.h"

namespace slabfarm {
namespace {

TEST(PsdPlaneMemoryTest, HalfTheMemoryAtTheBoundary) {
  const std::vector<uint8_t> file(16);
  const uint64_t limit = machineMemoryBytes() / 2;
  const uint64_t width = 30000, height = 30000, planeBytes = width * height * 4;  // depth 32
  const uint64_t fitting = limit / planeBytes;
  {
    PsdParseState state("a.psd");
    PsdByteCursor c(file, 0, file.size(), state);
    EXPECT_TRUE(checkPsdPlaneMemory(c, width, height, 32, fitting));
    EXPECT_TRUE(state.ok());
  }
  PsdParseState state("a.psd");
  PsdByteCursor c(file, 0, file.size(), state);
  EXPECT_FALSE(checkPsdPlaneMemory(c, width, height, 32, fitting + 1));
  EXPECT_NE(state.status().message().find("plane(s) of 30000 x 30000 at depth 32 exceed half of this machine's memory"),
            std::string::npos)
      << state.status().message();
}

TEST(PsdPlaneMemoryTest, DepthOneUnpacksToAByteAPixel) {
  const std::vector<uint8_t> file(16);
  const uint64_t limit = machineMemoryBytes() / 2;
  PsdParseState state("a.psd");
  PsdByteCursor c(file, 0, file.size(), state);
  EXPECT_TRUE(checkPsdPlaneMemory(c, 300000, 1, 1, limit / 300000));
  EXPECT_FALSE(checkPsdPlaneMemory(c, 300000, 1, 1, limit / 300000 + 1));
}

}  // namespace
}  // namespace slabfarm
