// EILayers.h: the C API's ABI. Pins sizeof/offsetof of every record and field to the x86-64
// Linux numbers (a change here breaks every built plug-in: it needs a new major version), the
// value of every constant (published values never change), and that the LCONTENT_/LFLAG_/
// LDATA_ values and blend-mode keys agree with the host's C++ side (layer_registry.h,
// blend_mode.h). tests/abi/c99_compile.c holds the same header to C99.
#include "ei/EILayers.h"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string_view>
#include <type_traits>

#include "slabfarm/blend_mode.h"
#include "slabfarm/layer_registry.h"

namespace {

using slabfarm::LayerContent;
using slabfarm::LayerDataType;

// ---- The host's C++ values (compile time) ------------------------------------------------

static_assert(LCONTENT_CUSTOM == int32_t(LayerContent::kCustom));
static_assert(LCONTENT_DIFFUSE == int32_t(LayerContent::kDiffuse));
static_assert(LCONTENT_LIGHTS == int32_t(LayerContent::kLights));
static_assert(LCONTENT_LUMINANCE == int32_t(LayerContent::kLuminance));
static_assert(LCONTENT_SPECULAR == int32_t(LayerContent::kSpecular));
static_assert(LCONTENT_AMBIENT == int32_t(LayerContent::kAmbient));
static_assert(LCONTENT_REFLECTION == int32_t(LayerContent::kReflection));
static_assert(LCONTENT_REFL_BM == int32_t(LayerContent::kReflBm));
static_assert(LCONTENT_REFRACTION == int32_t(LayerContent::kRefraction));
static_assert(LCONTENT_TRANSPARENCY == int32_t(LayerContent::kTransparency));
static_assert(LCONTENT_FOG == int32_t(LayerContent::kFog));
static_assert(LCONTENT_SHADE_COLOR == int32_t(LayerContent::kShadeColor));
static_assert(LCONTENT_COVERAGE == int32_t(LayerContent::kCoverage));
static_assert(LCONTENT_GROUP_ID == int32_t(LayerContent::kGroupId));
static_assert(LCONTENT_UV == int32_t(LayerContent::kUv));
static_assert(LCONTENT_PIXEL_MASK == int32_t(LayerContent::kPixelMask));
static_assert(LCONTENT_MOTION_BLUR == int32_t(LayerContent::kMotionBlur));
static_assert(LCONTENT_MOTION_BLUR + 1 == slabfarm::kLayerContentCount,
              "a content the header lacks, or one the host lacks");

static_assert(LFLAG_LAYER == slabfarm::kLayerFlagLayer);
static_assert(LFLAG_PROCESS == slabfarm::kLayerFlagProcess);
static_assert(LFLAG_HIDDEN == slabfarm::kLayerFlagHidden);
static_assert((LFLAG_LAYER | LFLAG_PROCESS | LFLAG_HIDDEN) == slabfarm::kLayerFlagsKnown);

static_assert(LDATA_CUSTOM == uint32_t(LayerDataType::kCustom));
static_assert(LDATA_ARGBS8 == uint32_t(LayerDataType::kArgbS8));
static_assert(LDATA_RGB8 == uint32_t(LayerDataType::kRgb8));
static_assert(LDATA_ARGB_REAL == uint32_t(LayerDataType::kArgbReal));

static_assert(sizeof(EI_LayerInfoRec::layerDefault) == slabfarm::kLayerDefaultBytes);
static_assert(sizeof(PStr63) - 1 == slabfarm::kLayerNameMaxBytes);
static_assert(EI_MODE_NORMAL == slabfarm::kBlendNormal);
static_assert(EI_MODE_PASS_THROUGH == slabfarm::kBlendPassThrough);
static_assert(EI_MODE_MULTIPLY == slabfarm::kBlendMultiply);
static_assert(EI_MODE_LINEAR_DODGE == slabfarm::kBlendLinearDodge);

// ---- Types of the entry points and callbacks (compile time) ------------------------------

static_assert(std::is_same_v<decltype(&EIShaderInformation), EIShaderInformationEntry>);
static_assert(std::is_same_v<decltype(&EIShaderInitialize), EIShaderInitializeEntry>);
static_assert(std::is_same_v<decltype(&EIShaderCleanup), EIShaderCleanupEntry>);
static_assert(std::is_same_v<decltype(&EIShaderInitLayers), EIShaderInitLayersEntry>);
static_assert(std::is_same_v<decltype(&EIShaderFillLayers), EIShaderFillLayersEntry>);
static_assert(std::is_same_v<decltype(&EIShaderSlabLayers), EIShaderSlabLayersEntry>);
static_assert(std::is_same_v<decltype(&EIShaderProcLayers), EIShaderProcLayersEntry>);
static_assert(std::is_same_v<EILayerCreateProc, int32_t (*)(EI_LayerInfoRec*)>);
static_assert(std::is_same_v<EILayerEnumProc, int32_t (*)(uint32_t, EI_LayerInfoRec*)>);
static_assert(std::is_same_v<EILayerShadeProc, int32_t (*)(int32_t, uint32_t, ARGB_Real*)>);
static_assert(std::is_same_v<EILayersReadProc,
                             int32_t (*)(L_Rect*, uint32_t, uint32_t*, unsigned char*)>);
static_assert(std::is_same_v<EILayersWriteProc, EILayersReadProc>);
static_assert(std::is_same_v<EILayersWriteSlabLineProc, int32_t (*)(int32_t, RGBA*, RGBA*)>);
static_assert(std::is_same_v<EI_LayerInfoPtr, EI_LayerInfoRec*>);
static_assert(std::is_same_v<EIShaderInitLayersPtr, EIShaderInitLayersRec*>);
static_assert(std::is_same_v<EIShaderShadePtr, EIShaderShadeRec*>);
static_assert(std::is_same_v<EIShaderSlabLayersPtr, EIShaderSlabLayersRec*>);
static_assert(std::is_same_v<EIShaderProcLayersPtr, EIShaderProcLayersRec*>);
static_assert(std::is_same_v<EIShaderInfoPtr, EIShaderInfoRec*>);
static_assert(std::is_same_v<EIShaderInitializePtr, EIShaderInitializeRec*>);
static_assert(std::is_same_v<SInt32, int32_t> && std::is_same_v<UInt32, uint32_t> &&
              std::is_same_v<uchar, unsigned char>);

// ---- Layout (x86-64 Linux) -----------------------------------------------------------------

#if defined(__x86_64__) && defined(__linux__)
#define EI_ABI_PINNED 1
#else
#define EI_ABI_PINNED 0
#endif

#define EXPECT_FIELD(Rec, field, offset, size)         \
  do {                                                 \
    EXPECT_EQ(offsetof(Rec, field), size_t(offset)) << #Rec "." #field; \
    EXPECT_EQ(sizeof(Rec::field), size_t(size)) << #Rec "." #field;     \
  } while (0)

TEST(EiLayout, BasicTypes) {
  EXPECT_EQ(sizeof(SInt32), 4u);
  EXPECT_EQ(sizeof(UInt32), 4u);
  EXPECT_EQ(sizeof(uchar), 1u);
  EXPECT_EQ(sizeof(PStr63), 64u);
  EXPECT_EQ(sizeof(PStr255), 256u);
  EXPECT_EQ(sizeof(L_Rect), 16u);
  EXPECT_FIELD(L_Rect, left, 0, 4);
  EXPECT_FIELD(L_Rect, top, 4, 4);
  EXPECT_FIELD(L_Rect, width, 8, 4);
  EXPECT_FIELD(L_Rect, height, 12, 4);
  EXPECT_EQ(sizeof(ARGB_Real), 16u);
  EXPECT_FIELD(ARGB_Real, a, 0, 4);
  EXPECT_FIELD(ARGB_Real, r, 4, 4);
  EXPECT_FIELD(ARGB_Real, g, 8, 4);
  EXPECT_FIELD(ARGB_Real, b, 12, 4);
  EXPECT_EQ(sizeof(RGBA), 4u);
  EXPECT_FIELD(RGBA, r, 0, 1);
  EXPECT_FIELD(RGBA, g, 1, 1);
  EXPECT_FIELD(RGBA, b, 2, 1);
  EXPECT_FIELD(RGBA, a, 3, 1);
  EXPECT_EQ(sizeof(EIVector), 12u);
  EXPECT_FIELD(EIVector, x, 0, 4);
  EXPECT_FIELD(EIVector, y, 4, 4);
  EXPECT_FIELD(EIVector, z, 8, 4);
}

TEST(EiLayout, LayerInfoRec) {
  if (!EI_ABI_PINNED) GTEST_SKIP() << "layout pinned for x86-64 Linux only";
  EXPECT_EQ(sizeof(EI_LayerInfoRec), 208u);
  EXPECT_EQ(alignof(EI_LayerInfoRec), 8u);
  EXPECT_FIELD(EI_LayerInfoRec, layerID, 0, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerFlag, 4, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerDataType, 8, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerDataSize, 12, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerContentID, 16, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerDefault, 20, 64);
  EXPECT_FIELD(EI_LayerInfoRec, layerParentID, 84, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerModePS, 88, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerName, 92, 64);
  EXPECT_FIELD(EI_LayerInfoRec, layerCreator, 156, 4);
  EXPECT_FIELD(EI_LayerInfoRec, layerUserData, 160, 8);
  EXPECT_FIELD(EI_LayerInfoRec, layerTransRange, 168, 8);
  EXPECT_FIELD(EI_LayerInfoRec, layerReserved, 176, 32);
}

TEST(EiLayout, ShaderInitLayersRec) {
  if (!EI_ABI_PINNED) GTEST_SKIP() << "layout pinned for x86-64 Linux only";
  EXPECT_EQ(sizeof(EIShaderInitLayersRec), 32u);
  EXPECT_FIELD(EIShaderInitLayersRec, shaderData, 0, 8);
  EXPECT_FIELD(EIShaderInitLayersRec, theRenderPassID, 8, 4);
  EXPECT_FIELD(EIShaderInitLayersRec, HostLayerCreateProc, 16, 8);
  EXPECT_FIELD(EIShaderInitLayersRec, HostLayerEnumProc, 24, 8);
}

TEST(EiLayout, ShaderShadeRec) {
  if (!EI_ABI_PINNED) GTEST_SKIP() << "layout pinned for x86-64 Linux only";
  EXPECT_EQ(sizeof(EIShaderShadeRec), 152u);
  EXPECT_FIELD(EIShaderShadeRec, shaderData, 0, 8);
  EXPECT_FIELD(EIShaderShadeRec, passNumber, 8, 4);
  EXPECT_FIELD(EIShaderShadeRec, subPixelX, 12, 4);
  EXPECT_FIELD(EIShaderShadeRec, subPixelY, 16, 4);
  EXPECT_FIELD(EIShaderShadeRec, pixelX, 20, 4);
  EXPECT_FIELD(EIShaderShadeRec, pixelY, 24, 4);
  EXPECT_FIELD(EIShaderShadeRec, hit, 28, 4);
  EXPECT_FIELD(EIShaderShadeRec, time, 32, 4);
  EXPECT_FIELD(EIShaderShadeRec, position, 36, 12);
  EXPECT_FIELD(EIShaderShadeRec, normal, 48, 12);
  EXPECT_FIELD(EIShaderShadeRec, geometricNormal, 60, 12);
  EXPECT_FIELD(EIShaderShadeRec, viewDirection, 72, 12);
  EXPECT_FIELD(EIShaderShadeRec, u, 84, 4);
  EXPECT_FIELD(EIShaderShadeRec, v, 88, 4);
  EXPECT_FIELD(EIShaderShadeRec, depth, 92, 4);
  EXPECT_FIELD(EIShaderShadeRec, groupID, 96, 4);
  EXPECT_FIELD(EIShaderShadeRec, materialID, 100, 4);
  EXPECT_FIELD(EIShaderShadeRec, facetID, 104, 4);
  EXPECT_FIELD(EIShaderShadeRec, HostLayerShade, 112, 8);
  EXPECT_FIELD(EIShaderShadeRec, reserved, 120, 32);
}

TEST(EiLayout, ShaderSlabLayersRec) {
  if (!EI_ABI_PINNED) GTEST_SKIP() << "layout pinned for x86-64 Linux only";
  EXPECT_EQ(sizeof(EIShaderSlabLayersRec), 144u);
  EXPECT_FIELD(EIShaderSlabLayersRec, shaderData, 0, 8);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadeRect, 8, 16);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadeSlabRect, 24, 16);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadeImageRect, 40, 16);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadeSlabImageRect, 56, 16);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadePixelWidth, 72, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadePixelScale, 76, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadePixelRatio, 80, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadeOffsetX, 84, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadeOffsetY, 88, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shadePerspectiveFlag, 92, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shaderPassStartFlag, 96, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shaderPassNomer, 100, 4);
  EXPECT_FIELD(EIShaderSlabLayersRec, shaderFullPSDName, 104, 8);
  EXPECT_FIELD(EIShaderSlabLayersRec, shaderSetName, 112, 8);
  EXPECT_FIELD(EIShaderSlabLayersRec, shaderFileName, 120, 8);
  EXPECT_FIELD(EIShaderSlabLayersRec, HostLayersReadProc, 128, 8);
  EXPECT_FIELD(EIShaderSlabLayersRec, HostLayersWriteProc, 136, 8);
}

TEST(EiLayout, ShaderProcLayersRec) {
  if (!EI_ABI_PINNED) GTEST_SKIP() << "layout pinned for x86-64 Linux only";
  EXPECT_EQ(sizeof(EIShaderProcLayersRec), 376u);
  EXPECT_FIELD(EIShaderProcLayersRec, shaderData, 0, 8);
  EXPECT_FIELD(EIShaderProcLayersRec, shadeRect, 8, 16);
  EXPECT_FIELD(EIShaderProcLayersRec, shadeSlabRect, 24, 16);
  EXPECT_FIELD(EIShaderProcLayersRec, shadeImageRect, 40, 16);
  EXPECT_FIELD(EIShaderProcLayersRec, shadeSlabImageRect, 56, 16);
  EXPECT_FIELD(EIShaderProcLayersRec, shadePixelWidth, 72, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shadePixelScale, 76, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shadePixelRatio, 80, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shadeOffsetX, 84, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shadeOffsetY, 88, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shadePerspectiveFlag, 92, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shaderLayerID, 96, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shaderTransparency, 100, 4);
  EXPECT_FIELD(EIShaderProcLayersRec, shaderStatusString, 104, 256);
  EXPECT_FIELD(EIShaderProcLayersRec, HostLayersWriteSlabLineProc, 360, 8);
  EXPECT_FIELD(EIShaderProcLayersRec, shaderFullPSDName, 368, 8);  // API 1.1
}

TEST(EiLayout, ShaderInfoAndInitializeRecs) {
  if (!EI_ABI_PINNED) GTEST_SKIP() << "layout pinned for x86-64 Linux only";
  EXPECT_EQ(sizeof(EIShaderInfoRec), 108u);
  EXPECT_EQ(alignof(EIShaderInfoRec), 4u);
  EXPECT_FIELD(EIShaderInfoRec, apiVersion, 0, 4);
  EXPECT_FIELD(EIShaderInfoRec, shaderFeaturesFlag, 4, 4);
  EXPECT_FIELD(EIShaderInfoRec, shaderName, 8, 64);
  EXPECT_FIELD(EIShaderInfoRec, shaderVersion, 72, 4);
  EXPECT_FIELD(EIShaderInfoRec, reserved, 76, 32);
  EXPECT_EQ(sizeof(EIShaderParam), 16u);
  EXPECT_FIELD(EIShaderParam, key, 0, 8);
  EXPECT_FIELD(EIShaderParam, value, 8, 8);
  EXPECT_EQ(sizeof(EIShaderInitializeRec), 64u);
  EXPECT_FIELD(EIShaderInitializeRec, shaderData, 0, 8);
  EXPECT_FIELD(EIShaderInitializeRec, paramCount, 8, 4);
  EXPECT_FIELD(EIShaderInitializeRec, params, 16, 8);
  EXPECT_FIELD(EIShaderInitializeRec, shaderFileName, 24, 8);
  EXPECT_FIELD(EIShaderInitializeRec, reserved, 32, 32);
}

// ---- Constant values ---------------------------------------------------------------------

TEST(EiConstants, Version) {
  EXPECT_EQ(EI_LAYERS_API_VERSION_MAJOR, 1);
  EXPECT_EQ(EI_LAYERS_API_VERSION_MINOR, 1);
  EXPECT_EQ(EI_LAYERS_API_VERSION, 0x00010001u);
  EXPECT_EQ(EI_LAYERS_API_MAKE_VERSION(2, 3), 0x00020003u);
  EXPECT_EQ(EI_LAYERS_API_MAJOR(0x00020003u), 2u);
  EXPECT_EQ(EI_LAYERS_API_MINOR(0x00020003u), 3u);
  EXPECT_EQ(EI_LAYERS_API_MAJOR(EI_LAYERS_API_VERSION), 1u);
  EXPECT_EQ(EI_LAYERS_API_MINOR(EI_LAYERS_API_VERSION), 1u);
}

TEST(EiConstants, FlagsTypesContentsCommands) {
  EXPECT_EQ(shaderFillLayersFlag, 0x1u);
  EXPECT_EQ(shaderSlabLayersFlag, 0x2u);
  EXPECT_EQ(shaderProcLayersFlag, 0x4u);
  EXPECT_EQ(shaderProcPSDNameFlag, 0x8u);
  EXPECT_EQ(LFLAG_LAYER, 0x1u);
  EXPECT_EQ(LFLAG_PROCESS, 0x2u);
  EXPECT_EQ(LFLAG_HIDDEN, 0x4u);
  EXPECT_EQ(LDATA_CUSTOM, 0u);
  EXPECT_EQ(LDATA_ARGBS8, 1u);
  EXPECT_EQ(LDATA_RGB8, 2u);
  EXPECT_EQ(LDATA_ARGB_REAL, 3u);
  const int32_t contents[] = {
      LCONTENT_CUSTOM,     LCONTENT_DIFFUSE,      LCONTENT_LIGHTS,      LCONTENT_LUMINANCE,
      LCONTENT_SPECULAR,   LCONTENT_AMBIENT,      LCONTENT_REFLECTION,  LCONTENT_REFL_BM,
      LCONTENT_REFRACTION, LCONTENT_TRANSPARENCY, LCONTENT_FOG,         LCONTENT_SHADE_COLOR,
      LCONTENT_COVERAGE,   LCONTENT_GROUP_ID,     LCONTENT_UV,          LCONTENT_PIXEL_MASK,
      LCONTENT_MOTION_BLUR};
  for (int32_t i = 0; i < int32_t(std::size(contents)); ++i) EXPECT_EQ(contents[i], i);
  EXPECT_EQ(LSHADE_CMD_GET_LAYER, 1);
  EXPECT_EQ(LSHADE_CMD_GET_PROPERTY, 2);
  EXPECT_EQ(LSHADE_CMD_SET_LAYER, 3);
  EXPECT_EQ(LSHADE_CMD_SET_PROPERTY, 4);
  EXPECT_EQ(LSHADE_CMD_GET_PREV, 5);
  EXPECT_EQ(EI_PASS_LAST, 0x80000000u);
  EXPECT_EQ(EI_PASS_NUMBER_MASK, 0x7FFFFFFFu);
  EXPECT_EQ(EI_ERR_NONE, 0);
  EXPECT_EQ(EI_ERR_BAD_PARAM, -1);
  EXPECT_EQ(EI_ERR_BAD_STATE, -2);
  EXPECT_EQ(EI_ERR_CANCELLED, -3);
  EXPECT_EQ(EI_ERR_NO_MEMORY, -4);
  EXPECT_EQ(EI_FOURCC('n', 'o', 'r', 'm'), 0x6E6F726Du);
  EXPECT_EQ(EI_FOURCC('\xff', 0, 0, '\x80'), 0xFF000080u) << "chars above 0x7F are bytes";
  EXPECT_EQ(std::string_view(EI_SYMBOL_SHADER_INFORMATION), "EIShaderInformation");
  EXPECT_EQ(std::string_view(EI_SYMBOL_SHADER_INITIALIZE), "EIShaderInitialize");
  EXPECT_EQ(std::string_view(EI_SYMBOL_SHADER_CLEANUP), "EIShaderCleanup");
  EXPECT_EQ(std::string_view(EI_SYMBOL_SHADER_INIT_LAYERS), "EIShaderInitLayers");
  EXPECT_EQ(std::string_view(EI_SYMBOL_SHADER_FILL_LAYERS), "EIShaderFillLayers");
  EXPECT_EQ(std::string_view(EI_SYMBOL_SHADER_SLAB_LAYERS), "EIShaderSlabLayers");
  EXPECT_EQ(std::string_view(EI_SYMBOL_SHADER_PROC_LAYERS), "EIShaderProcLayers");
}

// Every EI_MODE_* is the host's key of the mode of that name, and every host mode has one.
TEST(EiConstants, BlendModesAreTheHostsKeys) {
  struct Mode {
    uint32_t key;
    std::string_view name;
  };
  const Mode modes[] = {
      {EI_MODE_PASS_THROUGH, "pass-through"}, {EI_MODE_NORMAL, "normal"},
      {EI_MODE_DISSOLVE, "dissolve"},         {EI_MODE_DARKEN, "darken"},
      {EI_MODE_MULTIPLY, "multiply"},         {EI_MODE_COLOR_BURN, "color-burn"},
      {EI_MODE_LINEAR_BURN, "linear-burn"},   {EI_MODE_DARKER_COLOR, "darker-color"},
      {EI_MODE_LIGHTEN, "lighten"},           {EI_MODE_SCREEN, "screen"},
      {EI_MODE_COLOR_DODGE, "color-dodge"},   {EI_MODE_LINEAR_DODGE, "linear-dodge"},
      {EI_MODE_LIGHTER_COLOR, "lighter-color"}, {EI_MODE_OVERLAY, "overlay"},
      {EI_MODE_SOFT_LIGHT, "soft-light"},     {EI_MODE_HARD_LIGHT, "hard-light"},
      {EI_MODE_VIVID_LIGHT, "vivid-light"},   {EI_MODE_LINEAR_LIGHT, "linear-light"},
      {EI_MODE_PIN_LIGHT, "pin-light"},       {EI_MODE_HARD_MIX, "hard-mix"},
      {EI_MODE_DIFFERENCE, "difference"},     {EI_MODE_EXCLUSION, "exclusion"},
      {EI_MODE_SUBTRACT, "subtract"},         {EI_MODE_DIVIDE, "divide"},
      {EI_MODE_HUE, "hue"},                   {EI_MODE_SATURATION, "saturation"},
      {EI_MODE_COLOR, "color"},               {EI_MODE_LUMINOSITY, "luminosity"},
  };
  EXPECT_EQ(std::size(modes), slabfarm::blendModes().size());
  for (const Mode& m : modes) {
    EXPECT_EQ(slabfarm::blendModeName(m.key), m.name) << slabfarm::fourCCString(m.key);
  }
}

// A zeroed EI_LayerInfoRec means what the header promises (no pixel data, active in every
// pass) under the host's own rules, and the standard data types have the documented sizes.
TEST(EiConstants, HostReadsDataTypesAndZeroedRecordsAsDocumented) {
  EI_LayerInfoRec info{};
  EXPECT_EQ(slabfarm::layerElementBytes(LayerDataType(info.layerDataType), info.layerDataSize),
            0u);
  EXPECT_TRUE(slabfarm::passInRange(info.layerTransRange[0], info.layerTransRange[1], 1));
  EXPECT_TRUE(slabfarm::passInRange(info.layerTransRange[0], info.layerTransRange[1], 9));
  EXPECT_EQ(slabfarm::layerElementBytes(LayerDataType(LDATA_CUSTOM), 24), 24u);
  EXPECT_EQ(slabfarm::layerElementBytes(LayerDataType(LDATA_ARGBS8), 0), 4u);
  EXPECT_EQ(slabfarm::layerElementBytes(LayerDataType(LDATA_RGB8), 0), 3u);
  EXPECT_EQ(slabfarm::layerElementBytes(LayerDataType(LDATA_ARGB_REAL), 0), sizeof(ARGB_Real));
}

}  // namespace
