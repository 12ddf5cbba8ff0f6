/* shader_in_c: the smallest complete layer shader, in plain C99, built from EILayers.h alone
 * (docs/shader-api.md, "Writing a shader"). It asks the host for one standard layer, the
 * specular property as an 8-bit layer added over the image, and does nothing else: the host
 * fills standard contents itself (spec §3.2), so no FillLayers, SlabLayers or ProcLayers.
 *
 * Parameters (job file): "name" = the layer's name (default "Specular (C)"), "hidden" = "1"
 * writes the layer hidden. An unknown parameter or a bad value fails EIShaderInitialize with
 * one of the positive codes below (the host's message names the shader, the call and the code).
 *
 * Private data: one ShaderData per instance, allocated in EIShaderInitialize, freed in
 * EIShaderCleanup. Only serial calls touch it (InitLayers), so it needs no lock. */
#include <ei/EILayers.h>

#include <stdlib.h>
#include <string.h>

/* Shader's own error codes: positive, so messages tell them from the host's negative ones. */
enum { kErrUnknownParam = 1, kErrNameTooLong = 2, kErrBadValue = 3 };

typedef struct {
  PStr63 layerName;  /* Pascal string, copied from the parameter (host strings are borrowed) */
  UInt32 layerFlag;
  UInt32 layerID;    /* from HostLayerCreateProc: the id later calls would use */
} ShaderData;

/* Copies a C string into a PStr63; 0 when it does not fit (63 bytes at most). */
static int setPStr63(PStr63 out, const char *text) {
  size_t n = strlen(text);
  if (n > 63) return 0;
  out[0] = (uchar)n;
  memcpy(out + 1, text, n);
  return 1;
}

EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = EI_LAYERS_API_VERSION;
  info->shaderFeaturesFlag = 0; /* InitLayers only: it is always called, no flag for it */
  setPStr63(info->shaderName, "shader_in_c");
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  ShaderData *data = (ShaderData *)calloc(1, sizeof(ShaderData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  setPStr63(data->layerName, "Specular (C)");
  data->layerFlag = LFLAG_LAYER;
  for (i = 0; i < rec->paramCount; ++i) {
    const EIShaderParam *p = &rec->params[i];
    SInt32 error = EI_ERR_NONE;
    if (strcmp(p->key, "name") == 0) {
      if (!setPStr63(data->layerName, p->value)) error = kErrNameTooLong;
    } else if (strcmp(p->key, "hidden") == 0) {
      if (strcmp(p->value, "1") == 0) data->layerFlag = LFLAG_LAYER | LFLAG_HIDDEN;
      else if (strcmp(p->value, "0") != 0) error = kErrBadValue;
    } else {
      error = kErrUnknownParam;
    }
    if (error != EI_ERR_NONE) {
      free(data); /* no EIShaderCleanup follows a failed Initialize */
      return error;
    }
  }
  rec->shaderData = data;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *theHostInitLayersPtr) {
  ShaderData *data = (ShaderData *)theHostInitLayersPtr->shaderData;
  EI_LayerInfoRec info;
  SInt32 error;
  memset(&info, 0, sizeof info); /* zero is every field's default, reserved words included */
  info.layerFlag = data->layerFlag;
  info.layerDataType = LDATA_ARGBS8;
  info.layerContentID = LCONTENT_SPECULAR;
  info.layerModePS = EI_MODE_LINEAR_DODGE; /* specular adds to the image below it */
  memcpy(info.layerName, data->layerName, sizeof info.layerName);
  info.layerCreator = EI_FOURCC('s', 'h', 'c', '1');
  error = theHostInitLayersPtr->HostLayerCreateProc(&info);
  if (error != EI_ERR_NONE) return error;
  data->layerID = info.layerID;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  free(shaderData);
  return EI_ERR_NONE;
}
