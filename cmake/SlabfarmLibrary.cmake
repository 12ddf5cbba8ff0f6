# slabfarm_library(NAME [USES lib...] [PUBLIC_LIBS target...] [PRIVATE_LIBS target...])
#
# One subsystem library, slabfarm_NAME, from the folder that calls it: include/ is its public
# header folder (PUBLIC), src/ its sources and private headers. USES names the project's
# libraries it may use, by short name (base, psd, ...), and nothing else: they are its only
# project links (PUBLIC, since their types appear in its headers), and the folder's own
# CMakeLists.txt header comment lists the same names on its "May use:" line. The test
# `architecture_deps` fails when an #include reaches a library that USES does not name, or when
# the comment and USES disagree (tests/architecture/test_library_deps.py).
function(slabfarm_library name)
  cmake_parse_arguments(ARG "" "" "USES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  set(target slabfarm_${name})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  add_library(${target} STATIC ${sources})
  target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  foreach(dep IN LISTS ARG_USES)
    target_link_libraries(${target} PUBLIC slabfarm_${dep})
  endforeach()
  if(ARG_PUBLIC_LIBS)
    target_link_libraries(${target} PUBLIC ${ARG_PUBLIC_LIBS})
  endif()
  if(ARG_PRIVATE_LIBS)
    target_link_libraries(${target} PRIVATE ${ARG_PRIVATE_LIBS})
  endif()
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  slabfarm_warnings(${target})
endfunction()
