/* EILayers.h: the Electric Image Multi-Layers API as slabfarm implements it. This is the whole
 * public contract between the host (slabfarm's renderer and master) and layer shaders
 * (plug-ins: shared libraries loaded with dlopen). C99, no C++ types, usable from C and C++.
 *
 * Source: the original API document (Electric Image Animation System, "Multi-Layers") and
 * docs/shader-api.md, which fills the document's gaps. Every name, field and field order of the
 * document is kept, so a shader written against it compiles. Names the document does not have
 * carry an EI_ prefix (EI_LAYERS_API_VERSION, EI_ERR_*, EI_MODE_*, ...), except those docs/shader-api.md
 * fixes (EIShaderInfoRec, EIShaderInitializeRec, EIShaderShadeRec, EIVector, EIShaderParam,
 * LFLAG_HIDDEN, LDATA_CUSTOM, LDATA_ARGB_REAL). Decisions are noted where they apply; all of
 * them, and the version history, are in docs/shader-api.md.
 *
 * Ownership: every record and string the host passes belongs to the host and is valid only
 * during the call it is passed to (copy what you keep; never free or modify it, except the
 * fields a call documents as outputs). What a shader allocates in EIShaderInitialize it frees
 * in EIShaderCleanup; layerUserData stays the shader's.
 *
 * Threads: EIShaderFillLayers is called concurrently from render threads, each with its own
 * EIShaderShadeRec; the shader's private data is shared by them, so the shader synchronises
 * its own writes to it. Information, Initialize, InitLayers, SlabLayers, ProcLayers and Cleanup
 * are called one at a time per shader instance. Host callbacks may be called only from the
 * thread, and during the call, that handed them out.
 *
 * Call order per frame, in every process that renders or assembles it (docs/shader-api.md):
 *   EIShaderInformation, EIShaderInitialize, EIShaderInitLayers (must create the same layers
 *   in every process); on workers, per slab and per Phong pass: EIShaderSlabLayers(start),
 *   EIShaderFillLayers for the sub-pixels of the pass, EIShaderSlabLayers(end) (bit 31 of the
 *   pass number set on the last pass); on the master after all slabs: one EIShaderProcLayers
 *   render per LFLAG_PROCESS layer; then EIShaderCleanup.
 *
 * Return codes: 0 = no error. A non-zero code from any entry point fails the frame with a
 * message naming the shader, the call and the code; the process keeps running.
 *
 * Version history (EI_LAYERS_API_VERSION; a minor version only adds: new constants, new
 * optional entry points with new feature bits, meanings for reserved fields; anything else
 * is a new major version, and published values are never changed or reused):
 *   1.0  first version: the document's API plus docs/shader-api.md.
 *   1.1  EIShaderProcLayersRec.shaderFullPSDName (appended) and shaderProcPSDNameFlag: the Proc
 *        phase runs where the frame is assembled (on a farm, the master), which never saw the
 *        SlabLayers calls that told the shader its PSD's name.
 */
#ifndef EI_LAYERS_H
#define EI_LAYERS_H

#include <stdint.h>

/* ---- Version ------------------------------------------------------------------------------
 * (major << 16) | minor, so one UInt32 travels in EIShaderInfoRec.apiVersion. The host
 * refuses a plug-in built for another major version with a message naming both versions;
 * any minor of its major loads (a newer minor's plug-in that relies on an addition says so
 * through a feature bit the host does not know, which the host refuses by name). */
#define EI_LAYERS_API_VERSION_MAJOR 1
#define EI_LAYERS_API_VERSION_MINOR 1
/* Plain unsigned arithmetic, no casts, so these also work in #if. */
#define EI_LAYERS_API_MAKE_VERSION(major, minor) \
  ((((major) & 0xFFFFu) << 16) | ((minor) & 0xFFFFu))
#define EI_LAYERS_API_VERSION \
  EI_LAYERS_API_MAKE_VERSION(EI_LAYERS_API_VERSION_MAJOR, EI_LAYERS_API_VERSION_MINOR)
#define EI_LAYERS_API_MAJOR(version) (((version) >> 16) & 0xFFFFu)
#define EI_LAYERS_API_MINOR(version) ((version) & 0xFFFFu)

/* ---- Export --------------------------------------------------------------------------------
 * EI_SHADER_EXPORT goes in front of a shader's entry-point definitions: C linkage and a
 * visible symbol even when the shader is built with -fvisibility=hidden. The prototypes below
 * carry the visibility too, so a definition that forgets the macro is still exported. */
#if defined(_WIN32)
#define EI_SHADER_VISIBLE __declspec(dllexport)
#define EI_SHADER_DECL
#elif defined(__GNUC__) || defined(__clang__)
#define EI_SHADER_VISIBLE __attribute__((visibility("default")))
#define EI_SHADER_DECL EI_SHADER_VISIBLE
#else
#define EI_SHADER_VISIBLE
#define EI_SHADER_DECL
#endif
#ifdef __cplusplus
#define EI_SHADER_EXPORT extern "C" EI_SHADER_VISIBLE
#else
#define EI_SHADER_EXPORT EI_SHADER_VISIBLE
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Basic types (docs/shader-api.md) ----------------------------------------------------------- */
typedef int32_t SInt32;
typedef uint32_t UInt32;
typedef unsigned char uchar;
/* Pascal strings: a length byte, then up to 63 (255) bytes, not NUL-terminated. slabfarm
 * reads and writes the bytes as UTF-8 (ASCII is a subset), since PSD layer names are also
 * stored as Unicode. */
typedef uchar PStr63[64];
typedef uchar PStr255[256];
/* Rectangles are global: (0, 0) is the image's top left, y grows downwards. */
typedef struct { SInt32 left, top, width, height; } L_Rect;
typedef struct { float a, r, g, b; } ARGB_Real;
typedef struct { uchar r, g, b, a; } RGBA;
typedef struct { float x, y, z; } EIVector;

/* A big-endian four-char code in a UInt32, EI_FOURCC('n','o','r','m') = 0x6E6F726D; used for
 * layerModePS and layerCreator. (A multi-character literal 'norm' is implementation-defined
 * in C and C++, so the header does not rely on it.) */
#define EI_FOURCC(c0, c1, c2, c3)                                              \
  ((((UInt32)(uchar)(c0)) << 24) | (((UInt32)(uchar)(c1)) << 16) |             \
   (((UInt32)(uchar)(c2)) << 8) | ((UInt32)(uchar)(c3)))

/* ---- Return codes -------------------------------------------------------------------------
 * The document only says 0 is no error. Host callbacks return these negative codes; a shader
 * may return any non-zero code from an entry point (passing on a callback's code is fine). */
#define EI_ERR_NONE 0
#define EI_ERR_BAD_PARAM (-1)  /* unknown id or command, rect outside the slab, bad field */
#define EI_ERR_BAD_STATE (-2)  /* callback used outside its phase (create after InitLayers) */
#define EI_ERR_CANCELLED (-3)  /* the job was cancelled: stop and return to the host */
#define EI_ERR_NO_MEMORY (-4)  /* the host could not allocate what the call needs */

/* ---- Shader features (EIShaderInfoRec.shaderFeaturesFlag) ---------------------------------
 * EIShaderInitLayers is always required. The host calls an optional entry point only when its
 * bit is set; a bit set without the exported symbol, or a bit the host does not know, makes
 * the host refuse the plug-in with a message naming it. */
#define shaderFillLayersFlag 0x00000001u  /* called after each sub-pixel's shading */
#define shaderSlabLayersFlag 0x00000002u  /* called before and after every render pass */
#define shaderProcLayersFlag 0x00000004u  /* called for post-processing */
/* API 1.1: the shader reads EIShaderProcLayersRec.shaderFullPSDName (needs shaderProcLayersFlag).
 * A 1.0 host does not know the bit and refuses the plug-in by name instead of handing it a
 * record without the field. */
#define shaderProcPSDNameFlag 0x00000008u

/* ---- Layer flags (layerFlag) --------------------------------------------------------------
 * The document's "Layers Flags" list is missing from the scan; docs/shader-api.md names these.
 * Values equal slabfarm::kLayerFlag* (layer_registry.h; a unit test holds it). */
#define LFLAG_LAYER 0x00000001u    /* written to the PSD */
#define LFLAG_PROCESS 0x00000002u  /* post-processed: EIShaderProcLayers renders it */
#define LFLAG_HIDDEN 0x00000004u   /* written, but not visible */

/* ---- Layer data types (layerDataType): bytes per sub-pixel -------------------------------
 * The document lists LDATA_ARGBS8 and LDATA_RGB8; docs/shader-api.md adds the other two. Values
 * equal slabfarm::LayerDataType. Floats are in the machine's byte order. */
#define LDATA_CUSTOM 0u     /* layerDataSize bytes (0: the layer has no pixel data) */
#define LDATA_ARGBS8 1u     /* 4 bytes: A, R, G, B */
#define LDATA_RGB8 2u       /* 3 bytes: R, G, B */
#define LDATA_ARGB_REAL 3u  /* 16 bytes: an ARGB_Real (float a, r, g, b) */

/* ---- Layer contents (layerContentID; HostLayerShade's property ids) ----------------------
 * The document's list (§3.2) in its order, numbered from 0; values equal
 * slabfarm::LayerContent. Each standard content is a "render property" the host computes
 * (docs/rendering.md, docs/rendering.md). */
#define LCONTENT_CUSTOM 0         /* custom (unknown) content */
#define LCONTENT_DIFFUSE 1        /* material's diffuse */
#define LCONTENT_LIGHTS 2         /* sum of all lights values */
#define LCONTENT_LUMINANCE 3      /* luminance */
#define LCONTENT_SPECULAR 4       /* specular */
#define LCONTENT_AMBIENT 5        /* ambient */
#define LCONTENT_REFLECTION 6     /* material's reflections summary */
#define LCONTENT_REFL_BM 7        /* bitmap reflections */
#define LCONTENT_REFRACTION 8     /* RT refractions */
#define LCONTENT_TRANSPARENCY 9   /* transparency */
#define LCONTENT_FOG 10           /* fog */
#define LCONTENT_SHADE_COLOR 11   /* final shaded (non-clamped) color */
#define LCONTENT_COVERAGE 12      /* sub-pixel's coverage (ARGB_Real) */
#define LCONTENT_GROUP_ID 13      /* group ID assigned at render time */
#define LCONTENT_UV 14            /* UV coordinates as ARGB_Real (a = 1: "natural" UVs) */
#define LCONTENT_PIXEL_MASK 15    /* bits: the current facet's visibility at each sub-pixel */
#define LCONTENT_MOTION_BLUR 16   /* motion blur x and y vectors */

/* ---- HostLayerShade commands (document §4, in its order) ----------------------------------
 * Numbered from 1, not 0, so a zeroed or forgotten command is rejected (EI_ERR_BAD_PARAM)
 * instead of being read as a GET. */
#define LSHADE_CMD_GET_LAYER 1     /* theID = layer id: color <- the layer's content */
#define LSHADE_CMD_GET_PROPERTY 2  /* theID = LCONTENT_*: color <- the property */
#define LSHADE_CMD_SET_LAYER 3     /* theID = layer id: the layer's content <- color */
#define LSHADE_CMD_SET_PROPERTY 4  /* theID = LCONTENT_*: the property <- color */
#define LSHADE_CMD_GET_PREV 5      /* theID = layer id: color <- content before this pass */

/* ---- Phong pass number (EIShaderSlabLayersRec.shaderPassNomer) -------------------------- */
#define EI_PASS_LAST 0x80000000u         /* set on the end call of the last pass */
#define EI_PASS_NUMBER_MASK 0x7FFFFFFFu  /* the 1-based pass number */

/* ---- Photoshop blend-mode keys (layerModePS) ----------------------------------------------
 * layerModePS is the PSD key as a big-endian four-char code (docs/shader-api.md). 0 means
 * EI_MODE_NORMAL, so a zeroed record is a normal layer. EI_MODE_PASS_THROUGH is for layers
 * that are parents (groups) only. */
#define EI_MODE_PASS_THROUGH EI_FOURCC('p', 'a', 's', 's')
#define EI_MODE_NORMAL EI_FOURCC('n', 'o', 'r', 'm')
#define EI_MODE_DISSOLVE EI_FOURCC('d', 'i', 's', 's')
#define EI_MODE_DARKEN EI_FOURCC('d', 'a', 'r', 'k')
#define EI_MODE_MULTIPLY EI_FOURCC('m', 'u', 'l', ' ')
#define EI_MODE_COLOR_BURN EI_FOURCC('i', 'd', 'i', 'v')
#define EI_MODE_LINEAR_BURN EI_FOURCC('l', 'b', 'r', 'n')
#define EI_MODE_DARKER_COLOR EI_FOURCC('d', 'k', 'C', 'l')
#define EI_MODE_LIGHTEN EI_FOURCC('l', 'i', 't', 'e')
#define EI_MODE_SCREEN EI_FOURCC('s', 'c', 'r', 'n')
#define EI_MODE_COLOR_DODGE EI_FOURCC('d', 'i', 'v', ' ')
#define EI_MODE_LINEAR_DODGE EI_FOURCC('l', 'd', 'd', 'g')
#define EI_MODE_LIGHTER_COLOR EI_FOURCC('l', 'g', 'C', 'l')
#define EI_MODE_OVERLAY EI_FOURCC('o', 'v', 'e', 'r')
#define EI_MODE_SOFT_LIGHT EI_FOURCC('s', 'L', 'i', 't')
#define EI_MODE_HARD_LIGHT EI_FOURCC('h', 'L', 'i', 't')
#define EI_MODE_VIVID_LIGHT EI_FOURCC('v', 'L', 'i', 't')
#define EI_MODE_LINEAR_LIGHT EI_FOURCC('l', 'L', 'i', 't')
#define EI_MODE_PIN_LIGHT EI_FOURCC('p', 'L', 'i', 't')
#define EI_MODE_HARD_MIX EI_FOURCC('h', 'M', 'i', 'x')
#define EI_MODE_DIFFERENCE EI_FOURCC('d', 'i', 'f', 'f')
#define EI_MODE_EXCLUSION EI_FOURCC('s', 'm', 'u', 'd')
#define EI_MODE_SUBTRACT EI_FOURCC('f', 's', 'u', 'b')
#define EI_MODE_DIVIDE EI_FOURCC('f', 'd', 'i', 'v')
#define EI_MODE_HUE EI_FOURCC('h', 'u', 'e', ' ')
#define EI_MODE_SATURATION EI_FOURCC('s', 'a', 't', ' ')
#define EI_MODE_COLOR EI_FOURCC('c', 'o', 'l', 'r')
#define EI_MODE_LUMINOSITY EI_FOURCC('l', 'u', 'm', ' ')

/* ---- Layer records (document §3.1) --------------------------------------------------------
 * A shader fills one and passes it to HostLayerCreateProc. A zeroed record is valid: a layer
 * with no pixel data, not written, normal mode, active in every pass. */
typedef struct {
  UInt32 layerID;        /* out: the new layer's id (1, 2, 3, ... in creation order) */
  UInt32 layerFlag;      /* LFLAG_* bits; others are refused */
  UInt32 layerDataType;  /* LDATA_* */
  UInt32 layerDataSize;  /* bytes per sub-pixel for LDATA_CUSTOM (at most 4096) */
  SInt32 layerContentID; /* LCONTENT_*: the host fills standard contents itself */
  /* A sub-pixel's value before anything fills it, in the layer's data type; custom data
   * larger than 64 bytes starts with these bytes and is zero after them. */
  uchar layerDefault[64];
  UInt32 layerParentID;  /* 0 = none; else an existing layer, which becomes a PSD group */
  UInt32 layerModePS;    /* EI_MODE_* (0 = normal); a parent's mode applies to its group */
  PStr63 layerName;      /* the PSD layer name (UTF-8) */
  UInt32 layerCreator;   /* signature of the layer's creator, EI_FOURCC (0 = none) */
  void *layerUserData;   /* the shader's; the host only hands it back (HostLayerEnumProc) */
  /* Phong passes the layer is active in: [0] = 0: every pass, else the first (1-based);
   * [1] = 0: every pass from [0] on, else the last. Outside it the content stays unchanged
   * (sets are ignored). */
  SInt32 layerTransRange[2];
  UInt32 layerReserved[8]; /* must be zero: the host refuses other values, so a later
                            * minor version can give them a meaning */
} EI_LayerInfoRec, *EI_LayerInfoPtr;

/* Creates a layer; on 0 the record's layerID holds the new id (save it for HostLayerShade and
 * the read/write callbacks). Only during EIShaderInitLayers. */
typedef SInt32 (*EILayerCreateProc)(EI_LayerInfoPtr);
/* Copies the layer at `index` (0-based, in creation order, the host's own standard layers and
 * those shaders called before created included) into *out; returns 0 while index < count and
 * EI_ERR_BAD_PARAM after the last layer (docs/shader-api.md). Only during EIShaderInitLayers. */
typedef SInt32 (*EILayerEnumProc)(UInt32 index, EI_LayerInfoPtr out);

typedef struct {
  void *shaderData;                      /* the shader's private data from EIShaderInitialize */
  UInt32 theRenderPassID;                /* reserved, actually not used: 0 */
  EILayerCreateProc HostLayerCreateProc; /* the layer's create callback */
  EILayerEnumProc HostLayerEnumProc;     /* the layers' enumerating callback */
} EIShaderInitLayersRec, *EIShaderInitLayersPtr;

/* ---- Shading (document §4; the record's fields are docs/shader-api.md's) -----------------------
 * theCommand: LSHADE_CMD_*; theID: a layer id or an LCONTENT_* (see the commands); color: in
 * or out. Every content travels as an ARGB_Real, whatever the layer stores. The document
 * spells theID's type "uInt32" (a typo for UInt32). Only during EIShaderFillLayers, on its
 * thread. */
typedef SInt32 (*EILayerShadeProc)(SInt32 theCommand, UInt32 theID, ARGB_Real *color);

/* One shaded sub-pixel. Called for the sub-pixels a pass shades (pass 1: all of them, the
 * background ones with hit = 0), in a pass where at least one of the shader's layers is
 * active. The document extends the original EI shade record without listing it, so
 * docs/shader-api.md fixes these fields. */
typedef struct {
  void *shaderData;
  UInt32 passNumber;            /* 1-based Phong pass */
  SInt32 subPixelX, subPixelY;  /* global sub-pixel coordinates */
  SInt32 pixelX, pixelY;        /* the pixel the sub-pixel lies in */
  SInt32 hit;                   /* 0: background (nothing hit) */
  float time;                   /* shutter time 0..1 */
  EIVector position, normal, geometricNormal, viewDirection; /* world space */
  float u, v, depth;            /* depth: camera-space distance */
  UInt32 groupID, materialID, facetID;
  EILayerShadeProc HostLayerShade; /* the document's new field */
  UInt32 reserved[8];           /* zero */
} EIShaderShadeRec, *EIShaderShadePtr; /* EIShaderShadePtr: added, like the other records */

/* ---- Slabs (document §5) -------------------------------------------------------------------
 * theRect: sub-pixels, inside the current shadeSlabRect. theLayersID: theLayersCount layer
 * ids. theData: pixel blocks in row order from theRect's top left; inside a block each
 * layer's sub-pixel data in theLayersID's order, no padding. Only during EIShaderSlabLayers.
 * The pointer types are the document's (not const) so its shaders compile unchanged; the host
 * does not write through theRect or theLayersID, nor through theData when writing. */
typedef SInt32 (*EILayersReadProc)(L_Rect *theRect, UInt32 theLayersCount,
                                   UInt32 *theLayersID, uchar *theData);
typedef SInt32 (*EILayersWriteProc)(L_Rect *theRect, UInt32 theLayersCount,
                                    UInt32 *theLayersID, uchar *theData);

typedef struct {
  void *shaderData;           /* The pointer to the shader's private data */
  L_Rect shadeRect;           /* The rendering rectangle (sub-pixels: the whole frame) */
  /* The rendering slab rectangle (sub-pixels): what this slab renders, the filter's guard
   * rows included, so neighbouring slabs' rects may overlap (their guard rows hold the same
   * values wherever they are rendered). */
  L_Rect shadeSlabRect;
  L_Rect shadeImageRect;      /* The whole rendering image rectangle (pixels) */
  L_Rect shadeSlabImageRect;  /* The slab's own pixel rows (pixels; slabs do not overlap) */
  float shadePixelWidth;      /* The antialiasing pixel width: the filter's width in pixels */
  float shadePixelScale;      /* The zoom factor: sub-pixels per pixel along each axis */
  float shadePixelRatio;      /* The y/x pixel ratio */
  float shadeOffsetX, shadeOffsetY; /* The x and y image offset */
  UInt32 shadePerspectiveFlag; /* 1 for perspective rendering */
  UInt32 shaderPassStartFlag;  /* 1 = pass start, 0 = pass end */
  /* The "nomer" (number) of the Phong transparency pass, 1-based; EI_PASS_LAST (bit 31) is
   * set on the end call of the last pass. The document's spelling is kept. */
  UInt32 shaderPassNomer;
  /* The full name of the output PSD file (C string). On a worker it points into a per-slab
   * staging folder mirroring the output folder: files a shader creates beside it are sent to
   * the master and written beside the real PSD before the Proc phase (docs/shader-api.md). */
  char *shaderFullPSDName;
  char *shaderSetName;        /* The name of the layer set the shader is applied to (C string) */
  char *shaderFileName;       /* The full name of the shader file (C string) */
  EILayersReadProc HostLayersReadProc;   /* The layers read callback */
  EILayersWriteProc HostLayersWriteProc; /* The layers write callback */
} EIShaderSlabLayersRec, *EIShaderSlabLayersPtr;

/* ---- Post-processing (document §6) ---------------------------------------------------------
 * theLine: a sub-pixel row inside shadeSlabRect; theColor, theAlpha: shadeSlabRect.width
 * values each. The alpha of element i is theAlpha[i].a (the document passes alpha as RGBA
 * without saying which channel; r, g, b are ignored); theAlpha is ignored and may be NULL
 * when shaderTransparency = 0. Returns non-zero (EI_ERR_CANCELLED) when the job was
 * cancelled: the shader then stops and returns to the host. Only during EIShaderProcLayers. */
typedef SInt32 (*EILayersWriteSlabLineProc)(SInt32 theLine, RGBA *theColor, RGBA *theAlpha);

typedef struct {
  void *shaderData;           /* The pointer to the shader's private data */
  L_Rect shadeRect;           /* The rendering rectangle (of the post-processing render) */
  L_Rect shadeSlabRect;       /* The rendering slab rectangle */
  L_Rect shadeImageRect;      /* The whole rendering image rectangle */
  L_Rect shadeSlabImageRect;  /* The slab rendering image rectangle */
  float shadePixelWidth;      /* The antialiasing pixel width */
  float shadePixelScale;      /* The zoom factor */
  float shadePixelRatio;      /* The y/x pixel ratio */
  float shadeOffsetX, shadeOffsetY; /* The x and y image offset */
  UInt32 shadePerspectiveFlag; /* 1 for perspective rendering */
  UInt32 shaderLayerID;       /* ID of the post-processing layer */
  SInt32 shaderTransparency;  /* 1 if there is phong transparency */
  PStr255 shaderStatusString; /* in/out: the shader sets it at the start; shown in job status */
  EILayersWriteSlabLineProc HostLayersWriteSlabLineProc; /* The write callback */
  /* API 1.1 (appended; read it only with shaderProcPSDNameFlag set): the full name of the
   * output PSD file (C string), as in EIShaderSlabLayersRec. Files the shader's SlabLayers
   * calls wrote beside it (on a farm, on the workers) lie beside it now. */
  char *shaderFullPSDName;
} EIShaderProcLayersRec, *EIShaderProcLayersPtr;

/* ---- Plug-in information and life cycle (docs/shader-api.md) ------------------------------------
 * The document relies on the original EI shader API for these; docs/shader-api.md fixes their shapes.
 * No record starts with its own size (a habit of docs/conventions.md): docs/shader-api.md fixes the
 * fields, apiVersion tells the layout apart, and the reserved words leave room to grow. */
typedef struct {
  UInt32 apiVersion;         /* out: EI_LAYERS_API_VERSION the shader was built with */
  UInt32 shaderFeaturesFlag; /* out: shaderFillLayersFlag | shaderSlabLayersFlag | ... */
  PStr63 shaderName;         /* out: shown in messages and job status (UTF-8) */
  UInt32 shaderVersion;      /* out: the shader's own version, shown in messages */
  UInt32 reserved[8];        /* zero */
} EIShaderInfoRec, *EIShaderInfoPtr;

/* One shader parameter from the job, as text. */
typedef struct {
  const char *key, *value;
} EIShaderParam;

typedef struct {
  void *shaderData;             /* out: the shader's private data (NULL is allowed) */
  UInt32 paramCount;            /* the job's parameters for this shader */
  const EIShaderParam *params;  /* paramCount entries */
  const char *shaderFileName;   /* the full name of the shader file */
  UInt32 reserved[8];           /* zero */
} EIShaderInitializeRec, *EIShaderInitializePtr;

/* ---- Entry points ---------------------------------------------------------------------------
 * Exported by the shader with C linkage; the host finds them with dlsym by these names.
 * Information, Initialize, Cleanup and InitLayers are required (a plug-in lacking one is
 * refused by name); FillLayers, SlabLayers and ProcLayers are optional, each with its flag. */

/* First call: the host zeroes *info, the shader fills it. No private data exists yet. */
EI_SHADER_DECL SInt32 EIShaderInformation(EIShaderInfoPtr info);
/* Allocates the shader's private data into rec->shaderData. EIShaderCleanup follows exactly
 * when this returns 0, so on failure the shader frees what it allocated itself. */
EI_SHADER_DECL SInt32 EIShaderInitialize(EIShaderInitializePtr rec);
/* Frees what EIShaderInitialize allocated (shaderData may be NULL). Last call. */
EI_SHADER_DECL SInt32 EIShaderCleanup(void *shaderData);
/* Creates the shader's layers (required). */
EI_SHADER_DECL SInt32 EIShaderInitLayers(EIShaderInitLayersRec *theHostInitLayersPtr);
/* Reads/writes layers of one shaded sub-pixel (shaderFillLayersFlag); concurrent. */
EI_SHADER_DECL SInt32 EIShaderFillLayers(EIShaderShadeRec *theShadePtr);
/* A slab's pass starts or ends (shaderSlabLayersFlag). */
EI_SHADER_DECL SInt32 EIShaderSlabLayers(EIShaderSlabLayersRec *theHostSlabPtr);
/* Renders one LFLAG_PROCESS layer (shaderProcLayersFlag). */
EI_SHADER_DECL SInt32 EIShaderProcLayers(EIShaderProcLayersRec *theHostProcPtr);

/* The entry points' pointer types, for the value dlsym returns. */
typedef SInt32 (*EIShaderInformationEntry)(EIShaderInfoPtr info);
typedef SInt32 (*EIShaderInitializeEntry)(EIShaderInitializePtr rec);
typedef SInt32 (*EIShaderCleanupEntry)(void *shaderData);
typedef SInt32 (*EIShaderInitLayersEntry)(EIShaderInitLayersRec *theHostInitLayersPtr);
typedef SInt32 (*EIShaderFillLayersEntry)(EIShaderShadeRec *theShadePtr);
typedef SInt32 (*EIShaderSlabLayersEntry)(EIShaderSlabLayersRec *theHostSlabPtr);
typedef SInt32 (*EIShaderProcLayersEntry)(EIShaderProcLayersRec *theHostProcPtr);

/* The symbol names, for dlsym. */
#define EI_SYMBOL_SHADER_INFORMATION "EIShaderInformation"
#define EI_SYMBOL_SHADER_INITIALIZE "EIShaderInitialize"
#define EI_SYMBOL_SHADER_CLEANUP "EIShaderCleanup"
#define EI_SYMBOL_SHADER_INIT_LAYERS "EIShaderInitLayers"
#define EI_SYMBOL_SHADER_FILL_LAYERS "EIShaderFillLayers"
#define EI_SYMBOL_SHADER_SLAB_LAYERS "EIShaderSlabLayers"
#define EI_SYMBOL_SHADER_PROC_LAYERS "EIShaderProcLayers"

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* EI_LAYERS_H */
