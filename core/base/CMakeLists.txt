# slabfarm_base: the foundations — Status/Result, vector math, UTF-8, SHA-256 (libsodium),
# atomic output files, whole-buffer and exclusive new-file writes, relative-name checks, the
# sRGB curve, the thread-local call guard, the process's thread pool (parallel loops and background tasks of every library above),
# and the machine's memory and byte counts (the limits' defaults).
# May use: nothing of ours.
slabfarm_library(base
  PUBLIC_LIBS Threads::Threads
  PRIVATE_LIBS PkgConfig::SODIUM)
# The build's identity (version.h): version and build type fixed at configure time on that one
# file; the commit written by a step that runs on every build (cmake/SlabfarmGitCommit.cmake)
# into a generated source of its own, so a new commit recompiles one tiny file.
set(SLABFARM_GIT_COMMIT "" CACHE STRING "The commit --version reports (empty: git describe of the source tree)")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/version.cpp PROPERTIES
  COMPILE_DEFINITIONS "SLABFARM_PROJECT_VERSION=\"${PROJECT_VERSION}\";SLABFARM_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
set(SLABFARM_GIT_COMMIT_SOURCE ${CMAKE_BINARY_DIR}/generated/git_commit.cpp)
add_custom_target(slabfarm_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${SLABFARM_GIT_COMMIT_SOURCE}
          -DCOMMIT=${SLABFARM_GIT_COMMIT} -P ${CMAKE_SOURCE_DIR}/cmake/SlabfarmGitCommit.cmake
  BYPRODUCTS ${SLABFARM_GIT_COMMIT_SOURCE}
  COMMENT "git commit for --version"
  VERBATIM)
target_sources(slabfarm_base PRIVATE ${SLABFARM_GIT_COMMIT_SOURCE})
add_dependencies(slabfarm_base slabfarm_git_commit)
