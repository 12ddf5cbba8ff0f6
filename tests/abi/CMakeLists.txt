# The C side of the Multi-Layers API (core/include/ei/EILayers.h, docs/shader-api.md):
# the header must be C99 and a plug-in written in plain C must build against it alone.
# Both include core/include only for the ei/ folder; a C file cannot use the C++ headers there.

# c99_compile: every name of the API used from strict C99; an object library, nothing links it.
add_library(abi_c99_compile OBJECT c99_compile.c)
target_include_directories(abi_c99_compile PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
set_target_properties(abi_c99_compile PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                 C_EXTENSIONS OFF)
# -Werror always (not only with SLABFARM_WERROR): a warning here is the test failing.
target_compile_options(abi_c99_compile PRIVATE -pedantic -Wall -Wextra -Wshadow
                                               -Wstrict-prototypes -Werror)

# shader_in_c: a complete layer shader in C, loaded by the host's tests. Hidden visibility by
# default, so the entry points are exported only through EILayers.h (EI_SHADER_EXPORT).
add_library(abi_shader_in_c MODULE shader_in_c.c)
target_include_directories(abi_shader_in_c PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
set_target_properties(abi_shader_in_c PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  C_VISIBILITY_PRESET hidden
  PREFIX "" OUTPUT_NAME shader_in_c)
target_compile_options(abi_shader_in_c PRIVATE -pedantic -Wall -Wextra -Wshadow
                                               -Wstrict-prototypes -Werror)
target_link_options(abi_shader_in_c PRIVATE -Wl,--no-undefined)

# The plug-in exports exactly its four entry points (and nothing else of its own).
add_test(NAME abi_shader_exports
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DMODULE=$<TARGET_FILE:abi_shader_in_c>
                 "-DEXPECTED=EIShaderCleanup;EIShaderInformation;EIShaderInitLayers;EIShaderInitialize"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)

# The loader's test plug-ins (tests/abi/test_shader.c, one variant each), beside shader_in_c in
# lib/; the unit tests find that folder through SLABFARM_TEST_SHADER_DIR.
set(SLABFARM_TEST_SHADER_VARIANTS ok wrong_major no_init_layers flag_no_symbol unknown_feature
                                  init_fails init_layers_fails bad_data_type bad_parent)
foreach(variant IN LISTS SLABFARM_TEST_SHADER_VARIANTS)
  string(TOUPPER "${variant}" upper)
  add_library(abi_test_shader_${variant} MODULE test_shader.c)
  target_include_directories(abi_test_shader_${variant} PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
  target_compile_definitions(abi_test_shader_${variant} PRIVATE TEST_VARIANT=TEST_${upper})
  set_target_properties(abi_test_shader_${variant} PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    C_VISIBILITY_PRESET hidden
    PREFIX "" OUTPUT_NAME test_shader_${variant})
  target_compile_options(abi_test_shader_${variant} PRIVATE -pedantic -Wall -Wextra -Wshadow
                                                            -Wstrict-prototypes -Werror)
  target_link_options(abi_test_shader_${variant} PRIVATE -Wl,--no-undefined)
  add_dependencies(slabfarm_unit_tests abi_test_shader_${variant})
endforeach()
add_dependencies(slabfarm_unit_tests abi_shader_in_c)
target_compile_definitions(slabfarm_unit_tests PRIVATE
  "SLABFARM_TEST_SHADER_DIR=\"$<TARGET_FILE_DIR:abi_shader_in_c>\"")

# proc_test_shader: the Proc phase's test plug-in (tests/abi/proc_test_shader.c, used by
# tests/unit/proc_layer_render_test.cpp), beside the others in SLABFARM_TEST_SHADER_DIR.
add_library(abi_proc_test_shader MODULE proc_test_shader.c)
target_include_directories(abi_proc_test_shader PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
set_target_properties(abi_proc_test_shader PROPERTIES
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
  C_VISIBILITY_PRESET hidden
  PREFIX "" OUTPUT_NAME proc_test_shader)
target_compile_options(abi_proc_test_shader PRIVATE -pedantic -Wall -Wextra -Wshadow
                                                    -Wstrict-prototypes -Werror)
target_link_options(abi_proc_test_shader PRIVATE -Wl,--no-undefined)
add_dependencies(slabfarm_unit_tests abi_proc_test_shader)
