/* fill_test_shader: the probe plug-in of the render phase's tests (tests/unit/layer_fill_test.cpp).
 * It declares all three optional features (EIShaderInformation runs before the parameters are
 * known); what it does is chosen by the Initialize parameter "mode", and what it observed is
 * written as text lines to the file named by "out" (flushed at every SlabLayers end and closed
 * at Cleanup). Parameter "sleep_us=N" makes every FillLayers call sleep N microseconds first, so
 * a multi-threaded render really spreads the calls over its threads.
 *
 * Modes (default: ranges):
 *   ranges       four custom LDATA_ARGB_REAL layers with layerTransRange {0,0}, {2,0}, {1,1},
 *                {2,2}; every FillLayers call SETs each to GET_PREV + {0, 1, pass, 0} (a set in a
 *                pass outside the range is ignored by the host); at the last pass end of a slab
 *                they are read back over the slab's own rows ("sub" lines)
 *   pass2        one unwritten custom LDATA_ARGB_REAL layer with range {2,2} only, so the host
 *                calls FillLayers in pass 2 only; each call SETs it to {1, pass, 0, 0}
 *   prev         GET_LAYER / GET_PREV / SET_LAYER semantics on a custom layer, and on a
 *                standard SHADE_COLOR layer the shader created: GET_LAYER - GET_PREV must be
 *                a * rgb of GET_PROPERTY(SHADE_COLOR); the pass weights a summed per sub-pixel
 *                (in a third layer) must be 1; the property forms of TRANSPARENCY (shade from
 *                pass 2 on, else 0, a = weight), COVERAGE (hit) and GROUP_ID (a = hit,
 *                r = the record's groupID) ("checks" lines, "mismatch" for the first few)
 *   setshade     SET_PROPERTY(SHADE_COLOR, {1, 0.25, 0.5, 0.75}) in every pass; no layers
 *   nodiffuse    SET_PROPERTY(DIFFUSE, 0) in every pass; no layers
 *   setcoverage  SET_PROPERTY(COVERAGE) (refused) and returns the host's code
 *   slabs        one LDATA_CUSTOM 4-byte unwritten layer (default bytes 1, 2, 3, 4): at pass-1
 *                start it is read ("default" line: every element must be the default), then
 *                written with a pattern over shadeSlabRect; at the last end read back
 *                ("roundtrip" line)
 *   badread      like slabs' layer; at each pass-1 start a ReadProc one row below
 *                shadeSlabRect, whose code is logged ("rc read RC") and ignored
 *   fail_fill    FillLayers returns 5 at sub-pixel (3, 5) in pass 1
 *   fail_slab    SlabLayers returns 6 at the end of pass 1
 *   fail_proc    creates an LFLAG_LAYER | LFLAG_PROCESS layer; ProcLayers returns 7
 *   fail_cleanup Cleanup returns 8
 *   badcmd       HostLayerShade(9, ...): the first code is logged ("rc cmd RC") and ignored
 *   badid        HostLayerShade(GET_LAYER, 999, ...): likewise ("rc id RC")
 *   noprocdata   creates a process layer and GETs it in FillLayers: likewise ("rc proc RC")
 *   nullcolor    HostLayerShade(GET_PROPERTY, SHADE_COLOR, NULL): likewise ("rc null RC")
 *   scribble     no layers; after logging, writes garbage into the record's input fields
 *                (pass, coordinates, hit, depth, ids), which a shader must not do: a shader
 *                called after it on the same sub-pixel must still see the true values
 * Only fail_proc and noprocdata create a process layer, so ProcLayers is never called otherwise.
 *
 * Lines of "out" (all modes):
 *   slab START NOMER <shadeRect> <shadeSlabRect> <shadeImageRect> <shadeSlabImageRect> PIXELWIDTH
 *        SCALE RATIO OFFX OFFY PERSPECTIVE<TAB>PSDNAME<TAB>SETNAME<TAB>FILENAME
 *                                 (rects as left top width height; every SlabLayers call)
 *   fill SX SY PX PY PASS HIT T DEPTH POSX POSY POSZ VX VY VZ NX NY NZ GROUP MATERIAL FACET TIME
 *                                 every FillLayers call; T numbers the calling threads
 *                                 (pthread_self) in the order the shader first saw them; then
 *                                 depth, position, viewDirection, normal and the ids
 *   sub SX SY a r g b ...         ranges: the layers' values read back, in creation order
 *   checks N M                    prev: checks made and mismatches so far (every slab end)
 *   mismatch WHAT SX SY PASS ...  prev: the first ten mismatches in detail
 *   default N M / roundtrip N M   slabs: elements compared and mismatches (per slab)
 *   rc WHAT RC                    badread, badcmd, badid: the code the host returned
 *   proc LAYER                    fail_proc: ProcLayers was called for LAYER
 *   late_shade RC                 Cleanup: HostLayerShade called outside FillLayers
 *   cleanup
 * FillLayers runs concurrently: every write to the private data and to "out" holds its mutex. */
#define _POSIX_C_SOURCE 200809L

#include <ei/EILayers.h>

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

typedef enum {
  MODE_RANGES,
  MODE_PASS2,
  MODE_PREV,
  MODE_SETSHADE,
  MODE_NODIFFUSE,
  MODE_SETCOVERAGE,
  MODE_SLABS,
  MODE_BADREAD,
  MODE_FAIL_FILL,
  MODE_FAIL_SLAB,
  MODE_FAIL_PROC,
  MODE_FAIL_CLEANUP,
  MODE_BADCMD,
  MODE_BADID,
  MODE_NOPROCDATA,
  MODE_NULLCOLOR,
  MODE_SCRIBBLE
} Mode;

#define kMaxLayers 4
#define kMaxThreads 256
#define kMaxMismatchLines 10

typedef struct {
  Mode mode;
  FILE *out;
  long sleepMicros;
  pthread_mutex_t lock;
  UInt32 ids[kMaxLayers]; /* the layers created, in creation order */
  UInt32 idCount;
  /* prev: the custom layer, the standard shade colour layer and the weight sum */
  UInt32 customId, shadeId, weightId;
  pthread_t threads[kMaxThreads];
  unsigned threadCount;
  unsigned long checks, mismatches;
  int codeLogged; /* badcmd, badid: the first code only */
  /* Kept past FillLayers on purpose: Cleanup calls it to see the host refuse (BAD_STATE). */
  EILayerShadeProc shade;
} ShaderData;

static int parseMode(const char *text, Mode *mode) {
  static const struct {
    const char *name;
    Mode mode;
  } modes[] = {{"ranges", MODE_RANGES},
               {"pass2", MODE_PASS2},
               {"prev", MODE_PREV},
               {"setshade", MODE_SETSHADE},
               {"nodiffuse", MODE_NODIFFUSE},
               {"setcoverage", MODE_SETCOVERAGE},
               {"slabs", MODE_SLABS},
               {"badread", MODE_BADREAD},
               {"fail_fill", MODE_FAIL_FILL},
               {"fail_slab", MODE_FAIL_SLAB},
               {"fail_proc", MODE_FAIL_PROC},
               {"fail_cleanup", MODE_FAIL_CLEANUP},
               {"badcmd", MODE_BADCMD},
               {"badid", MODE_BADID},
               {"noprocdata", MODE_NOPROCDATA},
               {"nullcolor", MODE_NULLCOLOR},
               {"scribble", MODE_SCRIBBLE}};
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
  info->shaderFeaturesFlag = shaderFillLayersFlag | shaderSlabLayersFlag | shaderProcLayersFlag;
  info->shaderName[0] = 9;
  memcpy(info->shaderName + 1, "fill test", 9);
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  const char *out = NULL;
  ShaderData *data = (ShaderData *)calloc(1, sizeof(ShaderData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  data->mode = MODE_RANGES;
  for (i = 0; i < rec->paramCount; ++i) {
    const char *key = rec->params[i].key, *value = rec->params[i].value;
    if (strcmp(key, "out") == 0) {
      out = value;
    } else if (strcmp(key, "sleep_us") == 0) {
      data->sleepMicros = strtol(value, NULL, 10);
    } else if (strcmp(key, "mode") != 0 || !parseMode(value, &data->mode)) {
      free(data);
      return 1; /* an unknown key or mode is the test's mistake: fail loudly */
    }
  }
  if (out != NULL) {
    data->out = fopen(out, "w");
    if (data->out == NULL) {
      free(data);
      return 2;
    }
  }
  if (pthread_mutex_init(&data->lock, NULL) != 0) {
    if (data->out != NULL) fclose(data->out);
    free(data);
    return 3;
  }
  rec->shaderData = data;
  return EI_ERR_NONE;
}

static void setName(EI_LayerInfoRec *info, const char *name) {
  size_t n = strlen(name);
  info->layerName[0] = (uchar)n;
  memcpy(info->layerName + 1, name, n);
}

/* Creates one layer; its id is appended to data->ids. */
static SInt32 createLayer(ShaderData *data, EIShaderInitLayersRec *rec, EI_LayerInfoRec *info,
                          UInt32 *id) {
  SInt32 rc = rec->HostLayerCreateProc(info);
  if (rc != EI_ERR_NONE) return rc;
  if (data->idCount < kMaxLayers) data->ids[data->idCount++] = info->layerID;
  if (id != NULL) *id = info->layerID;
  return EI_ERR_NONE;
}

static void realLayer(EI_LayerInfoRec *info, const char *name, UInt32 flags, SInt32 content,
                      SInt32 first, SInt32 last) {
  memset(info, 0, sizeof *info);
  info->layerFlag = flags;
  info->layerDataType = LDATA_ARGB_REAL;
  info->layerContentID = content;
  info->layerTransRange[0] = first;
  info->layerTransRange[1] = last;
  setName(info, name);
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *rec) {
  ShaderData *data = (ShaderData *)rec->shaderData;
  EI_LayerInfoRec info;
  SInt32 rc = EI_ERR_NONE;
  switch (data->mode) {
    case MODE_RANGES: {
      static const SInt32 ranges[4][2] = {{0, 0}, {2, 0}, {1, 1}, {2, 2}};
      static const char *const names[4] = {"Range 0-0", "Range 2-0", "Range 1-1", "Range 2-2"};
      int k;
      for (k = 0; k < 4 && rc == EI_ERR_NONE; ++k) {
        realLayer(&info, names[k], LFLAG_LAYER, LCONTENT_CUSTOM, ranges[k][0], ranges[k][1]);
        rc = createLayer(data, rec, &info, NULL);
      }
      return rc;
    }
    case MODE_PASS2:
      realLayer(&info, "Pass two", 0, LCONTENT_CUSTOM, 2, 2);
      return createLayer(data, rec, &info, NULL);
    case MODE_PREV: {
      const float def[4] = {0.25f, 0.5f, 0.75f, 1.0f};
      realLayer(&info, "Probe custom", 0, LCONTENT_CUSTOM, 0, 0);
      memcpy(info.layerDefault, def, sizeof def);
      rc = createLayer(data, rec, &info, &data->customId);
      if (rc != EI_ERR_NONE) return rc;
      realLayer(&info, "Probe shade", 0, LCONTENT_SHADE_COLOR, 0, 0);
      rc = createLayer(data, rec, &info, &data->shadeId);
      if (rc != EI_ERR_NONE) return rc;
      realLayer(&info, "Probe weights", 0, LCONTENT_CUSTOM, 0, 0);
      return createLayer(data, rec, &info, &data->weightId);
    }
    case MODE_SLABS:
    case MODE_BADREAD:
      memset(&info, 0, sizeof info);
      info.layerDataType = LDATA_CUSTOM;
      info.layerDataSize = 4;
      info.layerContentID = LCONTENT_CUSTOM;
      info.layerDefault[0] = 1;
      info.layerDefault[1] = 2;
      info.layerDefault[2] = 3;
      info.layerDefault[3] = 4;
      setName(&info, "Probe bytes");
      return createLayer(data, rec, &info, NULL);
    case MODE_FAIL_PROC:
    case MODE_NOPROCDATA:
      memset(&info, 0, sizeof info);
      info.layerFlag = LFLAG_LAYER | LFLAG_PROCESS;
      info.layerDataType = LDATA_ARGBS8;
      info.layerContentID = LCONTENT_CUSTOM;
      setName(&info, "Probe process");
      return createLayer(data, rec, &info, NULL);
    default:
      return EI_ERR_NONE; /* no layers: FillLayers runs in every pass */
  }
}

/* The calling thread's number (under the lock). */
static unsigned threadIndex(ShaderData *data) {
  const pthread_t self = pthread_self();
  unsigned i;
  for (i = 0; i < data->threadCount; ++i)
    if (pthread_equal(data->threads[i], self)) return i;
  if (data->threadCount == kMaxThreads) return kMaxThreads; /* "many": still a distinct thread */
  data->threads[data->threadCount] = self;
  return data->threadCount++;
}

static int near(float a, float b) { return fabsf(a - b) <= 1e-5f; }
static int same(const ARGB_Real *x, const ARGB_Real *y) { return memcmp(x, y, sizeof *x) == 0; }

/* Counts one check (under the lock) and logs the first mismatches. */
static void check(ShaderData *data, int ok, const char *what, const EIShaderShadeRec *rec,
                  const ARGB_Real *got, const ARGB_Real *want) {
  ++data->checks;
  if (ok) return;
  if (data->mismatches++ < kMaxMismatchLines && data->out != NULL)
    fprintf(data->out, "mismatch %s %d %d %u got %.9g %.9g %.9g %.9g want %.9g %.9g %.9g %.9g\n",
            what, (int)rec->subPixelX, (int)rec->subPixelY, (unsigned)rec->passNumber,
            (double)got->a, (double)got->r, (double)got->g, (double)got->b, (double)want->a,
            (double)want->r, (double)want->g, (double)want->b);
}

static ARGB_Real add(ARGB_Real x, float a, float r, float g, float b) {
  x.a += a;
  x.r += r;
  x.g += g;
  x.b += b;
  return x;
}

/* prev: the HostLayerShade semantics of one call. The results are gathered first and checked
 * under the lock, so the concurrent calls only contend for the counters. */
static SInt32 probePrev(ShaderData *data, EIShaderShadeRec *rec) {
  EILayerShadeProc shade = rec->HostLayerShade;
  const float pass = (float)rec->passNumber;
  ARGB_Real g1, p1, v1, v2, g2, p2, sg, sp, prop, wPrev, wSet, zero, tr, cov, gid;
  SInt32 rc = 0;
  memset(&zero, 0, sizeof zero);
  /* Custom layer: before a SET, GET_PREV is GET_LAYER; after two SETs, GET_LAYER is the last
   * value and GET_PREV still the content before the pass. */
  rc |= shade(LSHADE_CMD_GET_LAYER, data->customId, &g1);
  rc |= shade(LSHADE_CMD_GET_PREV, data->customId, &p1);
  v1 = add(p1, 100.0f, 0, 0, 0); /* overwritten below: only the last SET counts */
  rc |= shade(LSHADE_CMD_SET_LAYER, data->customId, &v1);
  v2 = add(p1, 1.0f, pass, (float)rec->subPixelX, (float)rec->subPixelY);
  rc |= shade(LSHADE_CMD_SET_LAYER, data->customId, &v2);
  rc |= shade(LSHADE_CMD_GET_LAYER, data->customId, &g2);
  rc |= shade(LSHADE_CMD_GET_PREV, data->customId, &p2);
  /* Standard shade colour layer: this pass's share is a * rgb of the property. */
  rc |= shade(LSHADE_CMD_GET_LAYER, data->shadeId, &sg);
  rc |= shade(LSHADE_CMD_GET_PREV, data->shadeId, &sp);
  rc |= shade(LSHADE_CMD_GET_PROPERTY, LCONTENT_SHADE_COLOR, &prop);
  /* The weights, summed in r of a custom layer, are checked at the slab's last end. */
  rc |= shade(LSHADE_CMD_GET_PREV, data->weightId, &wPrev);
  wSet = add(wPrev, 0, prop.a, 0, 0);
  rc |= shade(LSHADE_CMD_SET_LAYER, data->weightId, &wSet);
  rc |= shade(LSHADE_CMD_GET_PROPERTY, LCONTENT_TRANSPARENCY, &tr);
  rc |= shade(LSHADE_CMD_GET_PROPERTY, LCONTENT_COVERAGE, &cov);
  rc |= shade(LSHADE_CMD_GET_PROPERTY, LCONTENT_GROUP_ID, &gid);
  if (rc != 0) return 9;
  {
    const float hit = rec->hit ? 1.0f : 0.0f;
    ARGB_Real wantTr = prop, wantCov, wantGid;
    if (rec->passNumber < 2) wantTr.r = wantTr.g = wantTr.b = 0;
    wantCov.a = wantCov.r = wantCov.g = wantCov.b = hit;
    wantGid.a = hit;
    wantGid.r = rec->hit ? (float)rec->groupID : 0.0f;
    wantGid.g = wantGid.b = 0;
    ARGB_Real diff, want;
    diff.a = 0;
    diff.r = sg.r - sp.r;
    diff.g = sg.g - sp.g;
    diff.b = sg.b - sp.b;
    want.a = 0;
    want.r = prop.a * prop.r;
    want.g = prop.a * prop.g;
    want.b = prop.a * prop.b;
    pthread_mutex_lock(&data->lock);
    check(data, same(&g1, &p1), "prev_before_set", rec, &p1, &g1);
    check(data, same(&g2, &v2), "layer_after_set", rec, &g2, &v2);
    check(data, same(&p2, &p1), "prev_after_set", rec, &p2, &p1);
    check(data, near(diff.r, want.r) && near(diff.g, want.g) && near(diff.b, want.b),
          "shade_share", rec, &diff, &want);
    check(data, prop.a > 0 && prop.a <= 1, "weight_range", rec, &prop, &zero);
    check(data, same(&tr, &wantTr), "transparency", rec, &tr, &wantTr);
    check(data, same(&cov, &wantCov), "coverage", rec, &cov, &wantCov);
    check(data, same(&gid, &wantGid), "group_id", rec, &gid, &wantGid);
    pthread_mutex_unlock(&data->lock);
  }
  return EI_ERR_NONE;
}

static void logCode(ShaderData *data, const char *what, SInt32 rc) {
  pthread_mutex_lock(&data->lock);
  if (!data->codeLogged && data->out != NULL) fprintf(data->out, "rc %s %d\n", what, (int)rc);
  data->codeLogged = 1;
  pthread_mutex_unlock(&data->lock);
}

EI_SHADER_EXPORT SInt32 EIShaderFillLayers(EIShaderShadeRec *rec) {
  ShaderData *data = (ShaderData *)rec->shaderData;
  EILayerShadeProc shade = rec->HostLayerShade;
  ARGB_Real c;
  UInt32 k;
  if (data->sleepMicros > 0) {
    struct timespec t;
    t.tv_sec = data->sleepMicros / 1000000;
    t.tv_nsec = (data->sleepMicros % 1000000) * 1000;
    nanosleep(&t, NULL);
  }
  pthread_mutex_lock(&data->lock);
  data->shade = shade;
  if (data->out != NULL)
    fprintf(data->out,
            "fill %d %d %d %d %u %d %u %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %.9g %u %u %u "
            "%.9g\n",
            (int)rec->subPixelX, (int)rec->subPixelY, (int)rec->pixelX, (int)rec->pixelY,
            (unsigned)rec->passNumber, (int)rec->hit, threadIndex(data), (double)rec->depth,
            (double)rec->position.x, (double)rec->position.y, (double)rec->position.z,
            (double)rec->viewDirection.x, (double)rec->viewDirection.y,
            (double)rec->viewDirection.z, (double)rec->normal.x, (double)rec->normal.y,
            (double)rec->normal.z, (unsigned)rec->groupID, (unsigned)rec->materialID,
            (unsigned)rec->facetID, (double)rec->time);
  pthread_mutex_unlock(&data->lock);

  switch (data->mode) {
    case MODE_RANGES:
      for (k = 0; k < data->idCount; ++k) {
        SInt32 rc = shade(LSHADE_CMD_GET_PREV, data->ids[k], &c);
        if (rc != EI_ERR_NONE) return rc;
        c = add(c, 0, 1.0f, (float)rec->passNumber, 0);
        rc = shade(LSHADE_CMD_SET_LAYER, data->ids[k], &c);
        if (rc != EI_ERR_NONE) return rc;
      }
      return EI_ERR_NONE;
    case MODE_PASS2:
      c.a = 1;
      c.r = (float)rec->passNumber;
      c.g = c.b = 0;
      return shade(LSHADE_CMD_SET_LAYER, data->ids[0], &c);
    case MODE_PREV:
      return probePrev(data, rec);
    case MODE_SETSHADE:
      c.a = 1;
      c.r = 0.25f;
      c.g = 0.5f;
      c.b = 0.75f;
      return shade(LSHADE_CMD_SET_PROPERTY, LCONTENT_SHADE_COLOR, &c);
    case MODE_NODIFFUSE:
      memset(&c, 0, sizeof c);
      c.a = 1;
      return shade(LSHADE_CMD_SET_PROPERTY, LCONTENT_DIFFUSE, &c);
    case MODE_SETCOVERAGE:
      c.a = c.r = c.g = c.b = 1;
      return shade(LSHADE_CMD_SET_PROPERTY, LCONTENT_COVERAGE, &c);
    case MODE_FAIL_FILL:
      return rec->subPixelX == 3 && rec->subPixelY == 5 && rec->passNumber == 1 ? 5 : 0;
    case MODE_BADCMD:
      memset(&c, 0, sizeof c);
      logCode(data, "cmd", shade(9, 0, &c));
      return EI_ERR_NONE; /* ignored: the host fails the frame anyway */
    case MODE_BADID:
      logCode(data, "id", shade(LSHADE_CMD_GET_LAYER, 999, &c));
      return EI_ERR_NONE;
    case MODE_NOPROCDATA:
      logCode(data, "proc", shade(LSHADE_CMD_GET_LAYER, data->ids[0], &c));
      return EI_ERR_NONE;
    case MODE_NULLCOLOR:
      logCode(data, "null", shade(LSHADE_CMD_GET_PROPERTY, LCONTENT_SHADE_COLOR, NULL));
      return EI_ERR_NONE;
    case MODE_SCRIBBLE:
      rec->passNumber = 77;
      rec->subPixelX = rec->subPixelY = -5;
      rec->pixelX = rec->pixelY = -6;
      rec->hit = 7;
      rec->depth = -1;
      rec->groupID = rec->materialID = rec->facetID = 999;
      return EI_ERR_NONE;
    default:
      return EI_ERR_NONE;
  }
}

/* Reads `count` layers of `elementBytes` each over `rect` into a new buffer (NULL on failure,
 * with *rc set). */
static uchar *readRect(EIShaderSlabLayersRec *rec, L_Rect rect, UInt32 count, UInt32 *ids,
                       size_t elementBytes, SInt32 *rc) {
  uchar *buf = (uchar *)malloc((size_t)rect.width * (size_t)rect.height * count * elementBytes);
  if (buf == NULL) {
    *rc = EI_ERR_NO_MEMORY;
    return NULL;
  }
  *rc = rec->HostLayersReadProc(&rect, count, ids, buf);
  if (*rc != EI_ERR_NONE) {
    free(buf);
    return NULL;
  }
  return buf;
}

/* The slab's own sub-pixel rows. */
static L_Rect ownRows(const EIShaderSlabLayersRec *rec) {
  L_Rect r;
  const SInt32 s = (SInt32)rec->shadePixelScale;
  r.left = rec->shadeSlabRect.left;
  r.width = rec->shadeSlabRect.width;
  r.top = rec->shadeSlabImageRect.top * s;
  r.height = rec->shadeSlabImageRect.height * s;
  return r;
}

static void patternAt(SInt32 x, SInt32 y, uchar out[4]) {
  out[0] = (uchar)(x & 0xFF);
  out[1] = (uchar)(y & 0xFF);
  out[2] = (uchar)((x * 7 + y * 13) & 0xFF);
  out[3] = 0xA5;
}

/* ranges: "sub" lines of the layers over the own rows. */
static SInt32 dumpRanges(ShaderData *data, EIShaderSlabLayersRec *rec) {
  const L_Rect r = ownRows(rec);
  SInt32 rc, x, y;
  UInt32 k;
  float *v = (float *)readRect(rec, r, data->idCount, data->ids, 16, &rc);
  if (v == NULL) return rc;
  for (y = 0; y < r.height; ++y) {
    for (x = 0; x < r.width; ++x) {
      const float *e = v + ((size_t)y * (size_t)r.width + (size_t)x) * data->idCount * 4;
      fprintf(data->out, "sub %d %d", (int)(r.left + x), (int)(r.top + y));
      for (k = 0; k < data->idCount * 4; ++k) fprintf(data->out, " %.9g", (double)e[k]);
      fprintf(data->out, "\n");
    }
  }
  free(v);
  return EI_ERR_NONE;
}

/* prev: every own sub-pixel's weights sum to 1. */
static SInt32 checkWeights(ShaderData *data, EIShaderSlabLayersRec *rec) {
  const L_Rect r = ownRows(rec);
  SInt32 rc, i;
  ARGB_Real *w = (ARGB_Real *)readRect(rec, r, 1, &data->weightId, 16, &rc);
  if (w == NULL) return rc;
  for (i = 0; i < r.width * r.height; ++i) {
    EIShaderShadeRec where;
    ARGB_Real one;
    memset(&where, 0, sizeof where);
    where.subPixelX = r.left + i % r.width;
    where.subPixelY = r.top + i / r.width;
    memset(&one, 0, sizeof one);
    one.r = 1;
    check(data, near(w[i].r, 1.0f), "weight_sum", &where, &w[i], &one);
  }
  free(w);
  fprintf(data->out, "checks %lu %lu\n", data->checks, data->mismatches);
  return EI_ERR_NONE;
}

/* slabs: compares the layer over shadeSlabRect with the default or the pattern. */
static SInt32 compareBytes(ShaderData *data, EIShaderSlabLayersRec *rec, int pattern,
                           const char *what) {
  const L_Rect r = rec->shadeSlabRect;
  SInt32 rc, x, y;
  unsigned long n = 0, bad = 0;
  uchar *b = readRect(rec, r, 1, data->ids, 4, &rc);
  if (b == NULL) return rc;
  for (y = 0; y < r.height; ++y) {
    for (x = 0; x < r.width; ++x) {
      const uchar *e = b + ((size_t)y * (size_t)r.width + (size_t)x) * 4;
      uchar want[4] = {1, 2, 3, 4};
      if (pattern) patternAt(r.left + x, r.top + y, want);
      ++n;
      bad += memcmp(e, want, 4) != 0;
    }
  }
  free(b);
  fprintf(data->out, "%s %lu %lu\n", what, n, bad);
  return EI_ERR_NONE;
}

static SInt32 writePattern(ShaderData *data, EIShaderSlabLayersRec *rec) {
  L_Rect r = rec->shadeSlabRect;
  SInt32 rc, x, y;
  uchar *b = (uchar *)malloc((size_t)r.width * (size_t)r.height * 4);
  if (b == NULL) return EI_ERR_NO_MEMORY;
  for (y = 0; y < r.height; ++y)
    for (x = 0; x < r.width; ++x)
      patternAt(r.left + x, r.top + y, b + ((size_t)y * (size_t)r.width + (size_t)x) * 4);
  rc = rec->HostLayersWriteProc(&r, 1, data->ids, b);
  free(b);
  return rc;
}

static void logRect(FILE *out, L_Rect r) {
  fprintf(out, " %d %d %d %d", (int)r.left, (int)r.top, (int)r.width, (int)r.height);
}

EI_SHADER_EXPORT SInt32 EIShaderSlabLayers(EIShaderSlabLayersRec *rec) {
  ShaderData *data = (ShaderData *)rec->shaderData;
  const int start = rec->shaderPassStartFlag != 0;
  const UInt32 pass = rec->shaderPassNomer & EI_PASS_NUMBER_MASK;
  const int last = (rec->shaderPassNomer & EI_PASS_LAST) != 0;
  SInt32 rc = EI_ERR_NONE;
  if (data->out == NULL) return 4;
  /* Serial per instance, and no FillLayers call runs now: the lock is only for symmetry. */
  pthread_mutex_lock(&data->lock);
  fprintf(data->out, "slab %d %u", start, (unsigned)rec->shaderPassNomer);
  logRect(data->out, rec->shadeRect);
  logRect(data->out, rec->shadeSlabRect);
  logRect(data->out, rec->shadeImageRect);
  logRect(data->out, rec->shadeSlabImageRect);
  fprintf(data->out, " %g %g %g %g %g %u\t%s\t%s\t%s\n", (double)rec->shadePixelWidth,
          (double)rec->shadePixelScale, (double)rec->shadePixelRatio, (double)rec->shadeOffsetX,
          (double)rec->shadeOffsetY, (unsigned)rec->shadePerspectiveFlag,
          rec->shaderFullPSDName ? rec->shaderFullPSDName : "(null)",
          rec->shaderSetName ? rec->shaderSetName : "(null)",
          rec->shaderFileName ? rec->shaderFileName : "(null)");
  switch (data->mode) {
    case MODE_RANGES:
      if (!start && last) rc = dumpRanges(data, rec);
      break;
    case MODE_PREV:
      if (!start && last) rc = checkWeights(data, rec);
      break;
    case MODE_SLABS:
      if (start && pass == 1) {
        rc = compareBytes(data, rec, 0, "default");
        if (rc == EI_ERR_NONE) rc = writePattern(data, rec);
      } else if (!start && last) {
        rc = compareBytes(data, rec, 1, "roundtrip");
      }
      break;
    case MODE_BADREAD:
      if (start && pass == 1) {
        L_Rect below = rec->shadeSlabRect;
        uchar b[4096];
        below.top += below.height;
        below.height = 1;
        if (below.width > 1024) below.width = 1024; /* b holds 1024 4-byte elements */
        fprintf(data->out, "rc read %d\n",
                (int)rec->HostLayersReadProc(&below, 1, data->ids, b));
      }
      break;
    case MODE_FAIL_SLAB:
      if (!start && pass == 1) rc = 6;
      break;
    default:
      break;
  }
  if (!start) fflush(data->out);
  pthread_mutex_unlock(&data->lock);
  return rc;
}

EI_SHADER_EXPORT SInt32 EIShaderProcLayers(EIShaderProcLayersRec *rec) {
  ShaderData *data = (ShaderData *)rec->shaderData;
  if (data->out != NULL) fprintf(data->out, "proc %u\n", (unsigned)rec->shaderLayerID);
  return data->mode == MODE_FAIL_PROC ? 7 : EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  ShaderData *data = (ShaderData *)shaderData;
  const int fail = data != NULL && data->mode == MODE_FAIL_CLEANUP;
  if (data == NULL) return EI_ERR_NONE;
  if (data->out != NULL) {
    if (data->shade != NULL) {
      ARGB_Real c;
      memset(&c, 0, sizeof c);
      fprintf(data->out, "late_shade %d\n", (int)data->shade(LSHADE_CMD_GET_PROPERTY,
                                                             LCONTENT_SHADE_COLOR, &c));
    }
    fprintf(data->out, "cleanup\n");
    fclose(data->out);
  }
  pthread_mutex_destroy(&data->lock);
  free(data);
  return fail ? 8 : EI_ERR_NONE;
}
