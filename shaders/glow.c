/* glow: a post-processed layer, the document's §6.1 scheme end to end
 * (docs/bundled-shaders.md).
 *
 * What it shows, one entry point per step:
 *   1. EIShaderInitLayers: a hidden working layer "Glow source" (not written to the PSD) and
 *      the output layer "Glow" (LFLAG_PROCESS: the host asks the shader to render it);
 *   2. EIShaderFillLayers: per sub-pixel and pass, what the pass adds to the final colour above
 *      a threshold is summed into "Glow source";
 *   3. EIShaderSlabLayers: at the end of each slab's last pass, the slab's own sub-pixel rows of
 *      "Glow source" are read back (HostLayersReadProc) and saved in a temp file beside the PSD;
 *   4. EIShaderProcLayers: after all slabs, the temp files are loaded into one frame, blurred
 *      (a gaussian, at sub-pixel resolution: before anti-aliasing), and handed to the host row
 *      by row (HostLayersWriteSlabLineProc), which anti-aliases them into the PSD layer "Glow",
 *      a linear-dodge layer that adds the glow over the image. The temp files are removed.
 *
 * Parameters (optional): threshold=T (default 0.8: what a colour channel gives above it
 * glows), radius=R (pixels, default 4: the gaussian's sigma; 0 = no blur), gain=G (default 1).
 * An unknown key or a bad value fails EIShaderInitialize with one of the codes below.
 *
 * Temp file `<PSD path>.glow<source layer id>.<first sub-pixel row, 8 digits>.tmp` (written as `.part`, then
 * renamed, so a half-written file is never read): a 20-byte header, the magic "SFGLOW01" then
 * little-endian UInt32 width, first row, rows (sub-pixels); then rows * width * (r, g, b) as
 * little-endian IEEE floats, row by row.
 *
 * ProcLayers finds the files through its record's shaderFullPSDName (API 1.1,
 * shaderProcPSDNameFlag): on a farm it runs on the master, which saw no SlabLayers call.
 *
 * Private data: one GlowData. FillLayers (concurrent) only reads it; SlabLayers (serial) adds
 * the temp files it wrote to a list that Cleanup removes if ProcLayers never read them. */
#define _POSIX_C_SOURCE 200809L /* opendir, readdir */

#include <ei/EILayers.h>

#include <dirent.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum {
  kErrUnknownParam = 1, /* a key this shader does not know */
  kErrBadNumber = 2,    /* threshold, radius or gain: not a number in its range */
  kErrGeometry = 3,     /* the rectangles do not fit together (or S is not 1..8) */
  kErrPathTooLong = 4,  /* the PSD path is 4096 bytes or longer */
  kErrWriteFile = 5,    /* a temp file could not be written */
  kErrWrongLayer = 6,   /* ProcLayers for a layer that is not "Glow" */
  kErrNoPSDName = 7,    /* ProcLayers without a PSD name (shaderFullPSDName empty) */
  kErrListFolder = 8,   /* the PSD's folder could not be listed */
  kErrBadTempFile = 9,  /* a temp file is malformed or does not fit the frame */
  kErrMissingRows = 10  /* the temp files miss some rows of the frame, or hold one twice */
};

static const char kMagic[8] = {'S', 'F', 'G', 'L', 'O', 'W', '0', '1'};
#define kHeaderBytes 20

typedef struct {
  float threshold, radius, gain;
  UInt32 sourceID, glowID; /* from HostLayerCreateProc */
  /* Temp files written and not yet read by ProcLayers: when the render is cancelled or fails
   * before its Proc phase, Cleanup removes them. */
  char **pending;
  size_t pendingCount;
} GlowData;

/* Forgets the pending temp files; removes them too when `remove_files`. */
static void dropPending(GlowData *data, int remove_files) {
  size_t i;
  for (i = 0; i < data->pendingCount; ++i) {
    if (remove_files) remove(data->pending[i]);
    free(data->pending[i]);
  }
  free(data->pending);
  data->pending = NULL;
  data->pendingCount = 0;
}

/* Remembers a temp file just written; 0 when out of memory. */
static int addPending(GlowData *data, const char *path) {
  char **grown = (char **)realloc(data->pending, (data->pendingCount + 1) * sizeof(char *));
  if (grown == NULL) return 0;
  data->pending = grown;
  data->pending[data->pendingCount] = (char *)malloc(strlen(path) + 1);
  if (data->pending[data->pendingCount] == NULL) return 0;
  strcpy(data->pending[data->pendingCount++], path);
  return 1;
}

static void setPStr(uchar *out, size_t capacity, const char *text) {
  size_t n = strlen(text);
  if (n > capacity) n = capacity;
  out[0] = (uchar)n;
  memcpy(out + 1, text, n);
}

/* A finite number in [low, high], the whole text consumed. */
static int parseNumber(const char *text, double low, double high, float *out) {
  char *end;
  double v = strtod(text, &end);
  if (end == text || *end != '\0' || !(v >= low && v <= high)) return 0;
  *out = (float)v;
  return 1;
}

/* ---- Information, Initialize, Cleanup ------------------------------------------------------ */

EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = EI_LAYERS_API_VERSION;
  /* shaderProcPSDNameFlag (API 1.1): ProcLayers reads the PSD's name from its record, because
   * on a farm it runs on the master, which never saw this shader's SlabLayers calls. */
  info->shaderFeaturesFlag =
      shaderFillLayersFlag | shaderSlabLayersFlag | shaderProcLayersFlag | shaderProcPSDNameFlag;
  setPStr(info->shaderName, 63, "glow");
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  GlowData *data = (GlowData *)calloc(1, sizeof(GlowData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  data->threshold = 0.8f;
  data->radius = 4.0f;
  data->gain = 1.0f;
  for (i = 0; i < rec->paramCount; ++i) {
    const EIShaderParam *p = &rec->params[i];
    SInt32 error = EI_ERR_NONE;
    /* radius: at most 256 pixels, so the kernel and its run time stay bounded */
    if (strcmp(p->key, "threshold") == 0) {
      if (!parseNumber(p->value, 0.0, FLT_MAX, &data->threshold)) error = kErrBadNumber;
    } else if (strcmp(p->key, "radius") == 0) {
      if (!parseNumber(p->value, 0.0, 256.0, &data->radius)) error = kErrBadNumber;
    } else if (strcmp(p->key, "gain") == 0) {
      if (!parseNumber(p->value, 0.0, FLT_MAX, &data->gain)) error = kErrBadNumber;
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

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  if (shaderData != NULL) dropPending((GlowData *)shaderData, 1);
  free(shaderData);
  return EI_ERR_NONE;
}

/* ---- InitLayers ---------------------------------------------------------------------------- */

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *theHostInitLayersPtr) {
  GlowData *data = (GlowData *)theHostInitLayersPtr->shaderData;
  EI_LayerInfoRec info;
  SInt32 error;
  /* The working layer: floats (glow may exceed 1), not written, every pass, default zero. */
  memset(&info, 0, sizeof info);
  info.layerDataType = LDATA_ARGB_REAL;
  info.layerContentID = LCONTENT_CUSTOM;
  setPStr(info.layerName, 63, "Glow source");
  info.layerCreator = EI_FOURCC('G', 'L', 'O', 'W');
  error = theHostInitLayersPtr->HostLayerCreateProc(&info);
  if (error != EI_ERR_NONE) return error;
  data->sourceID = info.layerID;
  /* The output layer: rendered by ProcLayers, added over the image. */
  memset(&info, 0, sizeof info);
  info.layerFlag = LFLAG_LAYER | LFLAG_PROCESS;
  info.layerDataType = LDATA_ARGBS8;
  info.layerContentID = LCONTENT_CUSTOM;
  info.layerModePS = EI_MODE_LINEAR_DODGE;
  setPStr(info.layerName, 63, "Glow");
  info.layerCreator = EI_FOURCC('G', 'L', 'O', 'W');
  error = theHostInitLayersPtr->HostLayerCreateProc(&info);
  if (error != EI_ERR_NONE) return error;
  data->glowID = info.layerID;
  return EI_ERR_NONE;
}

/* ---- FillLayers: concurrent; reads the private data only ----------------------------------- */

static float brightPart(float channel, float threshold, float weight) {
  float over = channel - threshold;
  return over > 0.0f ? over * weight : 0.0f;
}

EI_SHADER_EXPORT SInt32 EIShaderFillLayers(EIShaderShadeRec *theShadePtr) {
  const GlowData *data = (const GlowData *)theShadePtr->shaderData;
  ARGB_Real c, g;
  /* The pass's shade colour and (in a) its weight: a * rgb is what this pass adds to the
   * sub-pixel's final colour, so the passes' bright parts sum like the image does. */
  SInt32 error = theShadePtr->HostLayerShade(LSHADE_CMD_GET_PROPERTY, LCONTENT_SHADE_COLOR, &c);
  if (error != EI_ERR_NONE) return error;
  error = theShadePtr->HostLayerShade(LSHADE_CMD_GET_LAYER, data->sourceID, &g);
  if (error != EI_ERR_NONE) return error;
  g.r += brightPart(c.r, data->threshold, c.a);
  g.g += brightPart(c.g, data->threshold, c.a);
  g.b += brightPart(c.b, data->threshold, c.a);
  g.a = 1.0f;
  return theShadePtr->HostLayerShade(LSHADE_CMD_SET_LAYER, data->sourceID, &g);
}

/* ---- SlabLayers: the slab's glow source into a temp file ---------------------------------- */

static void putU32(uchar *p, UInt32 v) {
  p[0] = (uchar)v, p[1] = (uchar)(v >> 8), p[2] = (uchar)(v >> 16), p[3] = (uchar)(v >> 24);
}
static UInt32 getU32(const uchar *p) {
  return (UInt32)p[0] | (UInt32)p[1] << 8 | (UInt32)p[2] << 16 | (UInt32)p[3] << 24;
}
static void putFloat(uchar *p, float f) {
  UInt32 v;
  memcpy(&v, &f, sizeof v);
  putU32(p, v);
}
static float getFloat(const uchar *p) {
  UInt32 v = getU32(p);
  float f;
  memcpy(&f, &v, sizeof f);
  return f;
}

/* S from the record: a whole number 1..8, or 0. */
static int pixelScale(float scale) {
  int s = (int)scale;
  return s >= 1 && s <= 8 && (float)s == scale ? s : 0;
}

/* Writes rows * width ARGB_Real elements (from the ReadProc) as the temp file `path`. */
static SInt32 writeTempFile(const char *path, const uchar *elements, SInt32 width,
                            SInt32 firstRow, SInt32 rows) {
  char part[4096 + 64 + 8]; /* path: at most 4096 + 64 bytes */
  uchar header[kHeaderBytes];
  uchar *line = (uchar *)malloc((size_t)width * 12);
  FILE *file;
  int ok;
  SInt32 x, y;
  if (line == NULL) return EI_ERR_NO_MEMORY;
  snprintf(part, sizeof part, "%s.part", path);
  file = fopen(part, "wb");
  if (file == NULL) {
    free(line);
    return kErrWriteFile;
  }
  memcpy(header, kMagic, sizeof kMagic);
  putU32(header + 8, (UInt32)width);
  putU32(header + 12, (UInt32)firstRow);
  putU32(header + 16, (UInt32)rows);
  ok = fwrite(header, 1, sizeof header, file) == sizeof header;
  for (y = 0; y < rows && ok; ++y) {
    for (x = 0; x < width; ++x) {
      ARGB_Real e;
      memcpy(&e, elements + ((size_t)y * (size_t)width + (size_t)x) * sizeof e, sizeof e);
      putFloat(line + 12 * x, e.r);
      putFloat(line + 12 * x + 4, e.g);
      putFloat(line + 12 * x + 8, e.b);
    }
    ok = fwrite(line, 12, (size_t)width, file) == (size_t)width;
  }
  ok = fclose(file) == 0 && ok;
  free(line);
  if (!ok || rename(part, path) != 0) {
    remove(part);
    return kErrWriteFile;
  }
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderSlabLayers(EIShaderSlabLayersRec *theHostSlabPtr) {
  GlowData *data = (GlowData *)theHostSlabPtr->shaderData;
  const L_Rect *image = &theHostSlabPtr->shadeImageRect, *own = &theHostSlabPtr->shadeSlabImageRect;
  int s = pixelScale(theHostSlabPtr->shadePixelScale);
  char path[4096 + 64];
  L_Rect rect;
  uchar *elements;
  SInt32 error;
  /* Only when the slab is done: the end call of its last pass. */
  if (theHostSlabPtr->shaderPassStartFlag || !(theHostSlabPtr->shaderPassNomer & EI_PASS_LAST))
    return EI_ERR_NONE;
  if (s == 0 || theHostSlabPtr->shadeRect.width != image->width * s ||
      theHostSlabPtr->shadeRect.height != image->height * s || own->top < image->top ||
      own->height < 0 || own->top + own->height > image->top + image->height)
    return kErrGeometry;
  if (strlen(theHostSlabPtr->shaderFullPSDName) >= 4096) return kErrPathTooLong;
  if (own->height == 0) return EI_ERR_NONE;
  /* The slab's OWN rows, in sub-pixels: its guard rows belong to its neighbours' files. */
  rect.left = theHostSlabPtr->shadeRect.left;
  rect.top = own->top * s;
  rect.width = theHostSlabPtr->shadeRect.width;
  rect.height = own->height * s;
  elements = (uchar *)malloc((size_t)rect.width * (size_t)rect.height * sizeof(ARGB_Real));
  if (elements == NULL) return EI_ERR_NO_MEMORY;
  error = theHostSlabPtr->HostLayersReadProc(&rect, 1, &data->sourceID, elements);
  if (error == EI_ERR_NONE) {
    /* The source layer's id in the name: two glow instances in one job keep their files apart. */
    snprintf(path, sizeof path, "%s.glow%lu.%08ld.tmp", theHostSlabPtr->shaderFullPSDName,
             (unsigned long)data->sourceID, (long)rect.top);
    error = writeTempFile(path, elements, rect.width, rect.top, rect.height);
    if (error == EI_ERR_NONE && !addPending(data, path)) {
      remove(path);
      error = EI_ERR_NO_MEMORY;
    }
  }
  free(elements);
  return error;
}

/* ---- ProcLayers: load, blur, write, remove ------------------------------------------------- */

/* Loads one temp file into the frame's rows (frame: width * height rgb floats from row top). */
static SInt32 loadTempFile(const char *path, long nameRow, float *frame, uchar *rowSeen,
                           const L_Rect *rect) {
  uchar header[kHeaderBytes];
  uchar *line = (uchar *)malloc((size_t)rect->width * 12);
  FILE *file = fopen(path, "rb");
  SInt32 error = EI_ERR_NONE;
  UInt32 width, first, rows, y;
  int x;
  if (line == NULL || file == NULL) {
    free(line);
    if (file != NULL) fclose(file);
    return line == NULL ? EI_ERR_NO_MEMORY : kErrBadTempFile;
  }
  if (fread(header, 1, sizeof header, file) != sizeof header ||
      memcmp(header, kMagic, sizeof kMagic) != 0) {
    error = kErrBadTempFile;
  } else {
    width = getU32(header + 8), first = getU32(header + 12), rows = getU32(header + 16);
    /* the name's row, the frame's width and rows inside the frame (unsigned: no overflow) */
    if (width != (UInt32)rect->width || (long)first != nameRow || rows == 0 ||
        first < (UInt32)rect->top || first - (UInt32)rect->top > (UInt32)rect->height ||
        rows > (UInt32)rect->height - (first - (UInt32)rect->top))
      error = kErrBadTempFile;
  }
  for (y = 0; error == EI_ERR_NONE && y < rows; ++y) {
    UInt32 row = first - (UInt32)rect->top + y;
    float *out = frame + (size_t)row * (size_t)rect->width * 3;
    if (fread(line, 12, (size_t)width, file) != (size_t)width) {
      error = kErrBadTempFile;
    } else if (rowSeen[row]) {
      error = kErrMissingRows; /* two files hold this row: leftovers of another render */
    } else {
      rowSeen[row] = 1;
      for (x = 0; x < 3 * rect->width; ++x) out[x] = getFloat(line + 4 * x);
    }
  }
  if (error == EI_ERR_NONE && fgetc(file) != EOF) error = kErrBadTempFile; /* trailing bytes */
  fclose(file);
  free(line);
  return error;
}

/* "<prefix><digits>.tmp": the digits' value, else -1. */
static long tempFileRow(const char *name, const char *prefix) {
  size_t n = strlen(prefix), len = strlen(name), i;
  long row = 0;
  if (len < n + 8 + 4 || strncmp(name, prefix, n) != 0 || strcmp(name + len - 4, ".tmp") != 0)
    return -1;
  for (i = n; i < len - 4; ++i) {
    if (name[i] < '0' || name[i] > '9' || row > 100000000L) return -1;
    row = row * 10 + (name[i] - '0');
  }
  return row;
}

/* One separable gaussian pass over `count` lines of `n` samples (3 floats each); sample i of
 * line j at base + j * lineStride + i * stride. The line is first copied with `taps` reflected
 * samples on each side, half-sample symmetric (-1 -> 0, -2 -> 1, n -> n-1, ...): with a
 * symmetric kernel that sums to 1, every sample then gives out exactly its energy. */
static void blurLines(float *base, size_t count, size_t lineStride, size_t n, size_t stride,
                      const double *kernel, size_t taps, float *padded) {
  size_t j, i, k, c;
  for (j = 0; j < count; ++j) {
    float *line = base + j * lineStride;
    for (i = 0; i < n + 2 * taps; ++i) {
      long period = 2 * (long)n, m = ((long)i - (long)taps) % period;
      if (m < 0) m += period;
      if (m >= (long)n) m = period - 1 - m;
      for (c = 0; c < 3; ++c) padded[3 * i + c] = line[(size_t)m * stride + c];
    }
    for (i = 0; i < n; ++i) {
      for (c = 0; c < 3; ++c) {
        const float *centre = padded + 3 * (i + taps) + c;
        double sum = kernel[0] * centre[0];
        for (k = 1; k <= taps; ++k) sum += kernel[k] * ((double)centre[3 * k] + centre[-3 * (long)k]);
        line[i * stride + c] = (float)sum;
      }
    }
  }
}

/* Gaussian blur of sigma sub-pixels over the width * height rgb frame. */
static SInt32 blurFrame(float *frame, size_t width, size_t height, double sigma) {
  size_t taps = (size_t)ceil(3.0 * sigma), k, longest = width > height ? width : height;
  double *kernel = (double *)malloc((taps + 1) * sizeof(double)), sum = 0.0;
  float *padded = (float *)malloc((longest + 2 * taps) * 3 * sizeof(float));
  if (kernel == NULL || padded == NULL) {
    free(kernel);
    free(padded);
    return EI_ERR_NO_MEMORY;
  }
  for (k = 0; k <= taps; ++k) {
    kernel[k] = exp(-(double)(k * k) / (2.0 * sigma * sigma));
    sum += k == 0 ? kernel[k] : 2.0 * kernel[k];
  }
  for (k = 0; k <= taps; ++k) kernel[k] /= sum; /* sums to 1: the blur keeps the energy */
  blurLines(frame, height, width * 3, width, 3, kernel, taps, padded); /* rows */
  blurLines(frame, width, 3, height, width * 3, kernel, taps, padded); /* columns */
  free(kernel);
  free(padded);
  return EI_ERR_NONE;
}

/* The blurred frame times gain, row by row to the host as 8-bit linear RGBA (a = 255). */
static SInt32 writeLines(EIShaderProcLayersRec *rec, const float *frame, float gain) {
  const L_Rect *rect = &rec->shadeSlabRect;
  RGBA *line = (RGBA *)malloc((size_t)rect->width * sizeof(RGBA));
  SInt32 y, x, error = EI_ERR_NONE;
  if (line == NULL) return EI_ERR_NO_MEMORY;
  for (y = 0; y < rect->height && error == EI_ERR_NONE; ++y) {
    const float *in = frame + (size_t)y * (size_t)rect->width * 3;
    for (x = 0; x < rect->width; ++x) {
      uchar v[3];
      int c;
      for (c = 0; c < 3; ++c) {
        float f = in[3 * x + c] * gain * 255.0f;
        v[c] = !(f > 0.0f) ? 0 : f >= 255.0f ? 255 : (uchar)(f + 0.5f); /* NaN -> 0 */
      }
      line[x].r = v[0], line[x].g = v[1], line[x].b = v[2], line[x].a = 255;
    }
    /* non-zero: the user cancelled; pass the host's code back */
    error = rec->HostLayersWriteSlabLineProc(rect->top + y, line, NULL);
  }
  free(line);
  return error;
}

EI_SHADER_EXPORT SInt32 EIShaderProcLayers(EIShaderProcLayersRec *theHostProcPtr) {
  GlowData *data = (GlowData *)theHostProcPtr->shaderData;
  const L_Rect *rect = &theHostProcPtr->shadeSlabRect; /* the whole frame, in sub-pixels */
  const char *psd = theHostProcPtr->shaderFullPSDName; /* API 1.1 */
  char folder[4096], prefix[4096 + 8], path[8192];
  const char *slash;
  float *frame = NULL;
  uchar *rowSeen = NULL;
  char **files = NULL; /* every matching temp file, removed at the end whatever happens */
  size_t fileCount = 0, i;
  SInt32 error = EI_ERR_NONE;
  int s = pixelScale(theHostProcPtr->shadePixelScale);
  DIR *dir;
  struct dirent *entry;
  if (theHostProcPtr->shaderLayerID != data->glowID) return kErrWrongLayer;
  setPStr(theHostProcPtr->shaderStatusString, 255, "glow: blurring");
  if (psd == NULL || psd[0] == '\0') return kErrNoPSDName;
  if (strlen(psd) >= sizeof folder) return kErrPathTooLong;
  if (s == 0 || rect->width <= 0 || rect->height <= 0 || rect->width % s != 0 ||
      rect->height % s != 0)
    return kErrGeometry;
  /* The PSD's folder and the temp files' name prefix. */
  slash = strrchr(psd, '/');
  if (slash == NULL) {
    strcpy(folder, ".");
    snprintf(prefix, sizeof prefix, "%s.glow%lu.", psd, (unsigned long)data->sourceID);
  } else {
    size_t n = slash == psd ? 1 : (size_t)(slash - psd);
    memcpy(folder, psd, n);
    folder[n] = '\0';
    snprintf(prefix, sizeof prefix, "%s.glow%lu.", slash + 1, (unsigned long)data->sourceID);
  }
  frame = (float *)calloc((size_t)rect->width * (size_t)rect->height * 3, sizeof(float));
  rowSeen = (uchar *)calloc((size_t)rect->height, 1);
  if (frame == NULL || rowSeen == NULL) error = EI_ERR_NO_MEMORY;
  dir = error == EI_ERR_NONE ? opendir(folder) : NULL;
  if (error == EI_ERR_NONE && dir == NULL) error = kErrListFolder;
  while (dir != NULL && (entry = readdir(dir)) != NULL) {
    long row = tempFileRow(entry->d_name, prefix);
    char **grown;
    SInt32 loaded;
    if (row < 0) continue;
    snprintf(path, sizeof path, "%s/%s", folder, entry->d_name);
    grown = (char **)realloc(files, (fileCount + 1) * sizeof(char *));
    if (grown == NULL || (grown[fileCount] = (char *)malloc(strlen(path) + 1)) == NULL) {
      if (grown != NULL) files = grown;
      error = EI_ERR_NO_MEMORY;
      break;
    }
    files = grown;
    strcpy(files[fileCount++], path);
    /* keep listing after an error, so every temp file is still removed */
    loaded = error == EI_ERR_NONE ? loadTempFile(path, row, frame, rowSeen, rect) : EI_ERR_NONE;
    if (loaded != EI_ERR_NONE) error = loaded;
  }
  if (dir != NULL) closedir(dir);
  for (i = 0; error == EI_ERR_NONE && i < (size_t)rect->height; ++i)
    if (!rowSeen[i]) error = kErrMissingRows;
  if (error == EI_ERR_NONE && data->radius > 0.0f)
    error = blurFrame(frame, (size_t)rect->width, (size_t)rect->height,
                      (double)data->radius * s);
  if (error == EI_ERR_NONE) error = writeLines(theHostProcPtr, frame, data->gain);
  for (i = 0; i < fileCount; ++i) {
    remove(files[i]);
    free(files[i]);
  }
  free(files);
  dropPending(data, 0); /* removed just now with the others */
  free(frame);
  free(rowSeen);
  return error;
}
