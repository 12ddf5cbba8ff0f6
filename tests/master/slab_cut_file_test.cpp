// writeSlabCut / readSlabCut (slab_cut_file.h): a cut read back as written, a damaged one refused.
#include "slab_cut_file.h"

#include <gtest/gtest.h>

#include <fstream>

namespace slabfarm::master {
namespace {

namespace fs = std::filesystem;

fs::path folder(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("slab_cut_file_test_" + name);
  fs::remove_all(dir);
  return dir;
}

TEST(SlabCutFile, ACutReadsBackAsWritten) {
  const fs::path file = folder("roundtrip") / "j1" / "cut";
  const std::vector<SlabSpec> cut{{0, 41, 0.1234567890123}, {41, 64, 0.1234567890124}};
  ASSERT_TRUE(writeSlabCut(file, cut).isOk());
  Result<std::vector<SlabSpec>> back = readSlabCut(file, 64);
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back.value().size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.value()[i].y0, cut[i].y0);
    EXPECT_EQ(back.value()[i].y1, cut[i].y1);
    EXPECT_EQ(back.value()[i].cost, cut[i].cost);  // exactly: %.17g
  }
}

TEST(SlabCutFile, ADamagedCutIsRefusedWithOneLine) {
  const fs::path dir = folder("damaged");
  fs::create_directories(dir);
  auto refusal = [&](const std::string& text, uint32_t height) {
    std::ofstream(dir / "cut") << text;
    Result<std::vector<SlabSpec>> r = readSlabCut(dir / "cut", height);
    EXPECT_FALSE(r.ok()) << text;
    return r.ok() ? std::string() : r.status().message().substr((dir / "cut").string().size());
  };
  EXPECT_EQ(refusal("a cut\n0 64 1\n", 64), ": line 1: not \"slabfarm slab cut 1\"");
  EXPECT_EQ(refusal("slabfarm slab cut 1\n0 30 1\n31 64 1\n", 64),
            ": line 3: rows 31-64: do not continue the cut within 64 rows");
  EXPECT_EQ(refusal("slabfarm slab cut 1\n0 30 1\n30 70 1\n", 64),
            ": line 3: rows 30-70: do not continue the cut within 64 rows");
  EXPECT_EQ(refusal("slabfarm slab cut 1\n0 30 1\n", 64), ": the cut does not reach row 64");
  EXPECT_EQ(refusal("slabfarm slab cut 1\n0 64 -1\n", 64), ": line 2: a cost not finite and >= 0");
  EXPECT_EQ(refusal("slabfarm slab cut 1\n0 64 1 extra\n", 64), ": line 2: not \"y0 y1 cost\"");
  EXPECT_FALSE(readSlabCut(dir / "missing", 64).ok());
}

}  // namespace
}  // namespace slabfarm::master
