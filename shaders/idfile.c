/* idfile: a custom file per slab, beside the PSD (docs/bundled-shaders.md).
 *
 * What it shows: EIShaderSlabLayers and HostLayersReadProc. The shader asks for a standard
 * layer it does not write to the PSD (flags 0): the host still fills it (here the group id of
 * each sub-pixel's first surface). When a slab is done (the end call of its last pass), the
 * shader reads the slab's own sub-pixels back and writes a file of its own: per pixel, the id
 * most of its S*S sub-pixels show (ties: the first in row-major order, as the host's
 * Group ID layer), as a 16-bit binary PGM
 *   `<PSD path without its extension>.ids.<first pixel row, 5 digits>.pgm`
 * covering the slab's rows only. In network rendering these per-slab files are what the
 * workers send to the master (docs/shader-api.md); the folder then holds one file per slab.
 *
 * No parameters: any parameter fails EIShaderInitialize with kErrUnknownParam.
 *
 * Private data: one IdFileData (the layer id), written by InitLayers, read by SlabLayers. */
#include <ei/EILayers.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
  kErrUnknownParam = 1, /* idfile takes no parameters */
  kErrGeometry = 2,     /* the rectangles do not fit together (or S is not 1..8) */
  kErrPathTooLong = 3,  /* the PSD path is too long for the file name */
  kErrWriteFile = 4     /* the PGM could not be written */
};

typedef struct {
  UInt32 groupID; /* the "idfile group" layer */
} IdFileData;

static void setPStr63(PStr63 out, const char *text) { /* text: at most 63 bytes */
  size_t n = strlen(text);
  out[0] = (uchar)n;
  memcpy(out + 1, text, n);
}

EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = EI_LAYERS_API_VERSION;
  info->shaderFeaturesFlag = shaderSlabLayersFlag;
  setPStr63(info->shaderName, "idfile");
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  IdFileData *data;
  if (rec->paramCount != 0) return kErrUnknownParam;
  data = (IdFileData *)calloc(1, sizeof(IdFileData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  rec->shaderData = data;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  free(shaderData);
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *theHostInitLayersPtr) {
  IdFileData *data = (IdFileData *)theHostInitLayersPtr->shaderData;
  EI_LayerInfoRec info;
  SInt32 error;
  memset(&info, 0, sizeof info); /* flags 0: kept per sub-pixel, not written; default 0 */
  info.layerDataType = LDATA_ARGB_REAL;  /* the id exactly, in r (an 8-bit layer could not) */
  info.layerContentID = LCONTENT_GROUP_ID; /* standard: the host fills it */
  setPStr63(info.layerName, "idfile group");
  info.layerCreator = EI_FOURCC('I', 'D', 'F', 'L');
  error = theHostInitLayersPtr->HostLayerCreateProc(&info);
  if (error != EI_ERR_NONE) return error;
  data->groupID = info.layerID;
  return EI_ERR_NONE;
}

/* A sub-pixel's id: r as an integer (the host stores the id as a float); anything else is 0,
 * "no group". */
static UInt32 elementId(const uchar *element) {
  ARGB_Real e;
  memcpy(&e, element, sizeof e);
  return e.r >= 0.5f && e.r < 4294967296.0f ? (UInt32)(e.r + 0.5f) : 0u;
}

/* The id most of the `count` ids (the pixel's sub-pixels, row-major) hold; ties go to the one
 * seen first — the rule of the host's Group ID layer, so the file and the PSD agree. */
static UInt32 majorityId(const UInt32 *ids, int count) {
  int i, j, bestCount = 0;
  UInt32 best = 0;
  for (i = 0; i < count; ++i) {
    int n = 0;
    for (j = 0; j < count; ++j) n += ids[j] == ids[i];
    if (n > bestCount) bestCount = n, best = ids[i]; /* strict: the first seen wins a tie */
  }
  return best;
}

/* "<PSD path without its extension>.ids.<row>.pgm"; 0 when it does not fit. */
static int pgmPath(char *out, size_t capacity, const char *psd, long row) {
  const char *slash = strrchr(psd, '/'), *dot = strrchr(psd, '.');
  size_t stem = dot != NULL && (slash == NULL || dot > slash + 1) ? (size_t)(dot - psd) : strlen(psd);
  int n = snprintf(out, capacity, "%.*s.ids.%05ld.pgm", (int)stem, psd, row);
  return n > 0 && (size_t)n + 5 < capacity; /* room for ".part" */
}

EI_SHADER_EXPORT SInt32 EIShaderSlabLayers(EIShaderSlabLayersRec *theHostSlabPtr) {
  IdFileData *data = (IdFileData *)theHostSlabPtr->shaderData;
  const L_Rect *image = &theHostSlabPtr->shadeImageRect, *own = &theHostSlabPtr->shadeSlabImageRect;
  float scale = theHostSlabPtr->shadePixelScale;
  int s = (int)scale, ok;
  char path[4096], part[4096 + 8];
  L_Rect rect;
  uchar *elements, *line;
  UInt32 ids[64];
  SInt32 error, x, y;
  FILE *file;
  if (theHostSlabPtr->shaderPassStartFlag || !(theHostSlabPtr->shaderPassNomer & EI_PASS_LAST))
    return EI_ERR_NONE; /* only when the slab is done */
  if (s < 1 || s > 8 || (float)s != scale || theHostSlabPtr->shadeRect.width != image->width * s ||
      own->height < 0 || own->top < image->top || own->top + own->height > image->top + image->height)
    return kErrGeometry;
  if (own->height == 0) return EI_ERR_NONE;
  if (!pgmPath(path, sizeof path, theHostSlabPtr->shaderFullPSDName, (long)own->top))
    return kErrPathTooLong;
  /* The slab's own pixel rows, in sub-pixels (not the guard rows: neighbours own those). */
  rect.left = theHostSlabPtr->shadeRect.left;
  rect.top = own->top * s;
  rect.width = image->width * s;
  rect.height = own->height * s;
  elements = (uchar *)malloc((size_t)rect.width * (size_t)rect.height * sizeof(ARGB_Real));
  line = (uchar *)malloc((size_t)image->width * 2);
  if (elements == NULL || line == NULL) {
    free(elements);
    free(line);
    return EI_ERR_NO_MEMORY;
  }
  error = theHostSlabPtr->HostLayersReadProc(&rect, 1, &data->groupID, elements);
  if (error != EI_ERR_NONE) {
    free(elements);
    free(line);
    return error;
  }
  snprintf(part, sizeof part, "%s.part", path); /* written whole, then renamed */
  file = fopen(part, "wb");
  ok = file != NULL &&
       fprintf(file, "P5\n# slabfarm idfile: group ids, rows %ld..%ld of %ldx%ld\n%ld %ld\n65535\n",
               (long)own->top, (long)(own->top + own->height - 1), (long)image->width,
               (long)image->height, (long)image->width, (long)own->height) > 0;
  for (y = 0; y < own->height && ok; ++y) {
    for (x = 0; x < image->width; ++x) {
      int i = 0, sx, sy;
      UInt32 id;
      for (sy = 0; sy < s; ++sy)
        for (sx = 0; sx < s; ++sx) {
          size_t at = ((size_t)(y * s + sy) * (size_t)rect.width + (size_t)(x * s + sx));
          ids[i++] = elementId(elements + at * sizeof(ARGB_Real));
        }
      id = majorityId(ids, s * s);
      if (id > 65535u) id = 65535u; /* PGM's largest 16-bit value */
      line[2 * x] = (uchar)(id >> 8); /* big-endian, as PGM says */
      line[2 * x + 1] = (uchar)id;
    }
    ok = fwrite(line, 2, (size_t)image->width, file) == (size_t)image->width;
  }
  if (file != NULL) ok = fclose(file) == 0 && ok;
  free(elements);
  free(line);
  if (!ok || rename(part, path) != 0) {
    remove(part);
    return kErrWriteFile;
  }
  return EI_ERR_NONE;
}
