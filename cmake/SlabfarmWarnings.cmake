# slabfarm_warnings(TARGET): the project's warning set; errors when SLABFARM_WERROR is on.
function(slabfarm_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
  if(SLABFARM_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
