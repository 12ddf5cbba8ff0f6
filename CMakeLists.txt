# slabfarm — distributed slab renderer implementing the EIAS Multi-Layers API.
# One library per folder, added in dependency order (docs/architecture.md).
cmake_minimum_required(VERSION 3.25)
project(slabfarm VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Determinism: the same job gives the same bytes on every worker, so no fused multiply-add
# contraction whatever the target ISA (no -march=native either).
add_compile_options(-ffp-contract=off)

option(SLABFARM_WERROR "Treat compiler warnings as errors (on in CI)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(SlabfarmWarnings)
include(SlabfarmSanitizers)
include(SlabfarmFuzz)
include(SlabfarmDependencies)
include(SlabfarmLibrary)

# Where an installed binary's bundled shaders are, relative to the install prefix (and so to
# the binary's folder's parent): core/shaderhost looks there first, cmake/SlabfarmInstall.cmake
# puts them there. Not GNUInstallDirs' multiarch libdir: the binary must find them from any
# prefix given to `cmake --install --prefix`.
set(SLABFARM_INSTALL_SHADER_DIR lib/slabfarm/shaders)

enable_testing()
add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(farm)
add_subdirectory(shaders)
add_subdirectory(master)
add_subdirectory(worker)
add_subdirectory(client)
add_subdirectory(cli)
add_subdirectory(tests)
add_subdirectory(bench)

include(SlabfarmInstall)
include(SlabfarmPackage)
