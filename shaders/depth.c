/* depth: a custom layer the shader fills itself (docs/bundled-shaders.md).
 *
 * What it shows: EIShaderFillLayers. The host calls it for every shaded sub-pixel (from
 * several render threads at once); the shader reads what it needs from the shade record and
 * stores a value with HostLayerShade(LSHADE_CMD_SET_LAYER). Here: the camera-space distance of
 * the first surface, in a float layer "Depth" (hidden: a data layer, not a picture).
 *
 * Parameters (optional, both or neither): near=N, far=F with F > N: the layer holds
 * (depth - near) / (far - near) clamped to 0..1 instead of the raw distance. An unknown key or
 * a bad value fails EIShaderInitialize with one of the codes below.
 *
 * Private data: one DepthData, written by Initialize and InitLayers; FillLayers only reads it,
 * so the concurrent calls need no lock. */
#include <ei/EILayers.h>

#include <float.h>
#include <stdlib.h>
#include <string.h>

enum {
  kErrUnknownParam = 1, /* a key this shader does not know */
  kErrBadNumber = 2,    /* near or far: not a finite number */
  kErrBadRange = 3      /* only one of near/far, or far <= near */
};

typedef struct {
  int normalise;    /* near and far given */
  float near, far;
  UInt32 depthID;   /* the layer, from HostLayerCreateProc */
} DepthData;

static void setPStr63(PStr63 out, const char *text) { /* text: at most 63 bytes */
  size_t n = strlen(text);
  out[0] = (uchar)n;
  memcpy(out + 1, text, n);
}

/* A finite number, the whole text consumed. */
static int parseFloat(const char *text, float *out) {
  char *end;
  double v = strtod(text, &end);
  /* also refuses "nan", "inf" and what does not fit a float */
  if (end == text || *end != '\0' || !(v >= -FLT_MAX && v <= FLT_MAX)) return 0;
  *out = (float)v;
  return 1;
}

EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = EI_LAYERS_API_VERSION;
  info->shaderFeaturesFlag = shaderFillLayersFlag;
  setPStr63(info->shaderName, "depth");
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  int haveNear = 0, haveFar = 0;
  SInt32 error = EI_ERR_NONE;
  DepthData *data = (DepthData *)calloc(1, sizeof(DepthData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  for (i = 0; i < rec->paramCount && error == EI_ERR_NONE; ++i) {
    const EIShaderParam *p = &rec->params[i];
    if (strcmp(p->key, "near") == 0) {
      haveNear = 1;
      if (!parseFloat(p->value, &data->near)) error = kErrBadNumber;
    } else if (strcmp(p->key, "far") == 0) {
      haveFar = 1;
      if (!parseFloat(p->value, &data->far)) error = kErrBadNumber;
    } else {
      error = kErrUnknownParam;
    }
  }
  if (error == EI_ERR_NONE && (haveNear || haveFar)) {
    if (!haveNear || !haveFar || !(data->far > data->near)) error = kErrBadRange;
    data->normalise = 1;
  }
  if (error != EI_ERR_NONE) {
    free(data); /* no EIShaderCleanup follows a failed Initialize */
    return error;
  }
  rec->shaderData = data;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  free(shaderData);
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *theHostInitLayersPtr) {
  DepthData *data = (DepthData *)theHostInitLayersPtr->shaderData;
  EI_LayerInfoRec info;
  SInt32 error;
  memset(&info, 0, sizeof info); /* default: all zero (no surface); every other field 0 */
  info.layerFlag = LFLAG_LAYER | LFLAG_HIDDEN;
  info.layerDataType = LDATA_ARGB_REAL; /* a float: distances are not 0..1 */
  info.layerContentID = LCONTENT_CUSTOM; /* the shader fills it, not the host */
  info.layerModePS = EI_MODE_NORMAL;
  info.layerTransRange[0] = 1; /* only pass 1: the first surface along the ray */
  info.layerTransRange[1] = 1;
  setPStr63(info.layerName, "Depth");
  info.layerCreator = EI_FOURCC('D', 'P', 'T', 'H');
  error = theHostInitLayersPtr->HostLayerCreateProc(&info);
  if (error != EI_ERR_NONE) return error;
  data->depthID = info.layerID; /* keep the id: FillLayers names the layer by it */
  return EI_ERR_NONE;
}

/* Concurrent: touches only the shade record and reads the private data. */
EI_SHADER_EXPORT SInt32 EIShaderFillLayers(EIShaderShadeRec *theShadePtr) {
  const DepthData *data = (const DepthData *)theShadePtr->shaderData;
  ARGB_Real c;
  float value = theShadePtr->depth;
  if (!theShadePtr->hit) return EI_ERR_NONE; /* background: keeps the default, 0 */
  if (data->normalise) {
    /* in double: far - near of two large floats may not fit a float */
    double t = ((double)value - data->near) / ((double)data->far - data->near);
    value = t < 0.0 ? 0.0f : t > 1.0 ? 1.0f : (float)t;
  }
  c.a = 1.0f;
  c.r = c.g = c.b = value;
  return theShadePtr->HostLayerShade(LSHADE_CMD_SET_LAYER, data->depthID, &c);
}
