// SlabLayerAccess (core/shaderhost/include/slabfarm/slab_layer_access.h): HostLayersReadProc / HostLayersWriteProc over
// a slab's layer storage. Round trips with permuted and repeated ids, the exact byte layout
// against hand-computed buffers, every refusal (code, message, only the first kept, nothing
// copied), BAD_STATE outside bind(), nested binds, and two threads with their own bindings.
#include "slabfarm/slab_layer_access.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <barrier>
#include <cstdint>
#include <cstring>
#include <limits>
#include <thread>
#include <type_traits>
#include <vector>

namespace slabfarm {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

static_assert(std::is_same_v<decltype(&hostLayersRead), EILayersReadProc>);
static_assert(std::is_same_v<decltype(&hostLayersWrite), EILayersWriteProc>);

// Layer ids, in creation order.
constexpr UInt32 kReal = 1;      // ARGB_REAL, 16 bytes
constexpr UInt32 kArgb8 = 2;     // ARGBS8, 4 bytes, default 255, 1, 2, 3
constexpr UInt32 kRgb8 = 3;      // RGB8, 3 bytes
constexpr UInt32 kCustom5 = 4;   // custom, 5 bytes
constexpr UInt32 kNoData = 5;    // custom, 0 bytes
constexpr UInt32 kUnstored = 6;  // ARGBS8, but no block in this slab
const size_t kBytes[] = {0, 16, 4, 3, 5, 0, 4};  // by id

constexpr uint32_t kWidth = 6;
constexpr int64_t kFirstRow = 8;
constexpr uint32_t kRows = 8;
constexpr L_Rect kSlabRect = {0, 8, 6, 8};
const std::string kWho = "shader 'probe' (/x/probe.so)";

LayerRegistry makeRegistry() {
  LayerRegistry r;
  auto add = [&](const char* name, LayerDataType type, uint32_t size) {
    LayerDescription d;
    d.name = name;
    d.dataType = type;
    d.dataSize = size;
    if (type == LayerDataType::kArgbS8) d.defaultValue = {255, 1, 2, 3};
    Result<uint32_t> id = r.create(d);
    EXPECT_TRUE(id.ok()) << id.status().message();
  };
  add("real", LayerDataType::kArgbReal, 0);
  add("argb8", LayerDataType::kArgbS8, 0);
  add("rgb8", LayerDataType::kRgb8, 0);
  add("custom5", LayerDataType::kCustom, 5);
  add("nodata", LayerDataType::kCustom, 0);
  add("unstored", LayerDataType::kArgbS8, 0);
  return r;
}

// A distinct byte for every (layer, sub-pixel, byte) of the region the layout test reads.
uint8_t pattern(UInt32 id, uint32_t x, int64_t y, size_t b) {
  return uint8_t(id * 64 + uint32_t(y - kFirstRow) * 16 + x * 4 + b);
}

class SlabLayerAccessTest : public ::testing::Test {
 protected:
  LayerRegistry registry_ = makeRegistry();
  const char withPixels_[6] = {1, 1, 1, 1, 1, 0};
  SlabLayerStorage storage_{registry_, kWidth, kFirstRow, kRows, withPixels_};

  uint8_t* at(UInt32 id, uint32_t x, int64_t y) { return storage_.element(id - 1, x, y); }
  void fillPattern() {
    for (UInt32 id : {kReal, kArgb8, kRgb8, kCustom5})
      for (int64_t y = kFirstRow; y < kFirstRow + kRows; ++y)
        for (uint32_t x = 0; x < kWidth; ++x)
          for (size_t b = 0; b < kBytes[id]; ++b) at(id, x, y)[b] = pattern(id, x, y, b);
  }
  std::vector<uint8_t> snapshot() const {
    std::vector<uint8_t> all;
    for (size_t i = 0; i < registry_.layers().size(); ++i) {
      std::span<const uint8_t> bytes = storage_.layerBytes(i);
      all.insert(all.end(), bytes.begin(), bytes.end());
    }
    return all;
  }
};

TEST_F(SlabLayerAccessTest, ReadGivesTheHandComputedLayout) {
  fillPattern();
  SlabLayerAccess access(registry_, storage_, kSlabRect, kWho);
  auto scope = access.bind();
  L_Rect rect = {2, 9, 2, 2};
  UInt32 ids[] = {kRgb8, kArgb8};
  // Pixel blocks row-major from (2, 9); in each block rgb8's 3 bytes, then argb8's 4; byte =
  // id * 64 + (y - 8) * 16 + x * 4 + b.
  const uint8_t expected[] = {
      216, 217, 218, 152, 153, 154, 155,  // (2, 9)
      220, 221, 222, 156, 157, 158, 159,  // (3, 9)
      232, 233, 234, 168, 169, 170, 171,  // (2, 10)
      236, 237, 238, 172, 173, 174, 175,  // (3, 10)
  };
  uint8_t data[sizeof expected + 1];
  std::memset(data, 0xEE, sizeof data);
  EXPECT_EQ(hostLayersRead(&rect, 2, ids, data), EI_ERR_NONE);
  EXPECT_EQ(std::vector<uint8_t>(data, data + sizeof expected),
            std::vector<uint8_t>(expected, expected + sizeof expected));
  EXPECT_EQ(data[sizeof expected], 0xEE) << "read past the rect's blocks";
  EXPECT_EQ(access.error(), "");
}

TEST_F(SlabLayerAccessTest, WritePutsTheHandComputedLayoutIntoStorage) {
  SlabLayerAccess access(registry_, storage_, kSlabRect, kWho);
  auto scope = access.bind();
  L_Rect rect = {4, 14, 2, 1};
  UInt32 ids[] = {kArgb8, kCustom5};
  uint8_t data[] = {10, 11, 12, 13, 20, 21, 22, 23, 24,   // (4, 14)
                    30, 31, 32, 33, 40, 41, 42, 43, 44};  // (5, 14)
  EXPECT_EQ(hostLayersWrite(&rect, 2, ids, data), EI_ERR_NONE);
  EXPECT_EQ(std::vector<uint8_t>(at(kArgb8, 4, 14), at(kArgb8, 4, 14) + 4),
            (std::vector<uint8_t>{10, 11, 12, 13}));
  EXPECT_EQ(std::vector<uint8_t>(at(kArgb8, 5, 14), at(kArgb8, 5, 14) + 4),
            (std::vector<uint8_t>{30, 31, 32, 33}));
  EXPECT_EQ(std::vector<uint8_t>(at(kCustom5, 4, 14), at(kCustom5, 4, 14) + 5),
            (std::vector<uint8_t>{20, 21, 22, 23, 24}));
  EXPECT_EQ(std::vector<uint8_t>(at(kCustom5, 5, 14), at(kCustom5, 5, 14) + 5),
            (std::vector<uint8_t>{40, 41, 42, 43, 44}));
  // Neighbours keep the default.
  for (auto [x, y] : {std::pair<uint32_t, int64_t>{3, 14}, {4, 13}, {5, 15}})
    EXPECT_EQ(std::vector<uint8_t>(at(kArgb8, x, y), at(kArgb8, x, y) + 4),
              (std::vector<uint8_t>{255, 1, 2, 3}))
        << x << "," << y;
}

TEST_F(SlabLayerAccessTest, RoundTripWithPermutedAndRepeatedIds) {
  fillPattern();
  SlabLayerAccess access(registry_, storage_, kSlabRect, kWho);
  auto scope = access.bind();
  L_Rect rect = {1, 10, 3, 4};
  // custom5 twice: the later copy wins on write, and read gives it in both places.
  UInt32 ids[] = {kCustom5, kReal, kRgb8, kCustom5};
  const size_t block = 5 + 16 + 3 + 5;
  const size_t offsets[] = {0, 5, 21, 24};
  std::vector<uint8_t> written(size_t(rect.width) * rect.height * block);
  for (size_t i = 0; i < written.size(); ++i) written[i] = uint8_t(i * 7 + 1);
  ASSERT_EQ(hostLayersWrite(&rect, 4, ids, written.data()), EI_ERR_NONE);

  // Storage: the written bytes inside the rect (custom5 from its second copy), the pattern
  // everywhere else, in every layer.
  for (UInt32 id : {kReal, kArgb8, kRgb8, kCustom5})
    for (int64_t y = kFirstRow; y < kFirstRow + kRows; ++y)
      for (uint32_t x = 0; x < kWidth; ++x) {
        const bool inRect = int64_t(x) >= rect.left && int64_t(x) < rect.left + rect.width &&
                            y >= rect.top && y < rect.top + rect.height;
        const size_t offset = id == kReal ? offsets[1] : id == kRgb8 ? offsets[2] : offsets[3];
        const uint8_t* src =
            written.data() + (size_t(y - rect.top) * rect.width + (x - rect.left)) * block + offset;
        for (size_t b = 0; b < kBytes[id]; ++b) {
          const uint8_t want = inRect && id != kArgb8 ? src[b] : pattern(id, x, y, b);
          ASSERT_EQ(at(id, x, y)[b], want) << "layer " << id << " at " << x << "," << y << " byte " << b;
        }
      }

  std::vector<uint8_t> read(written.size(), 0);
  ASSERT_EQ(hostLayersRead(&rect, 4, ids, read.data()), EI_ERR_NONE);
  std::vector<uint8_t> expected = written;
  for (size_t p = 0; p < size_t(rect.width) * rect.height; ++p)
    std::memcpy(&expected[p * block + offsets[0]], &written[p * block + offsets[3]], 5);
  EXPECT_EQ(read, expected);
  EXPECT_NE(read, written);  // the first custom5 copy was really overridden
  EXPECT_EQ(access.error(), "");
}

TEST_F(SlabLayerAccessTest, WholeSlabOneLayerAndAllLayers) {
  SlabLayerAccess access(registry_, storage_, kSlabRect, kWho);
  auto scope = access.bind();
  L_Rect rect = kSlabRect;
  const size_t n = size_t(kWidth) * kRows;
  // One layer: the rows are contiguous on both sides.
  UInt32 one[] = {kReal};
  std::vector<uint8_t> a(n * 16);
  for (size_t i = 0; i < a.size(); ++i) a[i] = uint8_t(i * 13 + 5);
  ASSERT_EQ(hostLayersWrite(&rect, 1, one, a.data()), EI_ERR_NONE);
  EXPECT_EQ(std::memcmp(storage_.layerBytes(kReal - 1).data(), a.data(), a.size()), 0);
  // Every stored layer.
  UInt32 all[] = {kArgb8, kReal, kCustom5, kRgb8};
  std::vector<uint8_t> b(n * (4 + 16 + 5 + 3));
  for (size_t i = 0; i < b.size(); ++i) b[i] = uint8_t(i * 31 + 3);
  ASSERT_EQ(hostLayersWrite(&rect, 4, all, b.data()), EI_ERR_NONE);
  std::vector<uint8_t> back(b.size(), 0);
  ASSERT_EQ(hostLayersRead(&rect, 4, all, back.data()), EI_ERR_NONE);
  EXPECT_EQ(back, b);
  EXPECT_EQ(at(kRgb8, 5, 15)[2], b[(n - 1) * 28 + 27]);
}

// One refused call on a fresh access: the code, the message, and nothing copied.
struct BadCall {
  const char* what;
  bool write;
  bool nullRect;
  L_Rect rect;
  std::vector<UInt32> ids;
  bool nullIds, nullData;
  L_Rect slabRect;
  std::string message;  // after "<who>: <callback>: "
};

TEST_F(SlabLayerAccessTest, EveryRefusalIsBadParamWithOneLineAndCopiesNothing) {
  const L_Rect ok = {1, 9, 2, 2};
  const L_Rect wideSlab = {0, 8, 8, 8};  // wider than the storage
  const int32_t big = std::numeric_limits<int32_t>::max();
  const std::vector<BadCall> cases = {
      {"null rect", false, true, ok, {kReal}, false, false, kSlabRect, "theRect is NULL"},
      {"no layers", true, false, ok, {}, false, false, kSlabRect, "no layers (theLayersCount is 0)"},
      {"no layers, NULL ids", false, false, ok, {}, true, false, kSlabRect,
       "no layers (theLayersCount is 0)"},
      {"null ids", false, false, ok, {kReal}, true, false, kSlabRect, "theLayersID is NULL"},
      {"null data", true, false, ok, {kReal}, false, true, kSlabRect, "theData is NULL"},
      {"zero width", false, false, {1, 9, 0, 2}, {kReal}, false, false, kSlabRect,
       "rect 1,9 0x2 is empty"},
      {"negative height", true, false, {1, 9, 2, -1}, {kReal}, false, false, kSlabRect,
       "rect 1,9 2x-1 is empty"},
      {"above the slab", true, false, {0, 7, 2, 2}, {kReal}, false, false, kSlabRect,
       "rect 0,7 2x2 is not inside shadeSlabRect 0,8 6x8"},
      {"below the slab", false, false, {0, 15, 2, 2}, {kReal}, false, false, kSlabRect,
       "rect 0,15 2x2 is not inside shadeSlabRect 0,8 6x8"},
      {"right of the slab", false, false, {5, 9, 2, 1}, {kReal}, false, false, kSlabRect,
       "rect 5,9 2x1 is not inside shadeSlabRect 0,8 6x8"},
      {"left of the slab", true, false, {-1, 9, 2, 1}, {kReal}, false, false, kSlabRect,
       "rect -1,9 2x1 is not inside shadeSlabRect 0,8 6x8"},
      {"overflowing right edge", true, false, {big, 9, big, 1}, {kReal}, false, false,
       {0, 8, big, 8},
       "rect 2147483647,9 2147483647x1 is not inside shadeSlabRect 0,8 2147483647x8"},
      {"outside the storage", true, false, {5, 9, 2, 1}, {kReal}, false, false, wideSlab,
       "rect 5,9 2x1 is not inside the slab's layer storage 0,8 6x8"},
      {"unknown id", true, false, ok, {kReal, 99}, false, false, kSlabRect,
       "theLayersID[1] = 99 is not a layer"},
      {"id 0", false, false, ok, {0}, false, false, kSlabRect, "theLayersID[0] = 0 is not a layer"},
      {"no pixel data", true, false, ok, {kArgb8, kNoData}, false, false, kSlabRect,
       "layer 'nodata' (id 5) has no sub-pixel data"},
      {"not stored", false, false, ok, {kUnstored}, false, false, kSlabRect,
       "layer 'unstored' (id 6) has no sub-pixel data stored in this slab"},
  };
  fillPattern();
  const std::vector<uint8_t> before = snapshot();
  for (const BadCall& c : cases) {
    SCOPED_TRACE(c.what);
    SlabLayerAccess access(registry_, storage_, c.slabRect, kWho);
    auto scope = access.bind();
    L_Rect rect = c.rect;
    std::vector<UInt32> ids = c.ids;
    std::vector<uint8_t> data(1024, 0xEE);
    UInt32 unused = kReal;  // a non-NULL ids pointer for count 0
    UInt32* idsPtr = c.nullIds ? nullptr : ids.empty() ? &unused : ids.data();
    const auto fn = c.write ? &hostLayersWrite : &hostLayersRead;
    EXPECT_EQ(fn(c.nullRect ? nullptr : &rect, UInt32(ids.size()), idsPtr,
                 c.nullData ? nullptr : data.data()),
              EI_ERR_BAD_PARAM);
    EXPECT_EQ(access.error(),
              kWho + ": " + (c.write ? "HostLayersWriteProc" : "HostLayersReadProc") + ": " +
                  c.message);
    EXPECT_EQ(access.error().find('\n'), std::string::npos);
    EXPECT_EQ(snapshot(), before);
    EXPECT_EQ(data, std::vector<uint8_t>(1024, 0xEE));
  }
}

TEST_F(SlabLayerAccessTest, OnlyTheFirstErrorIsKeptAndLaterGoodCallsStillWork) {
  SlabLayerAccess access(registry_, storage_, kSlabRect, kWho);
  auto scope = access.bind();
  L_Rect rect = {0, 8, 1, 1};
  UInt32 bad[] = {42};
  UInt32 good[] = {kArgb8};
  uint8_t data[4] = {9, 8, 7, 6};
  EXPECT_EQ(hostLayersWrite(&rect, 1, bad, data), EI_ERR_BAD_PARAM);
  EXPECT_EQ(hostLayersRead(nullptr, 1, good, data), EI_ERR_BAD_PARAM);
  EXPECT_EQ(access.error(), kWho + ": HostLayersWriteProc: theLayersID[0] = 42 is not a layer");
  // The shader ignored the code and went on: good calls still work, the error stays.
  EXPECT_EQ(hostLayersWrite(&rect, 1, good, data), EI_ERR_NONE);
  EXPECT_EQ(std::vector<uint8_t>(at(kArgb8, 0, 8), at(kArgb8, 0, 8) + 4),
            (std::vector<uint8_t>{9, 8, 7, 6}));
  EXPECT_THAT(access.error(), HasSubstr("is not a layer"));
}

TEST_F(SlabLayerAccessTest, OutsideABindIsBadStateAndRecordsNothing) {
  SlabLayerAccess access(registry_, storage_, kSlabRect, kWho);
  L_Rect rect = {0, 8, 1, 1};
  UInt32 ids[] = {kArgb8};
  uint8_t data[4] = {1, 2, 3, 4};
  EXPECT_EQ(hostLayersWrite(&rect, 1, ids, data), EI_ERR_BAD_STATE);
  EXPECT_EQ(hostLayersRead(nullptr, 0, nullptr, nullptr), EI_ERR_BAD_STATE);
  {
    auto scope = access.bind();
    EXPECT_EQ(hostLayersRead(&rect, 1, ids, data), EI_ERR_NONE);
  }
  EXPECT_EQ(hostLayersWrite(&rect, 1, ids, data), EI_ERR_BAD_STATE);
  EXPECT_EQ(access.error(), "");
  EXPECT_EQ(std::vector<uint8_t>(data, data + 4), (std::vector<uint8_t>{255, 1, 2, 3}));
  EXPECT_EQ(std::vector<uint8_t>(at(kArgb8, 0, 8), at(kArgb8, 0, 8) + 4),
            (std::vector<uint8_t>{255, 1, 2, 3}));
}

TEST_F(SlabLayerAccessTest, NestedBindsActOnTheInnerAndRestoreTheOuter) {
  LayerRegistry otherRegistry = makeRegistry();
  SlabLayerStorage other(otherRegistry, kWidth, 100, 2);
  SlabLayerAccess outer(registry_, storage_, kSlabRect, "outer");
  SlabLayerAccess inner(otherRegistry, other, {0, 100, 6, 2}, "inner");
  UInt32 ids[] = {kArgb8};
  uint8_t data[4] = {5, 6, 7, 8};
  L_Rect outerRect = {0, 8, 1, 1}, innerRect = {0, 100, 1, 1};
  auto outerScope = outer.bind();
  {
    auto innerScope = inner.bind();
    EXPECT_EQ(hostLayersWrite(&innerRect, 1, ids, data), EI_ERR_NONE);
    EXPECT_EQ(hostLayersWrite(&outerRect, 1, ids, data), EI_ERR_BAD_PARAM);  // not inner's rect
  }
  EXPECT_EQ(hostLayersWrite(&outerRect, 1, ids, data), EI_ERR_NONE);
  EXPECT_THAT(inner.error(), StartsWith("inner: HostLayersWriteProc: rect 0,8 1x1 is not inside"));
  EXPECT_EQ(outer.error(), "");
  EXPECT_EQ(std::memcmp(other.element(kArgb8 - 1, 0, 100), data, 4), 0);
  EXPECT_EQ(std::memcmp(at(kArgb8, 0, 8), data, 4), 0);
}

TEST_F(SlabLayerAccessTest, TwoThreadsWithTheirOwnBindingsDoNotInterfere) {
  LayerRegistry registries[2] = {makeRegistry(), makeRegistry()};
  SlabLayerStorage storages[2] = {SlabLayerStorage(registries[0], kWidth, kFirstRow, kRows),
                                  SlabLayerStorage(registries[1], kWidth, 40, 4)};
  const L_Rect rects[2] = {kSlabRect, {0, 40, 6, 4}};
  std::barrier sync(2);
  bool okay[2] = {false, false};
  std::string errors[2];
  auto work = [&](int t) {
    SlabLayerAccess access(registries[t], storages[t], rects[t], "thread " + std::to_string(t));
    auto scope = access.bind();
    sync.arrive_and_wait();  // both bound before either calls
    L_Rect rect = rects[t];
    UInt32 ids[] = {kRgb8, kReal};
    const size_t n = size_t(rect.width) * rect.height * 19;
    bool good = true;
    for (int round = 0; round < 200; ++round) {
      std::vector<uint8_t> out(n), in(n, 0);
      for (size_t i = 0; i < n; ++i) out[i] = uint8_t(i * 3 + round + t * 101);
      good &= hostLayersWrite(&rect, 2, ids, out.data()) == EI_ERR_NONE;
      good &= hostLayersRead(&rect, 2, ids, in.data()) == EI_ERR_NONE;
      good &= in == out;
    }
    sync.arrive_and_wait();
    okay[t] = good;
    errors[t] = access.error();
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_TRUE(okay[0]);
  EXPECT_TRUE(okay[1]);
  EXPECT_EQ(errors[0], "");
  EXPECT_EQ(errors[1], "");
  // Nothing stays bound on a thread that never bound anything.
  L_Rect rect = kSlabRect;
  UInt32 ids[] = {kReal};
  std::vector<uint8_t> data(size_t(kWidth) * kRows * 16);
  EXPECT_EQ(hostLayersRead(&rect, 1, ids, data.data()), EI_ERR_BAD_STATE);
}

}  // namespace
}  // namespace slabfarm
