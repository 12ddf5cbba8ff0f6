// LayerRegistry and SlabLayerStorage: the host's layer list and its per-slab storage.
#include "slabfarm/layer_registry.h"

#include <gtest/gtest.h>

#include <cstring>

#include "slabfarm/slab_layer_storage.h"

namespace slabfarm {
namespace {

LayerDescription described(const std::string& name, LayerDataType type = LayerDataType::kArgbReal) {
  LayerDescription d;
  d.name = name;
  d.dataType = type;
  return d;
}

TEST(LayerRegistry, IdsFollowCreationOrderAndParentsBecomeGroups) {
  LayerRegistry r;
  ASSERT_EQ(r.create(described("shading")).value(), 1u);
  LayerDescription child = described("lights");
  child.parentId = 1;
  child.blendKey = fourCC("mul ");
  ASSERT_EQ(r.create(child).value(), 2u);
  ASSERT_EQ(r.create(described("mask", LayerDataType::kArgbS8)).value(), 3u);
  EXPECT_TRUE(r.find(1)->isParent);
  EXPECT_FALSE(r.find(2)->isParent);
  EXPECT_EQ(r.find(3)->elementBytes, 4u);
  EXPECT_EQ(r.find(4), nullptr);
  EXPECT_EQ(r.find(0), nullptr);
  EXPECT_EQ(r.indexOf(2), 1);
  EXPECT_EQ(r.indexOf(9), -1);
}

TEST(LayerRegistry, RejectsBadFieldsNamingLayerAndField) {
  LayerRegistry r;
  auto error = [&](LayerDescription d) {
    Result<uint32_t> id = r.create(d);
    EXPECT_FALSE(id.ok());
    return id.ok() ? std::string() : id.status().message();
  };
  LayerDescription d = described(std::string(64, 'n'));
  EXPECT_NE(error(d).find("more than 63"), std::string::npos);
  d = described("orphan");
  d.parentId = 7;
  EXPECT_NE(error(d).find("layer 1 'orphan': parent 7"), std::string::npos) << error(d);
  d = described("modes");
  d.blendKey = fourCC("nope");
  EXPECT_NE(error(d).find("'nope'"), std::string::npos);
  d = described("range");
  d.passFirst = 3;
  d.passLast = 2;
  EXPECT_NE(error(d).find("pass range [3, 2]"), std::string::npos);
  d = described("flags");
  d.flags = 1u << 9;
  EXPECT_NE(error(d).find("flag"), std::string::npos);
  d = described("content");
  d.content = LayerContent(99);
  EXPECT_NE(error(d).find("content id 99"), std::string::npos);
  d = described("huge", LayerDataType::kCustom);
  d.dataSize = kLayerCustomMaxBytes + 1;
  EXPECT_NE(error(d).find("custom data size"), std::string::npos);
  EXPECT_TRUE(r.layers().empty());  // nothing half-created
}

TEST(LayerRegistry, PassRanges) {
  LayerDescription d;
  EXPECT_TRUE(layerActiveInPass(d, 1));
  EXPECT_TRUE(layerActiveInPass(d, 9));
  d.passFirst = 2;
  EXPECT_FALSE(layerActiveInPass(d, 1));
  EXPECT_TRUE(layerActiveInPass(d, 2));
  EXPECT_TRUE(layerActiveInPass(d, 50));
  d.passLast = 3;
  EXPECT_TRUE(layerActiveInPass(d, 3));
  EXPECT_FALSE(layerActiveInPass(d, 4));
}

TEST(LayerRegistry, ContentNamesFollowTheSpecOrder) {
  EXPECT_STREQ(layerContentName(LayerContent::kCustom), "custom");
  EXPECT_STREQ(layerContentName(LayerContent::kReflBm), "refl_bm");
  EXPECT_STREQ(layerContentName(LayerContent::kShadeColor), "shade_color");
  EXPECT_STREQ(layerContentName(LayerContent::kMotionBlur), "motion_blur");
  EXPECT_STREQ(layerContentName(LayerContent(kLayerContentCount)), "unknown");
}

TEST(SlabLayerStorage, DefaultsAddressingAndReset) {
  LayerRegistry r;
  LayerDescription colour = described("colour");
  const float def[4] = {1.0f, 0.25f, 0.5f, 0.75f};
  std::memcpy(colour.defaultValue.data(), def, sizeof def);
  ASSERT_TRUE(r.create(colour).ok());
  ASSERT_TRUE(r.create(described("service only", LayerDataType::kCustom)).ok());  // size 0
  LayerDescription big = described("big", LayerDataType::kCustom);
  big.dataSize = 100;
  big.defaultValue.fill(0xAB);
  ASSERT_TRUE(r.create(big).ok());

  SlabLayerStorage s(r, 5, 40, 3);  // sub-pixel rows 40..42
  EXPECT_EQ(SlabLayerStorage::bytesPerRow(r, 5), size_t(5 * (16 + 0 + 100)));
  EXPECT_TRUE(s.contains(4, 42));
  EXPECT_FALSE(s.contains(5, 40));
  EXPECT_FALSE(s.contains(0, 39));
  EXPECT_FALSE(s.contains(0, 43));
  EXPECT_EQ(s.element(1, 0, 40), nullptr);
  EXPECT_TRUE(s.layerBytes(1).empty());
  ASSERT_EQ(s.layerBytes(0).size(), 5u * 3u * 16u);
  for (uint32_t x = 0; x < 5; ++x) {
    for (int64_t y = 40; y < 43; ++y) {
      float v[4];
      std::memcpy(v, s.element(0, x, y), sizeof v);
      EXPECT_EQ(std::memcmp(v, def, sizeof v), 0);
      const uint8_t* e = s.element(2, x, y);
      EXPECT_EQ(e[0], 0xAB);
      EXPECT_EQ(e[63], 0xAB);
      EXPECT_EQ(e[64], 0);  // past the 64-byte default block
      EXPECT_EQ(e[99], 0);
    }
  }
  // Global addressing: (x, y) lands at row y - firstRow.
  float one = 9.0f;
  std::memcpy(s.element(0, 3, 41), &one, 4);
  EXPECT_EQ(s.element(0, 3, 41) - s.layerBytes(0).data(), ptrdiff_t((1 * 5 + 3) * 16));
  s.reset();
  float back;
  std::memcpy(&back, s.element(0, 3, 41), 4);
  EXPECT_EQ(back, 1.0f);
}

}  // namespace
}  // namespace slabfarm
