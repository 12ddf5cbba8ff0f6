# shaders: the bundled layer shaders (docs/bundled-shaders.md), plain C99 plug-ins built from
# EILayers.h alone, into the host's built-in shader folder (SLABFARM_BUILTIN_SHADER_DIR,
# ${CMAKE_BINARY_DIR}/lib/shaders), where `--shader NAME` finds them.

# slabfarm_ei_api: the Multi-Layers C API and nothing else. core/shaderhost/include also holds
# C++ headers, so the include directory is a copy of just the ei/ folder: a shader that includes
# anything but <ei/EILayers.h> from the project fails to compile.
set(SLABFARM_EI_INCLUDE_DIR ${CMAKE_BINARY_DIR}/include-ei)
configure_file(${PROJECT_SOURCE_DIR}/core/shaderhost/include/ei/EILayers.h
               ${SLABFARM_EI_INCLUDE_DIR}/ei/EILayers.h COPYONLY)
add_library(slabfarm_ei_api INTERFACE)
target_include_directories(slabfarm_ei_api INTERFACE ${SLABFARM_EI_INCLUDE_DIR})

set(SLABFARM_BUNDLED_SHADERS standard depth glow idfile)
set(SLABFARM_BUNDLED_SHADERS ${SLABFARM_BUNDLED_SHADERS} PARENT_SCOPE)  # the install rules'
add_custom_target(slabfarm_shaders)
foreach(name IN LISTS SLABFARM_BUNDLED_SHADERS)
  add_library(shader_${name} MODULE ${name}.c)
  target_link_libraries(shader_${name} PRIVATE slabfarm_ei_api)
  # Hidden by default: only the entry points, marked by EILayers.h, are exported.
  set_target_properties(shader_${name} PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    C_VISIBILITY_PRESET hidden
    PREFIX "" OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/shaders)
  # -Werror always: the shaders are the API's examples, a warning in them is a defect.
  target_compile_options(shader_${name} PRIVATE -pedantic -Wall -Wextra -Wshadow
                                                -Wstrict-prototypes -Werror)
  # A plug-in uses only libc (and libm) and what the host passes it: no undefined symbols.
  target_link_options(shader_${name} PRIVATE -Wl,--no-undefined)
  add_dependencies(slabfarm_shaders shader_${name})
endforeach()
# glow's gaussian kernel uses exp/ceil/floor.
target_link_libraries(shader_glow PRIVATE m)

# Each shader exports exactly its entry points (tests/abi/check_exports.cmake).
set(exports_common "EIShaderCleanup;EIShaderInformation;EIShaderInitLayers;EIShaderInitialize")
set(exports_standard "${exports_common}")
set(exports_depth "${exports_common};EIShaderFillLayers")
set(exports_glow "${exports_common};EIShaderFillLayers;EIShaderSlabLayers;EIShaderProcLayers")
set(exports_idfile "${exports_common};EIShaderSlabLayers")
foreach(name IN LISTS SLABFARM_BUNDLED_SHADERS)
  add_test(NAME shader_${name}_exports
           COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DMODULE=$<TARGET_FILE:shader_${name}>
                   "-DEXPECTED=${exports_${name}}"
                   -P ${PROJECT_SOURCE_DIR}/tests/abi/check_exports.cmake)
endforeach()
