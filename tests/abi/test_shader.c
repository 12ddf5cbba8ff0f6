/* test_shader: the host's loader tests' plug-ins (tests/unit/layer_shader_test.cpp), one
 * source built once per variant (tests/abi/CMakeLists.txt, -DTEST_VARIANT=...), each wrong in
 * one way or probing one host rule:
 *   TEST_OK               valid; enumerates the layers that exist, creates one custom layer
 *   TEST_WRONG_MAJOR      reports API 2.0
 *   TEST_NO_INIT_LAYERS   does not export EIShaderInitLayers
 *   TEST_FLAG_NO_SYMBOL   sets shaderFillLayersFlag without EIShaderFillLayers
 *   TEST_UNKNOWN_FEATURE  sets a feature bit the host does not know (0x100)
 *   TEST_INIT_FAILS       EIShaderInitialize returns 5 (so no EIShaderCleanup may follow)
 *   TEST_INIT_LAYERS_FAILS EIShaderInitLayers returns -7
 *   TEST_BAD_DATA_TYPE    creates a layer of data type 9 and ignores the error code
 *   TEST_BAD_PARENT       creates a layer whose parent 999 does not exist
 *   TEST_INFO_FAILS       EIShaderInformation returns 4
 * What happened is appended to the file named by the parameter "log" (one event a line:
 * "param k=v", "enum INDEX ID FLAGS TYPE CONTENT NAME", "enum_end INDEX RC", "create RC ID",
 * "late RC_CREATE RC_ENUM", "cleanup"), so the test sees the host's calls from the inside. */
#include <ei/EILayers.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TEST_OK 0
#define TEST_WRONG_MAJOR 1
#define TEST_NO_INIT_LAYERS 2
#define TEST_FLAG_NO_SYMBOL 3
#define TEST_UNKNOWN_FEATURE 4
#define TEST_INIT_FAILS 5
#define TEST_INIT_LAYERS_FAILS 6
#define TEST_BAD_DATA_TYPE 7
#define TEST_BAD_PARENT 8
#define TEST_INFO_FAILS 9

#ifndef TEST_VARIANT
#error "TEST_VARIANT must be defined"
#endif

typedef struct {
  char log[1024];
  /* Kept past InitLayers on purpose: Cleanup calls them to see the host refuse (BAD_STATE). */
  EILayerCreateProc create;
  EILayerEnumProc enumerate;
} ShaderData;

static void logLine(const ShaderData *data, const char *line) {
  FILE *f;
  if (data == NULL || data->log[0] == '\0') return;
  f = fopen(data->log, "a");
  if (f == NULL) return;
  fprintf(f, "%s\n", line);
  fclose(f);
}


EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = TEST_VARIANT == TEST_WRONG_MAJOR ? EI_LAYERS_API_MAKE_VERSION(2, 0)
                                                      : EI_LAYERS_API_VERSION;
  info->shaderFeaturesFlag = TEST_VARIANT == TEST_FLAG_NO_SYMBOL    ? shaderFillLayersFlag
                             : TEST_VARIANT == TEST_UNKNOWN_FEATURE ? 0x100u
                                                                    : 0u;
  info->shaderName[0] = 11;
  memcpy(info->shaderName + 1, "test shader", 11);
  info->shaderVersion = 3;
  return TEST_VARIANT == TEST_INFO_FAILS ? 4 : EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  char line[1200];
  ShaderData *data = (ShaderData *)calloc(1, sizeof(ShaderData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  for (i = 0; i < rec->paramCount; ++i)
    if (strcmp(rec->params[i].key, "log") == 0)
      snprintf(data->log, sizeof data->log, "%s", rec->params[i].value);
  for (i = 0; i < rec->paramCount; ++i) {
    snprintf(line, sizeof line, "param %s=%s", rec->params[i].key, rec->params[i].value);
    logLine(data, line);
  }
  snprintf(line, sizeof line, "file %s", rec->shaderFileName);
  logLine(data, line);
  if (TEST_VARIANT == TEST_INIT_FAILS) {
    logLine(data, "init_failed");
    free(data);
    return 5;
  }
  rec->shaderData = data;
  return EI_ERR_NONE;
}

#if TEST_VARIANT != TEST_NO_INIT_LAYERS
static void setName(EI_LayerInfoRec *info, const char *name) {
  size_t n = strlen(name);
  info->layerName[0] = (uchar)n;
  memcpy(info->layerName + 1, name, n);
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *rec) {
  ShaderData *data = (ShaderData *)rec->shaderData;
  EI_LayerInfoRec info;
  char line[256];
  UInt32 index = 0;
  SInt32 rc;
  data->create = rec->HostLayerCreateProc;
  data->enumerate = rec->HostLayerEnumProc;
  if (TEST_VARIANT == TEST_INIT_LAYERS_FAILS) return -7;

  /* Every layer that exists so far, until the host says there are no more. */
  for (;;) {
    memset(&info, 0x5A, sizeof info); /* garbage in: the host must fill every field */
    rc = rec->HostLayerEnumProc(index, &info);
    if (rc != EI_ERR_NONE) break;
    snprintf(line, sizeof line, "enum %u %u %u %u %d %.*s", (unsigned)index,
             (unsigned)info.layerID, (unsigned)info.layerFlag, (unsigned)info.layerDataType,
             (int)info.layerContentID, (int)info.layerName[0], (const char *)info.layerName + 1);
    logLine(data, line);
    ++index;
  }
  snprintf(line, sizeof line, "enum_end %u %d", (unsigned)index, (int)rc);
  logLine(data, line);

  memset(&info, 0, sizeof info);
  info.layerFlag = LFLAG_LAYER;
  info.layerDataType = LDATA_CUSTOM;
  info.layerDataSize = 8;
  info.layerContentID = LCONTENT_CUSTOM;
  info.layerDefault[0] = 0xAB;
  info.layerDefault[7] = 0xCD;
  info.layerModePS = EI_MODE_MULTIPLY;
  info.layerCreator = EI_FOURCC('t', 's', 't', '1');
  info.layerUserData = data;
  info.layerTransRange[0] = 2;
  info.layerTransRange[1] = 3;
  setName(&info, "Test custom");
  if (TEST_VARIANT == TEST_BAD_DATA_TYPE) info.layerDataType = 9;
  if (TEST_VARIANT == TEST_BAD_PARENT) info.layerParentID = 999;
  rc = rec->HostLayerCreateProc(&info);
  snprintf(line, sizeof line, "create %d %u", (int)rc, (unsigned)info.layerID);
  logLine(data, line);
  if (TEST_VARIANT == TEST_BAD_DATA_TYPE) return EI_ERR_NONE; /* ignores the code on purpose */
  return rc;
}
#endif

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  ShaderData *data = (ShaderData *)shaderData;
  char line[64];
  if (data != NULL && data->create != NULL) {
    EI_LayerInfoRec info;
    SInt32 rcCreate, rcEnum;
    memset(&info, 0, sizeof info);
    rcCreate = data->create(&info);
    rcEnum = data->enumerate(0, &info);
    snprintf(line, sizeof line, "late %d %d", (int)rcCreate, (int)rcEnum);
    logLine(data, line);
  }
  logLine(data, "cleanup");
  free(data);
  return EI_ERR_NONE;
}
