/* sandbox_test_shader: layer shaders that misbehave, for the slab process's tests
 * (tests/worker/slab_sandbox_test.cpp, tests/farm/test_sandbox.py; docs/sandbox.md). Built
 * here, never installed with the bundled shaders. One variant per build (SANDBOX_VARIANT):
 *   crash  the first FillLayers call writes through a null pointer (SIGSEGV)
 *   hang   every FillLayers call sleeps for ever
 *   hog    the first FillLayers call allocates "mib" MiB (default 1024) and touches every page;
 *          like any C code that cannot go on without the memory, it aborts when malloc fails
 *          (SIGABRT) — which the slab process's RLIMIT_AS makes it do; once per process
 * Every other entry point is well behaved: it creates no layer. */
#define _POSIX_C_SOURCE 200809L

#include <ei/EILayers.h>

#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SANDBOX_CRASH 1
#define SANDBOX_HANG 2
#define SANDBOX_HOG 3

typedef struct {
  size_t hogBytes;
} ShaderData;

EI_SHADER_EXPORT SInt32 EIShaderInformation(EIShaderInfoPtr info) {
  info->apiVersion = EI_LAYERS_API_VERSION;
  info->shaderFeaturesFlag = shaderFillLayersFlag;
  info->shaderName[0] = 7;
  memcpy(info->shaderName + 1, "sandbox", 7);
  info->shaderVersion = 1;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitialize(EIShaderInitializePtr rec) {
  UInt32 i;
  ShaderData *data = (ShaderData *)calloc(1, sizeof(ShaderData));
  if (data == NULL) return EI_ERR_NO_MEMORY;
  data->hogBytes = (size_t)1024 << 20;
  for (i = 0; i < rec->paramCount; ++i)
    if (strcmp(rec->params[i].key, "mib") == 0) data->hogBytes = (size_t)strtoul(rec->params[i].value, NULL, 10) << 20;
  rec->shaderData = data;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderInitLayers(EIShaderInitLayersRec *rec) {
  (void)rec;
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderFillLayers(EIShaderShadeRec *rec) {
#if SANDBOX_VARIANT == SANDBOX_CRASH
  volatile int *nowhere = NULL;
  (void)rec;
  *nowhere = 1;
#elif SANDBOX_VARIANT == SANDBOX_HANG
  struct timespec second = {1, 0};
  (void)rec;
  for (;;) nanosleep(&second, NULL);
#elif SANDBOX_VARIANT == SANDBOX_HOG
  static int hogged = 0; /* once: one allocation makes the point (races are harmless here) */
  const ShaderData *data = (const ShaderData *)rec->shaderData;
  char *block;
  if (hogged) return EI_ERR_NONE;
  hogged = 1;
  block = (char *)malloc(data->hogBytes);
  if (block == NULL) abort();
  memset(block, 1, data->hogBytes);
  free(block);
#endif
  return EI_ERR_NONE;
}

EI_SHADER_EXPORT SInt32 EIShaderCleanup(void *shaderData) {
  free(shaderData);
  return EI_ERR_NONE;
}
