# Benchmarks: each prints ratios measured side by side in one run (`make bench`).

# bench_psd_write: writePsd against ImageMagick's /usr/bin/convert on a 16-layer 4096^2
# document (bench/psd_write.cpp). Needs the imagemagick package (scripts/setup installs it).
add_executable(bench_psd_write
  ${CMAKE_CURRENT_SOURCE_DIR}/psd_write.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/bench_layers.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/child_process.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/imagemagick_psd.cpp)
target_link_libraries(bench_psd_write PRIVATE slabfarm_psd CLI11::CLI11 Threads::Threads)
slabfarm_warnings(bench_psd_write)

# bench_render: Embree alone re-casting the rays of a render against the full render, scene B
# of docs/benchmarks.md "Reference measurements" at 1920x1080, S = 4 (bench/render.cpp). Uses the private Embree headers
# of core/render/src (embree_device.h) and Embree directly. Needs assimp-testmodels.
add_executable(bench_render
  ${CMAKE_CURRENT_SOURCE_DIR}/render.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/render_embree_cast.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/render_scene.cpp)
target_include_directories(bench_render PRIVATE ${CMAKE_SOURCE_DIR}/core/render/src)
target_link_libraries(bench_render PRIVATE slabfarm_scene slabfarm_settings slabfarm_render slabfarm_job embree
                                           CLI11::CLI11 Threads::Threads)
slabfarm_warnings(bench_render)

# bench_master_load: the master's load test at length (tests/master/load/, the scenario the
# load test runs short): simulated workers, status clients, the master's CPU time.
add_executable(bench_master_load ${CMAKE_CURRENT_SOURCE_DIR}/master_load.cpp)
target_link_libraries(bench_master_load PRIVATE slabfarm_master_load CLI11::CLI11 Threads::Threads)
slabfarm_warnings(bench_master_load)

# bench_status_client: status round trips over one connection (bench/farm/status_latency.py
# --status-client), without the `slabfarm status` process's start-up in every time.
add_executable(bench_status_client ${CMAKE_CURRENT_SOURCE_DIR}/status_client.cpp)
target_link_libraries(bench_status_client PRIVATE slabfarm_client CLI11::CLI11)
slabfarm_warnings(bench_status_client)
