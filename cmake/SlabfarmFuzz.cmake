# SLABFARM_FUZZ: the libFuzzer targets of tests/fuzz/ (docs/fuzzing.md), in a build folder of
# their own configured with clang (`make fuzz`: build-fuzz/). Every target of that build is
# compiled with AddressSanitizer, UndefinedBehaviorSanitizer (any report aborts: no recovery)
# and libFuzzer's coverage instrumentation, so our decoders and the header-only libraries they
# include (toml++, tinygltf, nlohmann::json) are instrumented; the fuzz programs link libFuzzer.
# The Debian libraries (protobuf, libzmq, assimp, Embree, ...) are gcc-built and not
# instrumented. Off (the default): nothing changes, the normal gcc build has no fuzz target.
option(SLABFARM_FUZZ "Build the libFuzzer targets (tests/fuzz/); needs clang" OFF)
if(SLABFARM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang" OR NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SLABFARM_FUZZ=ON needs clang (libFuzzer): configure with "
                        "-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ (make fuzz does)")
  endif()
  if(NOT SLABFARM_SANITIZE STREQUAL "")
    message(FATAL_ERROR "SLABFARM_FUZZ=ON brings its own sanitizers: leave SLABFARM_SANITIZE empty")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
