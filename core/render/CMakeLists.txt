# slabfarm_render: the slab renderer — the Embree device and ray scene (Embree stays out of the
# public headers), camera rays, the sample sequence, the sub-pixel tracer with Phong lighting,
# the standard layers, the per-pass layer fill through the shader host, and FrameRenderer.
# May use: base, psd, scene, layers, settings, shaderhost.
slabfarm_library(render
  USES base psd scene layers settings shaderhost
  PRIVATE_LIBS embree OpenImageIO::OpenImageIO)
