# slabfarm_base: the foundations — Status/Result, vector math, UTF-8, SHA-256 (libsodium),
# atomic output files, whole-buffer and exclusive new-file writes, relative-name checks, the
# sRGB curve, the thread-local call guard, the process's thread pool (parallel loops and background tasks of every library above),
# and the machine's memory and byte counts (the limits' defaults).
# May use: nothing of ours.
slabfarm_library(base
  PUBLIC_LIBS Threads::Threads
  PRIVATE_LIBS PkgConfig::SODIUM)
