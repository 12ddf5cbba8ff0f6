# slabfarm_psd: the PSD/PSB document model, writer (parallel channel encoding, zlib), reader,
# row codec, blend-mode keys and their math, the composite's blending of layers, the ICC
# profiles (lcms2), the sample document and layer extraction (OpenImageIO writes the extracted
# image).
# May use: base.
slabfarm_library(psd
  USES base
  PRIVATE_LIBS ZLIB::ZLIB OpenImageIO::OpenImageIO PkgConfig::LCMS2)
