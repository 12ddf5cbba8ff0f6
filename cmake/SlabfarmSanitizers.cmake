# SLABFARM_SANITIZE: one sanitizer for every target of the build (libraries, programs, tests,
# the C plug-ins), so that a whole process is instrumented. `make tsan` configures build-tsan/
# with SLABFARM_SANITIZE=thread (docs/testing.md). Empty (the default): no sanitizer.
# ThreadSanitizer wants the whole program instrumented; the Debian libraries we link (Embree,
# oneTBB, OpenImageIO, libzmq, ...) are not, and tests/tsan.supp says what that costs.
set(SLABFARM_SANITIZE "" CACHE STRING "Sanitizer for every target: empty or 'thread'")
set_property(CACHE SLABFARM_SANITIZE PROPERTY STRINGS "" thread)
if(SLABFARM_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread)
  add_link_options(-fsanitize=thread)
elseif(NOT SLABFARM_SANITIZE STREQUAL "")
  message(FATAL_ERROR "SLABFARM_SANITIZE='${SLABFARM_SANITIZE}': expected empty or 'thread'")
endif()
