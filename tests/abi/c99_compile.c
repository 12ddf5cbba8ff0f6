/* c99_compile: proves that EILayers.h is C99 (built with -std=c99 -pedantic -Wall -Wextra
 * -Wstrict-prototypes -Werror, tests/abi/CMakeLists.txt) and that every name the API has
 * exists with the type it should have: each type, constant, callback and entry-point typedef
 * is used below, so a misspelt or retyped name fails the build. The entry points are compared
 * with their pointer typedefs inside sizeof (not evaluated, so nothing needs to link): a
 * prototype that differs from its typedef is a "distinct pointer types" error. Layout and
 * values are pinned in tests/unit/ei_layout_test.cpp; the record sizes are pinned here as
 * well, so the C compiler is held to the same ABI as the C++ one. */
#include <ei/EILayers.h>

#include <stddef.h>

#define C_ASSERT(name, cond) typedef char c_assert_##name[(cond) ? 1 : -1]

/* The version macros are plain arithmetic, usable by the preprocessor. */
#if EI_LAYERS_API_MAJOR(EI_LAYERS_API_VERSION) != EI_LAYERS_API_VERSION_MAJOR || \
    EI_LAYERS_API_MINOR(EI_LAYERS_API_VERSION) != EI_LAYERS_API_VERSION_MINOR
#error "EI_LAYERS_API_VERSION does not split into its major and minor"
#endif
#if EI_LAYERS_API_MAKE_VERSION(1, 0) != 0x00010000u
#error "EI_LAYERS_API_MAKE_VERSION is not (major << 16) | minor"
#endif

/* Fixed widths of the basic types (any platform). */
C_ASSERT(sint32, sizeof(SInt32) == 4 && (SInt32)-1 < 0);
C_ASSERT(uint32, sizeof(UInt32) == 4 && (UInt32)-1 > 0);
C_ASSERT(uchar, sizeof(uchar) == 1 && (uchar)-1 > 0);
C_ASSERT(pstr63, sizeof(PStr63) == 64);
C_ASSERT(pstr255, sizeof(PStr255) == 256);
C_ASSERT(l_rect, sizeof(L_Rect) == 16 && offsetof(L_Rect, height) == 12);
C_ASSERT(argb_real, sizeof(ARGB_Real) == 16 && offsetof(ARGB_Real, b) == 12);
C_ASSERT(rgba, sizeof(RGBA) == 4 && offsetof(RGBA, a) == 3);
C_ASSERT(ei_vector, sizeof(EIVector) == 12 && offsetof(EIVector, z) == 8);

#if defined(__x86_64__) && defined(__linux__)
/* The x86-64 Linux ABI, the same numbers as ei_layout_test.cpp. */
C_ASSERT(layer_info, sizeof(EI_LayerInfoRec) == 208 &&
                         offsetof(EI_LayerInfoRec, layerUserData) == 160);
C_ASSERT(init_layers, sizeof(EIShaderInitLayersRec) == 32 &&
                          offsetof(EIShaderInitLayersRec, HostLayerCreateProc) == 16);
C_ASSERT(shade, sizeof(EIShaderShadeRec) == 152 &&
                    offsetof(EIShaderShadeRec, HostLayerShade) == 112);
C_ASSERT(slab, sizeof(EIShaderSlabLayersRec) == 144 &&
                   offsetof(EIShaderSlabLayersRec, HostLayersWriteProc) == 136);
C_ASSERT(proc, sizeof(EIShaderProcLayersRec) == 376 &&
                   offsetof(EIShaderProcLayersRec, HostLayersWriteSlabLineProc) == 360 &&
                   offsetof(EIShaderProcLayersRec, shaderFullPSDName) == 368);
C_ASSERT(info, sizeof(EIShaderInfoRec) == 108 && offsetof(EIShaderInfoRec, reserved) == 76);
C_ASSERT(param, sizeof(EIShaderParam) == 16);
C_ASSERT(initialize, sizeof(EIShaderInitializeRec) == 64 &&
                         offsetof(EIShaderInitializeRec, params) == 16);
#endif

/* Each entry point has exactly its pointer typedef's type. */
C_ASSERT(entry_information, sizeof(&EIShaderInformation == (EIShaderInformationEntry)0) > 0);
C_ASSERT(entry_initialize, sizeof(&EIShaderInitialize == (EIShaderInitializeEntry)0) > 0);
C_ASSERT(entry_cleanup, sizeof(&EIShaderCleanup == (EIShaderCleanupEntry)0) > 0);
C_ASSERT(entry_init_layers, sizeof(&EIShaderInitLayers == (EIShaderInitLayersEntry)0) > 0);
C_ASSERT(entry_fill_layers, sizeof(&EIShaderFillLayers == (EIShaderFillLayersEntry)0) > 0);
C_ASSERT(entry_slab_layers, sizeof(&EIShaderSlabLayers == (EIShaderSlabLayersEntry)0) > 0);
C_ASSERT(entry_proc_layers, sizeof(&EIShaderProcLayers == (EIShaderProcLayersEntry)0) > 0);
/* ... and the pointer typedefs of the records are pointers to them. */
C_ASSERT(ptr_layer_info, sizeof(*(EI_LayerInfoPtr)0) == sizeof(EI_LayerInfoRec));
C_ASSERT(ptr_init_layers, sizeof(*(EIShaderInitLayersPtr)0) == sizeof(EIShaderInitLayersRec));
C_ASSERT(ptr_shade, sizeof(*(EIShaderShadePtr)0) == sizeof(EIShaderShadeRec));
C_ASSERT(ptr_slab, sizeof(*(EIShaderSlabLayersPtr)0) == sizeof(EIShaderSlabLayersRec));
C_ASSERT(ptr_proc, sizeof(*(EIShaderProcLayersPtr)0) == sizeof(EIShaderProcLayersRec));
C_ASSERT(ptr_info, sizeof(*(EIShaderInfoPtr)0) == sizeof(EIShaderInfoRec));
C_ASSERT(ptr_initialize, sizeof(*(EIShaderInitializePtr)0) == sizeof(EIShaderInitializeRec));

/* Every constant, in the type of the field it goes into. */
static const UInt32 kFeatureFlags[] = {shaderFillLayersFlag, shaderSlabLayersFlag,
                                       shaderProcLayersFlag, shaderProcPSDNameFlag};
static const UInt32 kLayerFlags[] = {LFLAG_LAYER, LFLAG_PROCESS, LFLAG_HIDDEN};
static const UInt32 kDataTypes[] = {LDATA_CUSTOM, LDATA_ARGBS8, LDATA_RGB8, LDATA_ARGB_REAL};
static const SInt32 kContents[] = {
    LCONTENT_CUSTOM,     LCONTENT_DIFFUSE,     LCONTENT_LIGHTS,       LCONTENT_LUMINANCE,
    LCONTENT_SPECULAR,   LCONTENT_AMBIENT,     LCONTENT_REFLECTION,   LCONTENT_REFL_BM,
    LCONTENT_REFRACTION, LCONTENT_TRANSPARENCY, LCONTENT_FOG,         LCONTENT_SHADE_COLOR,
    LCONTENT_COVERAGE,   LCONTENT_GROUP_ID,    LCONTENT_UV,           LCONTENT_PIXEL_MASK,
    LCONTENT_MOTION_BLUR};
static const SInt32 kShadeCommands[] = {LSHADE_CMD_GET_LAYER, LSHADE_CMD_GET_PROPERTY,
                                        LSHADE_CMD_SET_LAYER, LSHADE_CMD_SET_PROPERTY,
                                        LSHADE_CMD_GET_PREV};
static const SInt32 kErrors[] = {EI_ERR_NONE, EI_ERR_BAD_PARAM, EI_ERR_BAD_STATE,
                                 EI_ERR_CANCELLED, EI_ERR_NO_MEMORY};
static const UInt32 kPass[] = {EI_PASS_LAST, EI_PASS_NUMBER_MASK};
static const UInt32 kModes[] = {
    EI_MODE_PASS_THROUGH, EI_MODE_NORMAL,       EI_MODE_DISSOLVE,      EI_MODE_DARKEN,
    EI_MODE_MULTIPLY,     EI_MODE_COLOR_BURN,   EI_MODE_LINEAR_BURN,   EI_MODE_DARKER_COLOR,
    EI_MODE_LIGHTEN,      EI_MODE_SCREEN,       EI_MODE_COLOR_DODGE,   EI_MODE_LINEAR_DODGE,
    EI_MODE_LIGHTER_COLOR, EI_MODE_OVERLAY,     EI_MODE_SOFT_LIGHT,    EI_MODE_HARD_LIGHT,
    EI_MODE_VIVID_LIGHT,  EI_MODE_LINEAR_LIGHT, EI_MODE_PIN_LIGHT,     EI_MODE_HARD_MIX,
    EI_MODE_DIFFERENCE,   EI_MODE_EXCLUSION,    EI_MODE_SUBTRACT,      EI_MODE_DIVIDE,
    EI_MODE_HUE,          EI_MODE_SATURATION,   EI_MODE_COLOR,         EI_MODE_LUMINOSITY};
static const char *const kSymbols[] = {
    EI_SYMBOL_SHADER_INFORMATION, EI_SYMBOL_SHADER_INITIALIZE,  EI_SYMBOL_SHADER_CLEANUP,
    EI_SYMBOL_SHADER_INIT_LAYERS, EI_SYMBOL_SHADER_FILL_LAYERS, EI_SYMBOL_SHADER_SLAB_LAYERS,
    EI_SYMBOL_SHADER_PROC_LAYERS};
C_ASSERT(content_count, sizeof kContents / sizeof kContents[0] == LCONTENT_MOTION_BLUR + 1);

/* Host callbacks written in C: each must match its typedef to be stored in its record. */
static SInt32 createLayer(EI_LayerInfoPtr info) {
  info->layerID = 1;
  return EI_ERR_NONE;
}
static SInt32 enumLayers(UInt32 index, EI_LayerInfoPtr out) {
  (void)out;
  return index == 0 ? EI_ERR_NONE : EI_ERR_BAD_PARAM;
}
static SInt32 layerShade(SInt32 theCommand, UInt32 theID, ARGB_Real *color) {
  (void)theID;
  color->a = 1.0f;
  return theCommand == LSHADE_CMD_GET_LAYER ? EI_ERR_NONE : EI_ERR_BAD_PARAM;
}
static SInt32 layersRead(L_Rect *theRect, UInt32 theLayersCount, UInt32 *theLayersID,
                         uchar *theData) {
  (void)theRect, (void)theLayersID, (void)theData;
  return theLayersCount == 0 ? EI_ERR_BAD_PARAM : EI_ERR_NONE;
}
static SInt32 layersWrite(L_Rect *theRect, UInt32 theLayersCount, UInt32 *theLayersID,
                          uchar *theData) {
  return layersRead(theRect, theLayersCount, theLayersID, theData);
}
static SInt32 writeSlabLine(SInt32 theLine, RGBA *theColor, RGBA *theAlpha) {
  (void)theColor, (void)theAlpha;
  return theLine < 0 ? EI_ERR_CANCELLED : EI_ERR_NONE;
}

/* Fills every record by field name, as a host would; returns a checksum so nothing is dead. */
UInt32 c99CompileUseEveryName(void);
UInt32 c99CompileUseEveryName(void) {
  static const EIShaderParam params[1] = {{"name", "value"}};
  EIShaderInfoRec info = {0};
  EIShaderInitializeRec init = {0};
  EI_LayerInfoRec layer = {0};
  EI_LayerInfoPtr layerPtr = &layer;
  EIShaderInitLayersRec initLayers = {0};
  EIShaderInitLayersPtr initLayersPtr = &initLayers;
  EIShaderShadeRec shade = {0};
  EIShaderSlabLayersRec slab = {0};
  EIShaderSlabLayersPtr slabPtr = &slab;
  EIShaderProcLayersRec proc = {0};
  EIShaderProcLayersPtr procPtr = &proc;
  EILayerCreateProc create = createLayer;
  EILayerEnumProc enumerate = enumLayers;
  EILayerShadeProc shadeProc = layerShade;
  EILayersReadProc read = layersRead;
  EILayersWriteProc write = layersWrite;
  EILayersWriteSlabLineProc writeLine = writeSlabLine;
  EIShaderInformationEntry informationEntry = 0;
  EIShaderInitializeEntry initializeEntry = 0;
  EIShaderCleanupEntry cleanupEntry = 0;
  EIShaderInitLayersEntry initLayersEntry = 0;
  EIShaderFillLayersEntry fillLayersEntry = 0;
  EIShaderSlabLayersEntry slabLayersEntry = 0;
  EIShaderProcLayersEntry procLayersEntry = 0;
  ARGB_Real color = {0.0f, 0.0f, 0.0f, 0.0f};
  RGBA pixels[2] = {{0, 0, 0, 0}, {0, 0, 0, 0}};
  EIVector up = {0.0f, 1.0f, 0.0f};
  L_Rect rect = {0, 0, 2, 1};
  UInt32 ids[1] = {1};
  uchar data[8] = {0};
  char psdName[] = "/out/shot_0001.psd", setName[] = "set", fileName[] = "/shaders/x.so";
  UInt32 sum = 0;
  size_t i;

  info.apiVersion = EI_LAYERS_API_VERSION;
  info.shaderFeaturesFlag = shaderFillLayersFlag | shaderSlabLayersFlag | shaderProcLayersFlag;
  info.shaderName[0] = 0;
  info.shaderVersion = 1;
  info.reserved[7] = 0;

  init.shaderData = &layer;
  init.paramCount = 1;
  init.params = params;
  init.shaderFileName = fileName;
  init.reserved[0] = 0;

  layerPtr->layerID = 0;
  layer.layerFlag = LFLAG_LAYER | LFLAG_HIDDEN;
  layer.layerDataType = LDATA_ARGB_REAL;
  layer.layerDataSize = 0;
  layer.layerContentID = LCONTENT_SHADE_COLOR;
  layer.layerDefault[63] = 0;
  layer.layerParentID = 0;
  layer.layerModePS = EI_MODE_NORMAL;
  layer.layerName[0] = 1;
  layer.layerName[1] = 'x';
  layer.layerCreator = EI_FOURCC('t', 'e', 's', 't');
  layer.layerUserData = &info;
  layer.layerTransRange[0] = 0;
  layer.layerTransRange[1] = 0;
  layer.layerReserved[7] = 0;

  initLayersPtr->shaderData = init.shaderData;
  initLayers.theRenderPassID = 0;
  initLayers.HostLayerCreateProc = create;
  initLayers.HostLayerEnumProc = enumerate;

  shade.shaderData = init.shaderData;
  shade.passNumber = 1;
  shade.subPixelX = shade.subPixelY = 0;
  shade.pixelX = shade.pixelY = 0;
  shade.hit = 1;
  shade.time = 0.5f;
  shade.position = shade.viewDirection = up;
  shade.normal = shade.geometricNormal = up;
  shade.u = shade.v = shade.depth = 1.0f;
  shade.groupID = shade.materialID = shade.facetID = 0;
  shade.HostLayerShade = shadeProc;
  shade.reserved[7] = 0;

  slabPtr->shaderData = init.shaderData;
  slab.shadeRect = slab.shadeSlabRect = slab.shadeImageRect = slab.shadeSlabImageRect = rect;
  slab.shadePixelWidth = slab.shadePixelScale = slab.shadePixelRatio = 1.0f;
  slab.shadeOffsetX = slab.shadeOffsetY = 0.0f;
  slab.shadePerspectiveFlag = 1;
  slab.shaderPassStartFlag = 0;
  slab.shaderPassNomer = 1u | EI_PASS_LAST;
  slab.shaderFullPSDName = psdName;
  slab.shaderSetName = setName;
  slab.shaderFileName = fileName;
  slab.HostLayersReadProc = read;
  slab.HostLayersWriteProc = write;

  procPtr->shaderData = init.shaderData;
  proc.shadeRect = proc.shadeSlabRect = proc.shadeImageRect = proc.shadeSlabImageRect = rect;
  proc.shadePixelWidth = proc.shadePixelScale = proc.shadePixelRatio = 1.0f;
  proc.shadeOffsetX = proc.shadeOffsetY = 0.0f;
  proc.shadePerspectiveFlag = 0;
  proc.shaderLayerID = 1;
  proc.shaderTransparency = 0;
  proc.shaderStatusString[0] = 0;
  proc.HostLayersWriteSlabLineProc = writeLine;

  /* Call through every callback field, as a shader would. */
  sum += (UInt32)initLayers.HostLayerCreateProc(&layer) + layer.layerID;
  sum += (UInt32)initLayers.HostLayerEnumProc(0, &layer);
  sum += (UInt32)shade.HostLayerShade(LSHADE_CMD_GET_LAYER, layer.layerID, &color);
  sum += (UInt32)slab.HostLayersReadProc(&rect, 1, ids, data);
  sum += (UInt32)slab.HostLayersWriteProc(&rect, 1, ids, data);
  sum += (UInt32)proc.HostLayersWriteSlabLineProc(0, pixels, NULL);
  sum += (slab.shaderPassNomer & EI_PASS_NUMBER_MASK) + init.paramCount + info.shaderVersion;
  sum += (UInt32)(informationEntry == 0) + (UInt32)(initializeEntry == 0) +
         (UInt32)(cleanupEntry == 0) + (UInt32)(initLayersEntry == 0) +
         (UInt32)(fillLayersEntry == 0) + (UInt32)(slabLayersEntry == 0) +
         (UInt32)(procLayersEntry == 0);
  for (i = 0; i < sizeof kFeatureFlags / sizeof kFeatureFlags[0]; ++i) sum += kFeatureFlags[i];
  for (i = 0; i < sizeof kLayerFlags / sizeof kLayerFlags[0]; ++i) sum += kLayerFlags[i];
  for (i = 0; i < sizeof kDataTypes / sizeof kDataTypes[0]; ++i) sum += kDataTypes[i];
  for (i = 0; i < sizeof kContents / sizeof kContents[0]; ++i) sum += (UInt32)kContents[i];
  for (i = 0; i < sizeof kShadeCommands / sizeof kShadeCommands[0]; ++i)
    sum += (UInt32)kShadeCommands[i];
  for (i = 0; i < sizeof kErrors / sizeof kErrors[0]; ++i) sum += (UInt32)kErrors[i];
  for (i = 0; i < sizeof kPass / sizeof kPass[0]; ++i) sum += kPass[i];
  for (i = 0; i < sizeof kModes / sizeof kModes[0]; ++i) sum += kModes[i];
  for (i = 0; i < sizeof kSymbols / sizeof kSymbols[0]; ++i) sum += (UInt32)kSymbols[i][0];
  sum += EI_LAYERS_API_MAJOR(info.apiVersion) + EI_LAYERS_API_MINOR(info.apiVersion);
  return sum + (UInt32)up.y + (UInt32)pixels[1].a + (UInt32)color.r;
}
