# libslabfarm_core: scene, render, layers host, image (AA, PSD/PSB). No network (DESIGN.md §2).
file(GLOB CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(slabfarm_core STATIC ${CORE_SOURCES})
target_include_directories(slabfarm_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(slabfarm_core PRIVATE ZLIB::ZLIB OpenImageIO::OpenImageIO Threads::Threads)
# Scene import: Assimp for every format but glTF, tinygltf (header, compiled in) for glTF.
target_link_libraries(slabfarm_core PRIVATE assimp::assimp nlohmann_json::nlohmann_json)
target_include_directories(slabfarm_core SYSTEM PRIVATE ${SLABFARM_TINYGLTF_INCLUDE_DIR})
set_target_properties(slabfarm_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
slabfarm_warnings(slabfarm_core)
# Ray casting: Embree 3 stays out of the public headers (docs/ray-tracing.md).
target_link_libraries(slabfarm_core PRIVATE embree)
# SHA-256 (slabfarm/sha256.h: content-addressed scene bundles, shader identities) by libsodium.
target_link_libraries(slabfarm_core PRIVATE PkgConfig::SODIUM)
# Job files: toml++ stays out of the public headers (render_job.h takes and returns plain types).
target_link_libraries(slabfarm_core PRIVATE tomlplusplus::tomlplusplus)
# Layer shaders (layer_shader.cpp): dlopen, and the bundled shaders' folder as the built-in
# search directory (on that one file, so changing it rebuilds nothing else).
target_link_libraries(slabfarm_core PUBLIC ${CMAKE_DL_LIBS})
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/layer_shader.cpp PROPERTIES
  COMPILE_DEFINITIONS "SLABFARM_BUILTIN_SHADER_DIR=\"${CMAKE_BINARY_DIR}/lib/shaders\"")
# The bundled shaders live in the built-in folder the host searches last; `standard` makes the
# standard layers of every render, so whatever links core needs them built.
add_dependencies(slabfarm_core slabfarm_shaders)
