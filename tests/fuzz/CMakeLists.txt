# The libFuzzer targets (docs/fuzzing.md): one program per decoder that reads bytes from outside,
# fuzz_<target> from fuzz_<target>.cpp, each run by tests/fuzz/run_fuzz.sh on the seed corpus
# tests/fuzz/corpus/<target>/. Only in a SLABFARM_FUZZ build (clang; cmake/SlabfarmFuzz.cmake),
# where every library is compiled with the sanitizers. `fuzz_targets` builds them all;
# fuzz_seeds writes the seeds our own encoders make.
set(SLABFARM_FUZZ_TARGETS wire slab_result scene_bundle bundle_manifest job_toml job_settings_wire psd
                          scene_gltf scene_obj scene_assimp)
set(fuzz_libs_wire slabfarm_proto)
set(fuzz_libs_slab_result slabfarm_farm)
set(fuzz_libs_scene_bundle slabfarm_farm)
set(fuzz_libs_bundle_manifest slabfarm_farm)
set(fuzz_libs_job_toml slabfarm_settings)
set(fuzz_libs_job_settings_wire slabfarm_farm)
set(fuzz_libs_psd slabfarm_psd)
set(fuzz_libs_scene_gltf slabfarm_scene)
set(fuzz_libs_scene_obj slabfarm_scene)
set(fuzz_libs_scene_assimp slabfarm_scene)

add_custom_target(fuzz_targets)
foreach(target IN LISTS SLABFARM_FUZZ_TARGETS)
  add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE ${fuzz_libs_${target}})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  slabfarm_warnings(fuzz_${target})
  add_dependencies(fuzz_targets fuzz_${target})
endforeach()

add_executable(fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_seeds.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../proto/wire_samples.cpp)
target_link_libraries(fuzz_seeds PRIVATE slabfarm_farm)
slabfarm_warnings(fuzz_seeds)
