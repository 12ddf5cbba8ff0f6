/* standard: the host's standard layers, asked for by a shader (docs/bundled-shaders.md).
 *
 * What it shows: a shader whose only work is EIShaderInitLayers. For a standard content
 * (LCONTENT_DIFFUSE .. LCONTENT_MOTION_BLUR) with a standard data type, creating the layer is
 * all it takes: the host computes and fills the content itself (document §3.2), so no
 * FillLayers, SlabLayers or ProcLayers and no feature bit. It also shows groups: a layer with
 * no pixel data that others name as layerParentID becomes a PSD group folder.
 *
 * It creates exactly the records of the host's built-in `--layers` list (same names, modes,
 * pass ranges, flags, defaults, creator 'STND'), so `--shader standard` and `--layers` give the
 * same PSD.
 *
 * Parameters (all optional):
 *   contents=diffuse+lights+...  which contents, in this order ('+'-separated; `all` = all 16,
 *                                the default)
 *   type=real|argb8|rgb8         the colour and data layers' data type (default real; the pixel
 *                                mask stays 8 custom bytes)
 *   mode=XXXX                    a four-char PSD blend key for every layer (groups stay 'pass')
 *   groups=none|kind             kind: a "Shading" group and a "Data" group (default none)
 *   group=NAME                   every layer inside one group of that name
 *   shade=hidden|visible         the Shade Color layer's visibility (default hidden: in a linear
 *                                document the passes below rebuild it; the host asks for visible
 *                                in sRGB documents, where they cannot: docs/psd-profile.md)
 * An unknown key or a bad value fails EIShaderInitialize with one of the codes below.
 *
 * Private data: one StandardData, written by Initialize, read by InitLayers (serial calls). */
#include <ei/EILayers.h>

#include <stdlib.h>
#include <string.h>

/* Initialize's codes: positive, one per reason, so the host's message tells which. */
enum {
  kErrUnknownParam = 1,   /* a key this shader does not know */
  kErrBadContent = 2,     /* contents: an unknown name, or an empty list or item */
  kErrRepeatedContent = 3, /* contents: a content listed twice */
  kErrBadType = 4,        /* type: not real, argb8 or rgb8 */
  kErrBadMode = 5,        /* mode: not an EI_MODE_* key (pass excluded) */
  kErrBadGroups = 6,      /* groups: not none or kind */
  kErrBadGroupName = 7,   /* group: empty or longer than 63 bytes */
  kErrGroupConflict = 8,  /* group=NAME together with groups=kind */
  kErrBadShade = 9        /* shade: not hidden or visible */
};

#define kContentCount 16

/* The standard layers, in the document's §3.2 order (= the `all` order). */
typedef struct {
  const char *key;   /* in contents= */
  SInt32 content;    /* LCONTENT_* */
  const char *name;  /* the PSD layer name */
  UInt32 mode;       /* its blend key: diffuse * lights + the rest added = the final image */
  SInt32 passFirst, passLast;
  int isData;        /* a data content: hidden, every pass, its own group with groups=kind */
} StandardLayer;

static const StandardLayer kLayers[kContentCount] = {
    {"diffuse", LCONTENT_DIFFUSE, "Diffuse", EI_MODE_NORMAL, 1, 1, 0},
    {"lights", LCONTENT_LIGHTS, "Lights", EI_MODE_MULTIPLY, 1, 1, 0},
    {"luminance", LCONTENT_LUMINANCE, "Luminance", EI_MODE_LINEAR_DODGE, 1, 1, 0},
    {"specular", LCONTENT_SPECULAR, "Specular", EI_MODE_LINEAR_DODGE, 1, 1, 0},
    {"ambient", LCONTENT_AMBIENT, "Ambient", EI_MODE_LINEAR_DODGE, 1, 1, 0},
    {"reflection", LCONTENT_REFLECTION, "Reflection", EI_MODE_LINEAR_DODGE, 1, 1, 0},
    {"refl_bm", LCONTENT_REFL_BM, "Reflection Bitmap", EI_MODE_LINEAR_DODGE, 1, 1, 0},
    {"refraction", LCONTENT_REFRACTION, "Refraction", EI_MODE_LINEAR_DODGE, 1, 1, 0},
    /* what passes 2.. add (Phong transparency), so it starts at pass 2 */
    {"transparency", LCONTENT_TRANSPARENCY, "Transparency", EI_MODE_LINEAR_DODGE, 2, 0, 0},
    {"fog", LCONTENT_FOG, "Fog", EI_MODE_LINEAR_DODGE, 1, 1, 0},
    /* the final colour: normal and opaque, so hidden unless asked (it covers the others) */
    {"shade_color", LCONTENT_SHADE_COLOR, "Shade Color", EI_MODE_NORMAL, 0, 0, 0},
    {"coverage", LCONTENT_COVERAGE, "Coverage", EI_MODE_NORMAL, 0, 0, 1},
    {"group_id", LCONTENT_GROUP_ID, "Group ID", EI_MODE_NORMAL, 0, 0, 1},
    {"uv", LCONTENT_UV, "UV", EI_MODE_NORMAL, 0, 0, 1},
    {"pixel_mask", LCONTENT_PIXEL_MASK, "Pixel Mask", EI_MODE_NORMAL, 0, 0, 1},
    {"motion_blur", LCONTENT_MOTION_BLUR, "Motion Blur", EI_MODE_NORMAL, 0, 0, 1},
};

/* The blend keys mode= accepts: every PSD key but 'pass', which is for groups only. */
static const UInt32 kModes[] = {
    EI_MODE_NORMAL,       EI_MODE_DISSOLVE,      EI_MODE_DARKEN,       EI_MODE_MULTIPLY,
    EI_MODE_COLOR_BURN,   EI_MODE_LINEAR_BURN,   EI_MODE_DARKER_COLOR, EI_MODE_LIGHTEN,
    EI_MODE_SCREEN,       EI_MODE_COLOR_DODGE,   EI_MODE_LINEAR_DODGE, EI_MODE_LIGHTER_COLOR,
    EI_MODE_OVERLAY,      EI_MODE_SOFT_LIGHT,    EI_MODE_HARD_LIGHT,   EI_MODE_VIVID_LIGHT,
    EI_MODE_LINEAR_LIGHT, EI_MODE_PIN_LIGHT,     EI_MODE_HARD_MIX,     EI_MODE_DIFFERENCE,
    EI_MODE_EXCLUSION,    EI_MODE_SUBTRACT,      EI_MODE_DIVIDE,       EI_MODE_HUE,
    EI_MODE_SATURATION,   EI_MODE_COLOR,         EI_MODE_LUMINOSITY};

typedef enum { kGroupsNone, kGroupsKind, kGroupsNamed } Grouping;

typedef struct {
  int contents[kContentCount]; /* indexes into kLayers, in creation order */
  int count;
  UInt32 dataType;             /* for every layer but the pixel mask */
  UInt32 mode;                 /* 0: each layer's own mode (the table) */
  int groupsKind;              /* groups=kind was given */
  PStr63 groupName;            /* group=NAME; length 0 when not given */
  int shadeVisible;            /* shade=visible was given */
} StandardData;

static void setPStr63(PStr63 out, const char *text) { /* text: at most 63 bytes */
  size_t n = strlen(text);
  out[0] = (uchar)n;
  memcpy(out + 1, text, n);
}

/* contents=: '+'-separated keys of kLayers, or `all`. */
static SInt32 parseContents(StandardData *data, const char *text) {
  int seen[kContentCount] = {0};
  data->count = 0;
  for (;;) {
    const char *end = strchr(text, '+');
    size_t n = end != NULL ? (size_t)(end - text) : strlen(text);
    int i, found = 0;
    if (n == 3 && strncmp(text, "all", 3) == 0) {
      for (i = 0; i < kContentCount; ++i) {
        if (seen[i]) return kErrRepeatedContent;
        seen[i] = 1;
        data->contents[data->count++] = i;
      }
      found = 1;
    }
    for (i = 0; i < kContentCount && !found; ++i) {
      if (strlen(kLayers[i].key) == n && strncmp(text, kLayers[i].key, n) == 0) {
        if (seen[i]) return kErrRepeatedContent;
        seen[i] = 1;
        data->contents[data->count++] = i;
        found = 1;
      }
    }
    if (!found) return kErrBadContent; /* also an empty item: "", "a++b", "a+" */
    if (end == NULL) return EI_ERR_NONE;
    text = end + 1;
  }
}

static SInt32 parseParam(StandardData *data, const EIShaderParam *p) {
  if (strcmp(p->key, "contents") == 0) return parseContents(data, p->value);
  if (strcmp(p->key, "type") == 0) {
    if (strcmp(p->value, "real") == 0) data->dataType = LDATA_ARGB_REAL;
    else if (strcmp(p->value, "argb8") == 0) data->dataType = LDATA_ARGBS8;
    else if (strcmp(p->value, "rgb8") == 0) data->dataType = LDATA_RGB8;
    else return kErrBadType;
    return EI_ERR_NONE;
  }
  if (strcmp(p->key, "mode") == 0) {
    size_t i;
    const char *v = p->value;
    if (strlen(v) != 4) return kErrBadMode;
    data->mode = EI_FOURCC(v[0], v[1], v[2], v[3]);
    for (i = 0; i < sizeof kModes / sizeof kModes[0]; ++i)
      if (kModes[i] == data->mode) return EI_ERR_NONE;
    return kErrBadMode;
  }
  if (strcmp(p->key, "groups") == 0) {
    if (strcmp(p->value, "none") == 0) data->groupsKind = 0;
    else if (strcmp(p->value, "kind") == 0) data->groupsKind = 1;
    else return kErrBadGroups;
    return EI_ERR_NONE;
  }
  if (strcmp(p->key, "shade") == 0) {
    if (strcmp(p->value, "hidden") == 0) data->shadeVisible = 0;
    else if (strcmp(p->value, "visible") == 0) data->shadeVisible = 1;
    else return kErrBadShade;
    return EI_ERR_NONE;
  }
  if (strcmp(p->key, "group") == 0) {
    size_t n = strlen(p->value);
    if (n == 0 || n > 63) return kErrBadGroupName;
    setPStr63(data->groupName, p->value);
    return EI_ERR_NONE;
  }
  return kErrUnknownParam;
}

EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = EI_LAYERS_API_VERSION;
  info->shaderFeaturesFlag = 0; /* InitLayers only: the host fills standard contents */
  setPStr63(info->shaderName, "standard");
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  int c;
  StandardData *data = (StandardData *)calloc(1, sizeof(StandardData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  for (c = 0; c < kContentCount; ++c) data->contents[c] = c; /* default: all */
  data->count = kContentCount;
  data->dataType = LDATA_ARGB_REAL;
  for (i = 0; i < rec->paramCount; ++i) {
    SInt32 error = parseParam(data, &rec->params[i]);
    if (error == EI_ERR_NONE && data->groupsKind && data->groupName[0] != 0)
      error = kErrGroupConflict;
    if (error != EI_ERR_NONE) {
      free(data); /* no EIShaderCleanup follows a failed Initialize */
      return error;
    }
  }
  rec->shaderData = data;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  free(shaderData);
  return EI_ERR_NONE;
}

/* A group layer: no pixel data, written, pass-through; the layers naming it as parent go in
 * its PSD folder. */
static SInt32 createGroup(EIShaderInitLayersRec *host, const uchar *name, UInt32 *groupID) {
  EI_LayerInfoRec info;
  SInt32 error;
  memset(&info, 0, sizeof info); /* LDATA_CUSTOM size 0, LCONTENT_CUSTOM, every pass */
  info.layerFlag = LFLAG_LAYER;
  info.layerModePS = EI_MODE_PASS_THROUGH;
  memcpy(info.layerName, name, (size_t)name[0] + 1);
  info.layerCreator = EI_FOURCC('S', 'T', 'N', 'D');
  error = host->HostLayerCreateProc(&info);
  if (error == EI_ERR_NONE) *groupID = info.layerID;
  return error;
}

/* One standard layer: the record says what, the host does the rest. */
static SInt32 createLayer(EIShaderInitLayersRec *host, const StandardData *data,
                          const StandardLayer *layer, UInt32 parentID) {
  EI_LayerInfoRec info;
  memset(&info, 0, sizeof info);
  info.layerFlag = LFLAG_LAYER;
  if (layer->isData || (layer->content == LCONTENT_SHADE_COLOR && !data->shadeVisible))
    info.layerFlag |= LFLAG_HIDDEN;
  info.layerContentID = layer->content;
  info.layerTransRange[0] = layer->passFirst;
  info.layerTransRange[1] = layer->passLast;
  info.layerParentID = parentID;
  info.layerModePS = data->mode != 0 ? data->mode : layer->mode;
  setPStr63(info.layerName, layer->name);
  info.layerCreator = EI_FOURCC('S', 'T', 'N', 'D');
  /* The default is "nothing here" in the layer's own data type: opaque black for colours,
   * coverage 0 and no motion; transparent zero for the group id and UV (no id, no UVs). */
  if (layer->content == LCONTENT_PIXEL_MASK) {
    info.layerDataType = LDATA_CUSTOM; /* S*S bits, at most 64 */
    info.layerDataSize = 8;            /* default: no bit set (memset) */
  } else {
    int opaque = layer->content != LCONTENT_GROUP_ID && layer->content != LCONTENT_UV;
    info.layerDataType = data->dataType;
    if (data->dataType == LDATA_ARGB_REAL) {
      ARGB_Real def = {0, 0, 0, 0};
      def.a = opaque ? 1.0f : 0.0f;
      memcpy(info.layerDefault, &def, sizeof def);
    } else if (data->dataType == LDATA_ARGBS8) {
      info.layerDefault[0] = opaque ? 255 : 0; /* A, R, G, B */
    } /* LDATA_RGB8 has no alpha: all zero */
  }
  return host->HostLayerCreateProc(&info);
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *theHostInitLayersPtr) {
  const StandardData *data = (const StandardData *)theHostInitLayersPtr->shaderData;
  static const uchar kShading[] = "\x07Shading";
  static const uchar kData[] = "\x04" "Data";
  UInt32 parentID = 0;
  int inDataGroup = 0, i;
  SInt32 error;
  if (data->groupName[0] != 0) {
    error = createGroup(theHostInitLayersPtr, data->groupName, &parentID);
    if (error != EI_ERR_NONE) return error;
  }
  for (i = 0; i < data->count; ++i) {
    const StandardLayer *layer = &kLayers[data->contents[i]];
    /* groups=kind: a group is made when the first layer that goes in it comes, exactly as the
     * host's --groups kind does. */
    if (data->groupsKind && (parentID == 0 || (layer->isData && !inDataGroup))) {
      inDataGroup = layer->isData;
      error = createGroup(theHostInitLayersPtr, inDataGroup ? kData : kShading, &parentID);
      if (error != EI_ERR_NONE) return error;
    }
    error = createLayer(theHostInitLayersPtr, data, layer, parentID);
    if (error != EI_ERR_NONE) return error;
  }
  return EI_ERR_NONE;
}
