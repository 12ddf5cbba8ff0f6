// EI_LayerInfoRec <-> LayerDescription (core/shaderhost/src/layer_info_record.h): every field's rule, the
// message naming the field, and the round trip through the registry that Enum relies on.
#include "layer_info_record.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

namespace slabfarm {
namespace {

EI_LayerInfoRec zeroed() {
  EI_LayerInfoRec r;
  std::memset(&r, 0, sizeof r);
  return r;
}

void setName(EI_LayerInfoRec& r, const std::string& name) {
  r.layerName[0] = uchar(name.size());
  std::memcpy(r.layerName + 1, name.data(), name.size());
}

// The conversion's error message for `r` (empty when it converts).
std::string errorOf(const EI_LayerInfoRec& r, const LayerRegistry& registry = LayerRegistry()) {
  Result<LayerDescription> d = layerDescriptionFromRecord(r, registry);
  return d.ok() ? std::string() : d.status().message();
}

TEST(LayerInfoRecord, ZeroedRecordIsALayerWithNoPixelData) {
  Result<LayerDescription> d = layerDescriptionFromRecord(zeroed(), LayerRegistry());
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d.value().flags, 0u);
  EXPECT_EQ(d.value().dataType, LayerDataType::kCustom);
  EXPECT_EQ(d.value().dataSize, 0u);
  EXPECT_EQ(d.value().content, LayerContent::kCustom);
  EXPECT_EQ(d.value().blendKey, kBlendNormal);  // layerModePS 0 = normal
  EXPECT_EQ(d.value().parentId, 0u);
  EXPECT_EQ(d.value().name, "");
  EXPECT_EQ(d.value().passFirst, 0);
  EXPECT_EQ(d.value().passLast, 0);
  EXPECT_EQ(d.value().userData, nullptr);
}

TEST(LayerInfoRecord, EveryFieldIsCarriedOver) {
  LayerRegistry registry;
  ASSERT_TRUE(registry.create(LayerDescription{}).ok());  // id 1: the parent
  EI_LayerInfoRec r = zeroed();
  int userData = 0;
  r.layerID = 77;  // an output field: ignored
  r.layerFlag = LFLAG_LAYER | LFLAG_HIDDEN;
  r.layerDataType = LDATA_CUSTOM;
  r.layerDataSize = 100;
  r.layerContentID = LCONTENT_FOG;
  for (int i = 0; i < 64; ++i) r.layerDefault[i] = uchar(i * 3);
  r.layerParentID = 1;
  r.layerModePS = EI_MODE_SCREEN;
  setName(r, "Nebel \xC3\xBC" "ber dem Tal");
  r.layerCreator = EI_FOURCC('a', 'b', 'c', 'd');
  r.layerUserData = &userData;
  r.layerTransRange[0] = 2;
  r.layerTransRange[1] = 5;
  Result<LayerDescription> d = layerDescriptionFromRecord(r, registry);
  ASSERT_TRUE(d.ok()) << d.status().message();
  const LayerDescription& v = d.value();
  EXPECT_EQ(v.flags, kLayerFlagLayer | kLayerFlagHidden);
  EXPECT_EQ(v.dataType, LayerDataType::kCustom);
  EXPECT_EQ(v.dataSize, 100u);
  EXPECT_EQ(v.content, LayerContent::kFog);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(v.defaultValue[size_t(i)], uint8_t(i * 3)) << i;
  EXPECT_EQ(v.parentId, 1u);
  EXPECT_EQ(v.blendKey, fourCC("scrn"));
  EXPECT_EQ(v.name, "Nebel \xC3\xBC" "ber dem Tal");
  EXPECT_EQ(v.creator, 0x61626364u);
  EXPECT_EQ(v.userData, &userData);
  EXPECT_EQ(v.passFirst, 2);
  EXPECT_EQ(v.passLast, 5);
}

TEST(LayerInfoRecord, StandardTypesTakeZeroOrTheirOwnSize) {
  EI_LayerInfoRec r = zeroed();
  r.layerDataType = LDATA_ARGB_REAL;
  EXPECT_EQ(errorOf(r), "");
  r.layerDataSize = 16;
  EXPECT_EQ(errorOf(r), "");
  r.layerDataSize = 4;
  EXPECT_EQ(errorOf(r), "layerDataSize = 4: data type 3 takes 16 bytes (use 0 or 16)");
  r.layerDataType = LDATA_RGB8;
  r.layerDataSize = 3;
  EXPECT_EQ(errorOf(r), "");
}

TEST(LayerInfoRecord, BadFieldsAreNamed) {
  EI_LayerInfoRec r = zeroed();
  r.layerFlag = 0x9;
  EXPECT_EQ(errorOf(r), "layerFlag = 0x9: unknown bits 0x8 (LFLAG_* are 0x7)");

  r = zeroed();
  r.layerDataType = 9;
  EXPECT_EQ(errorOf(r), "layerDataType = 9: must be 0..3 (LDATA_*)");

  r = zeroed();
  r.layerDataSize = kLayerCustomMaxBytes;
  EXPECT_EQ(errorOf(r), "");
  r.layerDataSize = kLayerCustomMaxBytes + 1;
  EXPECT_EQ(errorOf(r), "layerDataSize = 4097: custom data is at most 4096 bytes");

  r = zeroed();
  r.layerContentID = 17;
  EXPECT_EQ(errorOf(r), "layerContentID = 17: must be 0..16 (LCONTENT_*)");
  r.layerContentID = -1;
  EXPECT_EQ(errorOf(r), "layerContentID = -1: must be 0..16 (LCONTENT_*)");
  r.layerContentID = LCONTENT_MOTION_BLUR;
  EXPECT_EQ(errorOf(r), "");

  r = zeroed();
  r.layerParentID = 1;
  EXPECT_EQ(errorOf(r),
            "layerParentID = 1: no such layer (a parent must be created before its children; 0 exist)");

  r = zeroed();
  r.layerModePS = EI_FOURCC('x', 'y', 'z', 'w');
  EXPECT_EQ(errorOf(r), "layerModePS = 0x78797A77 'xyzw': not a Photoshop blend key (EI_MODE_*)");
  r.layerModePS = EI_MODE_PASS_THROUGH;
  EXPECT_EQ(errorOf(r), "");

  r = zeroed();
  r.layerName[0] = 64;
  EXPECT_EQ(errorOf(r), "layerName: length byte 64 exceeds 63");
  setName(r, "ab\xC3");  // a truncated two-byte sequence
  EXPECT_EQ(errorOf(r), "layerName: not valid UTF-8");
  setName(r, std::string(63, 'n'));
  EXPECT_EQ(errorOf(r), "");

  r = zeroed();
  r.layerTransRange[0] = -1;
  EXPECT_EQ(errorOf(r), "layerTransRange = [-1, 0]: both >= 0 and last 0 or >= first");
  r.layerTransRange[0] = 3;
  r.layerTransRange[1] = 2;
  EXPECT_EQ(errorOf(r), "layerTransRange = [3, 2]: both >= 0 and last 0 or >= first");
  r.layerTransRange[1] = 3;
  EXPECT_EQ(errorOf(r), "");
  r.layerTransRange[1] = 0;
  EXPECT_EQ(errorOf(r), "");

  r = zeroed();
  r.layerReserved[5] = 2;
  EXPECT_EQ(errorOf(r), "layerReserved[5] = 0x2: must be zero");
}

TEST(LayerInfoRecord, RegisteredLayerRoundTripsThroughTheRecord) {
  LayerRegistry registry;
  LayerDescription group;
  group.name = "Group";
  group.blendKey = kBlendPassThrough;
  ASSERT_TRUE(registry.create(group).ok());
  LayerDescription d;
  d.flags = kLayerFlagLayer | kLayerFlagProcess;
  d.dataType = LayerDataType::kArgbS8;
  d.content = LayerContent::kSpecular;
  d.defaultValue[0] = 9;
  d.defaultValue[63] = 1;
  d.parentId = 1;
  d.blendKey = fourCC("lddg");
  d.name = "Glanz \xE2\x98\x85";
  d.creator = fourCC("shc1");
  int userData = 0;
  d.userData = &userData;
  d.passFirst = 1;
  d.passLast = 4;
  ASSERT_TRUE(registry.create(d).ok());

  const EI_LayerInfoRec r = layerRecordFromLayer(registry.layers()[1]);
  EXPECT_EQ(r.layerID, 2u);
  EXPECT_EQ(r.layerDataSize, 4u);  // the element's size, filled for standard types too
  for (UInt32 word : r.layerReserved) EXPECT_EQ(word, 0u);
  Result<LayerDescription> back = layerDescriptionFromRecord(r, registry);
  ASSERT_TRUE(back.ok()) << back.status().message();
  const LayerDescription& b = back.value();
  EXPECT_EQ(b.flags, d.flags);
  EXPECT_EQ(b.dataType, d.dataType);
  EXPECT_EQ(b.dataSize, 0u);
  EXPECT_EQ(b.content, d.content);
  EXPECT_EQ(b.defaultValue, d.defaultValue);
  EXPECT_EQ(b.parentId, d.parentId);
  EXPECT_EQ(b.blendKey, d.blendKey);
  EXPECT_EQ(b.name, d.name);
  EXPECT_EQ(b.creator, d.creator);
  EXPECT_EQ(b.userData, d.userData);
  EXPECT_EQ(b.passFirst, d.passFirst);
  EXPECT_EQ(b.passLast, d.passLast);

  const EI_LayerInfoRec custom = layerRecordFromLayer(registry.layers()[0]);
  EXPECT_EQ(custom.layerModePS, EI_MODE_PASS_THROUGH);
  EXPECT_EQ(custom.layerName[0], 5);
}

TEST(LayerInfoRecord, NameForMessagesIsPrintable) {
  EI_LayerInfoRec r = zeroed();
  setName(r, "Shade\x01 it");
  EXPECT_EQ(layerRecordNameForMessage(r), "Shade_ it");
  setName(r, "Glanz \xE2\x98\x85");
  EXPECT_EQ(layerRecordNameForMessage(r), "Glanz \xE2\x98\x85");
  std::memset(r.layerName, 0, sizeof r.layerName);
  r.layerName[0] = 200;  // a bad length byte is clamped, not read past the field
  EXPECT_EQ(layerRecordNameForMessage(r).size(), 63u);
}

}  // namespace
}  // namespace slabfarm
