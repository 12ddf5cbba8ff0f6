/* proc_test_shader: the Proc phase's test plug-in (tests/unit/proc_layer_render_test.cpp).
 * Features: shaderProcLayersFlag only. InitLayers creates one LFLAG_LAYER | LFLAG_PROCESS
 * layer. ProcLayers writes the slab's lines with the gradient r = x mod 256, g = y mod 256,
 * b = 7 (x, y: global sub-pixel coordinates; the colour's own a is 99, which the host must
 * ignore), behaving by the Initialize parameter "mode":
 *   (none)        honours cancellation: stops at the first non-zero return and returns it
 *   gradient      the same, after setting the status string to "glühen" (UTF-8)
 *   alpha         the same, passing theAlpha with a = 128 (and r, g, b = 255, to be ignored)
 *   half          writes only the lines in the slab's top half
 *   twice         writes every line twice, the second time with b = 9
 *   badline       writes line H·S, then line -1, then line 0, ignoring the codes; returns 0
 *   nullcolor     writes line 0 with theColor NULL, ignoring the code; returns 0
 *   fail          returns 42 without writing
 *   ignorecancel  writes every line, ignoring the codes; returns 0
 * Events go to the file named by the parameter "log", one a line: "create RC ID",
 * "record <shadeRect> <shadeSlabRect> <shadeImageRect> <shadeSlabImageRect> PIXELWIDTH SCALE
 * RATIO OFFX OFFY PERSPECTIVE LAYER TRANSPARENCY STATUSLEN CALLBACK_SET", "end ACCEPTED RC"
 * (lines the host accepted, the code returned), "late RC" (the write callback called again
 * from Cleanup, outside any ProcLayers call), "cleanup". */
#include <ei/EILayers.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef enum {
  MODE_DEFAULT,
  MODE_GRADIENT,
  MODE_ALPHA,
  MODE_HALF,
  MODE_TWICE,
  MODE_BADLINE,
  MODE_NULLCOLOR,
  MODE_FAIL,
  MODE_IGNORECANCEL
} Mode;

typedef struct {
  char log[1024];
  Mode mode;
  UInt32 layerID;
  /* Kept past ProcLayers on purpose: Cleanup calls it to see the host refuse (BAD_STATE). */
  EILayersWriteSlabLineProc write;
} ShaderData;

static void logLine(const ShaderData *data, const char *line) {
  FILE *f;
  if (data == NULL || data->log[0] == '\0') return;
  f = fopen(data->log, "a");
  if (f == NULL) return;
  fprintf(f, "%s\n", line);
  fclose(f);
}

static int parseMode(const char *text, Mode *mode) {
  static const struct {
    const char *name;
    Mode mode;
  } modes[] = {{"gradient", MODE_GRADIENT}, {"alpha", MODE_ALPHA},
               {"half", MODE_HALF},         {"twice", MODE_TWICE},
               {"badline", MODE_BADLINE},   {"nullcolor", MODE_NULLCOLOR},
               {"fail", MODE_FAIL},         {"ignorecancel", MODE_IGNORECANCEL}};
  size_t i;
  for (i = 0; i < sizeof modes / sizeof modes[0]; ++i) {
    if (strcmp(text, modes[i].name) == 0) {
      *mode = modes[i].mode;
      return 1;
    }
  }
  return 0;
}

EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = EI_LAYERS_API_VERSION;
  info->shaderFeaturesFlag = shaderProcLayersFlag;
  info->shaderName[0] = 9;
  memcpy(info->shaderName + 1, "proc test", 9);
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  ShaderData *data = (ShaderData *)calloc(1, sizeof(ShaderData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  data->mode = MODE_DEFAULT;
  for (i = 0; i < rec->paramCount; ++i) {
    if (strcmp(rec->params[i].key, "log") == 0) {
      snprintf(data->log, sizeof data->log, "%s", rec->params[i].value);
    } else if (strcmp(rec->params[i].key, "mode") == 0) {
      if (!parseMode(rec->params[i].value, &data->mode)) {
        free(data);
        return 1; /* an unknown mode is the test's mistake: fail loudly */
      }
    }
  }
  rec->shaderData = data;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *rec) {
  ShaderData *data = (ShaderData *)rec->shaderData;
  EI_LayerInfoRec info;
  char line[64];
  SInt32 rc;
  memset(&info, 0, sizeof info);
  info.layerFlag = LFLAG_LAYER | LFLAG_PROCESS;
  info.layerDataType = LDATA_ARGBS8;
  info.layerContentID = LCONTENT_CUSTOM;
  info.layerName[0] = 4;
  memcpy(info.layerName + 1, "glow", 4);
  rc = rec->HostLayerCreateProc(&info);
  data->layerID = info.layerID;
  snprintf(line, sizeof line, "create %d %u", (int)rc, (unsigned)info.layerID);
  logLine(data, line);
  return rc;
}

static void fillLine(RGBA *color, SInt32 left, SInt32 width, SInt32 y, uchar b) {
  SInt32 i;
  for (i = 0; i < width; ++i) {
    color[i].r = (uchar)((left + i) % 256);
    color[i].g = (uchar)(y % 256);
    color[i].b = b;
    color[i].a = 99;
  }
}

static SInt32 finish(const ShaderData *data, RGBA *color, RGBA *alpha, unsigned accepted,
                     SInt32 rc) {
  char line[64];
  snprintf(line, sizeof line, "end %u %d", accepted, (int)rc);
  logLine(data, line);
  free(color);
  free(alpha);
  return rc;
}

EI_SHADER_EXPORT SInt32 EIShaderProcLayers(EIShaderProcLayersRec *rec) {
  ShaderData *data = (ShaderData *)rec->shaderData;
  const L_Rect slab = rec->shadeSlabRect;
  RGBA *color, *alpha;
  char line[512];
  unsigned accepted = 0;
  SInt32 y, i, rc, last;
  EILayersWriteSlabLineProc write = rec->HostLayersWriteSlabLineProc;
  data->write = write;
  snprintf(line, sizeof line,
           "record %d %d %d %d %d %d %d %d %d %d %d %d %d %d %d %d %g %g %g %g %g %u %u %d %u %d",
           (int)rec->shadeRect.left, (int)rec->shadeRect.top, (int)rec->shadeRect.width,
           (int)rec->shadeRect.height, (int)slab.left, (int)slab.top, (int)slab.width,
           (int)slab.height, (int)rec->shadeImageRect.left, (int)rec->shadeImageRect.top,
           (int)rec->shadeImageRect.width, (int)rec->shadeImageRect.height,
           (int)rec->shadeSlabImageRect.left, (int)rec->shadeSlabImageRect.top,
           (int)rec->shadeSlabImageRect.width, (int)rec->shadeSlabImageRect.height,
           (double)rec->shadePixelWidth, (double)rec->shadePixelScale,
           (double)rec->shadePixelRatio, (double)rec->shadeOffsetX, (double)rec->shadeOffsetY,
           (unsigned)rec->shadePerspectiveFlag, (unsigned)rec->shaderLayerID,
           (int)rec->shaderTransparency, (unsigned)rec->shaderStatusString[0],
           write != NULL ? 1 : 0);
  logLine(data, line);
  if (data->mode == MODE_FAIL) return finish(data, NULL, NULL, 0, 42);

  color = (RGBA *)malloc((size_t)slab.width * sizeof(RGBA));
  alpha = (RGBA *)malloc((size_t)slab.width * sizeof(RGBA));
  if (color == NULL || alpha == NULL) return finish(data, color, alpha, 0, EI_ERR_NO_MEMORY);
  for (i = 0; i < slab.width; ++i) {
    alpha[i].r = alpha[i].g = alpha[i].b = 255;
    alpha[i].a = 128;
  }

  if (data->mode == MODE_GRADIENT) {
    const char *status = "gl\xC3\xBChen"; /* "glühen" */
    rec->shaderStatusString[0] = (uchar)strlen(status);
    memcpy(rec->shaderStatusString + 1, status, strlen(status));
  }
  if (data->mode == MODE_BADLINE) {
    fillLine(color, slab.left, slab.width, 0, 7);
    accepted += (write(slab.top + slab.height, color, NULL) == EI_ERR_NONE);
    accepted += (write(slab.top - 1, color, NULL) == EI_ERR_NONE);
    accepted += (write(slab.top, color, NULL) == EI_ERR_NONE);
    return finish(data, color, alpha, accepted, EI_ERR_NONE);
  }
  if (data->mode == MODE_NULLCOLOR) {
    accepted += (write(slab.top, NULL, NULL) == EI_ERR_NONE);
    return finish(data, color, alpha, accepted, EI_ERR_NONE);
  }

  last = data->mode == MODE_HALF ? slab.top + slab.height / 2 : slab.top + slab.height;
  for (y = slab.top; y < last; ++y) {
    fillLine(color, slab.left, slab.width, y, 7);
    rc = write(y, color, data->mode == MODE_ALPHA ? alpha : NULL);
    if (rc == EI_ERR_NONE && data->mode == MODE_TWICE) {
      fillLine(color, slab.left, slab.width, y, 9);
      rc = write(y, color, NULL);
    }
    if (rc == EI_ERR_NONE) {
      ++accepted;
    } else if (data->mode != MODE_IGNORECANCEL) {
      return finish(data, color, alpha, accepted, rc); /* spec §6.2: stop and return */
    }
  }
  return finish(data, color, alpha, accepted, EI_ERR_NONE);
}

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  ShaderData *data = (ShaderData *)shaderData;
  char line[64];
  if (data != NULL && data->write != NULL) {
    RGBA one[1];
    memset(one, 0, sizeof one);
    snprintf(line, sizeof line, "late %d", (int)data->write(0, one, NULL));
    logLine(data, line);
  }
  logLine(data, "cleanup");
  free(data);
  return EI_ERR_NONE;
}
