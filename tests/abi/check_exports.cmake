# check_exports.cmake: fails unless MODULE's defined dynamic function symbols are EXPECTED.
# cmake -DNM=nm -DMODULE=x.so -DEXPECTED="a;b" -P check_exports.cmake
execute_process(COMMAND ${NM} -D --defined-only ${MODULE}
                OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} -D ${MODULE} failed (${rc})")
endif()
string(REGEX MATCHALL "[^\n]+" lines "${out}")
set(functions "")
foreach(line IN LISTS lines)
  # "0000000000001139 T EIShaderInformation": text (code) symbols only; the linker's own
  # (_init, _fini) are not the shader's.
  if(line MATCHES "^[0-9a-fA-F]+ [Tt] ([^ ]+)$")
    set(name "${CMAKE_MATCH_1}")
    if(NOT name MATCHES "^_(init|fini)$")
      list(APPEND functions "${name}")
    endif()
  endif()
endforeach()
list(SORT functions)
set(expected ${EXPECTED})
list(SORT expected)
if(NOT functions STREQUAL expected)
  message(FATAL_ERROR "${MODULE}: exports [${functions}], expected [${expected}]")
endif()
message(STATUS "${MODULE}: exports [${functions}]")
