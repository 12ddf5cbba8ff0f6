# Every third-party package the build uses, found once here (installed by scripts/setup).
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)

# Debian 12's OpenImageIO 2.4 exports /usr/include/opencv4 as an include directory of
# OpenImageIO::OpenImageIO although libopencv-dev is not a dependency, so CMake's generate
# step fails on a machine without OpenCV. Drop that one path instead of installing OpenCV.
find_package(OpenImageIO CONFIG REQUIRED)
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
  endif()
endforeach()

# Test-only readers (psd-tools, OpenImageIO's Python binding) live in the venv made by
# scripts/setup; ImageMagick's real convert is /usr/bin/convert.
set(SLABFARM_VENV_PYTHON ${CMAKE_SOURCE_DIR}/.venv/bin/python CACHE FILEPATH "Python of the test venv")

# Scene import (core/scene/src/scene_*.cpp). Assimp 5.2.5 exports assimp::assimp (its config also
# finds draco). tinygltf 2.7 is compiled into core from Debian's header (scene_tinygltf_impl.cpp)
# with its image decoding off, so only nlohmann_json (found above) is needed for it; Debian's
# libtinygltf.so is not linked because it decodes every texture through stb_image.
find_package(assimp 5.2 CONFIG REQUIRED)
find_path(SLABFARM_TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)

# Ray casting (core/render/src/embree_device.cpp, ray_scene.cpp): Debian 12's libembree-dev 3.13.5
# installs the CMake config "embree" (version 3.13.5) exporting the imported target `embree`.
find_package(embree 3 CONFIG REQUIRED)

# Job files (core/settings/src/render_job.cpp): Debian 12's libtomlplusplus-dev 3.3 installs the CMake
# config "tomlplusplus" with the imported target tomlplusplus::tomlplusplus, which links the
# compiled libtomlplusplus.so (TOML_HEADER_ONLY=0) instead of instantiating the parser in every
# object that includes it. Built with exceptions: render_job.cpp catches toml::parse_error.
find_package(tomlplusplus 3 CONFIG REQUIRED)

# The farm (proto/, master/, worker/): ZeroMQ through cppzmq, protobuf for the message headers,
# libsodium for SHA-256 (content-addressed scene bundles, shader identities).
find_package(cppzmq CONFIG REQUIRED)
find_package(Protobuf 3.21 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
pkg_check_modules(LCMS2 REQUIRED IMPORTED_TARGET lcms2)  # the PSDs' ICC profiles (psd)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)  # the master's journal (master)
# The master's HTTP side (master/src/http_server.cpp, docs/api.md): Debian 12's libcpp-httplib-dev
# 0.11.4 is a compiled library whose pkg-config file carries the defines its header's layout
# depends on (OpenSSL, zlib, brotli support), so it is used through pkg-config only.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
