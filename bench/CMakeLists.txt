# Benchmarks: each prints ratios measured side by side in one run (`make bench`).

# bench_psd_write: writePsd against ImageMagick's /usr/bin/convert on a 16-layer 4096^2
# document (bench/psd_write.cpp). Needs the imagemagick package (scripts/setup installs it).
add_executable(bench_psd_write
  ${CMAKE_CURRENT_SOURCE_DIR}/psd_write.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_layers.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/child_process.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/imagemagick_psd.cpp)
target_link_libraries(bench_psd_write PRIVATE slabfarm_core CLI11::CLI11 Threads::Threads)
slabfarm_warnings(bench_psd_write)
