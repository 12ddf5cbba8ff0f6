# slabfarm_shaderhost: the Multi-Layers API host — the C header include/ei/EILayers.h, plug-in
# loading (dlopen), InitLayers and the layer records, SlabLayers' Read/Write access, the Proc
# phase, and ShaderSet (a job's shaders and their layers).
# May use: base, psd, layers, settings.
slabfarm_library(shaderhost
  USES base psd layers settings
  PUBLIC_LIBS ${CMAKE_DL_LIBS})
# The bundled shaders' folder is the built-in search directory: the installed one relative to
# the binary's prefix (SLABFARM_INSTALL_SHADER_DIR, cmake/SlabfarmInstall.cmake) when it
# exists, else the build tree's (on that one file, so changing them rebuilds nothing else).
# `standard` makes the standard layers of every render, so whatever links the host needs the
# bundled shaders built.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/layer_shader.cpp PROPERTIES
  COMPILE_DEFINITIONS "SLABFARM_BUILTIN_SHADER_DIR=\"${CMAKE_BINARY_DIR}/lib/shaders\";SLABFARM_INSTALLED_SHADER_DIR=\"${SLABFARM_INSTALL_SHADER_DIR}\"")
add_dependencies(slabfarm_shaderhost slabfarm_shaders)
