# slabfarm_warnings(TARGET): the project's warning set; errors when SLABFARM_WERROR is on.
function(slabfarm_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  if(SLABFARM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
    # GCC 12 at -O3 reports std::string concatenation inside libstdc++ as overlapping memcpy
    # (GCC bug 105329, a false positive); kept as a warning so Release builds with -Werror work.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-error=restrict)
    endif()
  endif()
endfunction()
