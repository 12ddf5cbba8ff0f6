# slabfarm_layers: the layer model shared by the renderer and the shader host — the layer
# registry, per-slab sub-pixel storage, pixel filters and slab resolve (anti-aliasing), the
# output encoding of layers as PSD channel rows, and SlabResult (one slab's encoded output).
# May use: base, psd.
slabfarm_library(layers
  USES base psd)
