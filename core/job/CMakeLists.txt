# slabfarm_job: turning rendered slabs into frames — frame assembly (slab results + Proc layers
# -> PSD document), the frame writer both the in-process render and the farm's master end every
# frame with (PSD, or a multi-layer EXR through OpenImageIO), and the in-process render of a
# whole job (`--workers 0`).
# May use: base, psd, scene, layers, settings, render.
slabfarm_library(job
  USES base psd scene layers settings render
  PRIVATE_LIBS OpenImageIO::OpenImageIO)
