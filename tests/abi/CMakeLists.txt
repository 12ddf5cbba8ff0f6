# The C side of the Multi-Layers API (core/shaderhost/include/ei/EILayers.h, docs/shader-api.md):
# the header must be C99 and a plug-in written in plain C must build against it alone.
# Both see only the ei/ folder (slabfarm_ei_api): a C file cannot reach the C++ headers.

# The flags of every C file here. -Werror always (not only with SLABFARM_WERROR): a warning here
# is the test failing.
set(SLABFARM_ABI_C_FLAGS -pedantic -Wall -Wextra -Wshadow -Wstrict-prototypes -Werror)

# c99_compile: every name of the API used from strict C99; an object library, nothing links it.
add_library(abi_c99_compile OBJECT c99_compile.c)
target_link_libraries(abi_c99_compile PRIVATE slabfarm_ei_api)
set_target_properties(abi_c99_compile PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                 C_EXTENSIONS OFF)
target_compile_options(abi_c99_compile PRIVATE ${SLABFARM_ABI_C_FLAGS})

# A test plug-in: a strict C99 MODULE named OUTPUT.so in lib/ (the folder the unit tests find
# through SLABFARM_TEST_SHADER_DIR). Hidden visibility by default, so the entry points are
# exported only through EILayers.h (EI_SHADER_EXPORT); it may use only libc (and libm) and what
# the host passes it (--no-undefined; pthread and nanosleep are in glibc itself).
function(slabfarm_test_plugin target source output)
  add_library(${target} MODULE ${source})
  target_link_libraries(${target} PRIVATE slabfarm_ei_api)
  set_target_properties(${target} PROPERTIES
    C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
    C_VISIBILITY_PRESET hidden
    PREFIX "" OUTPUT_NAME ${output})
  target_compile_options(${target} PRIVATE ${SLABFARM_ABI_C_FLAGS})
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
  target_link_libraries(${target} PRIVATE m)
  add_dependencies(slabfarm_unit_tests ${target})
endfunction()

# shader_in_c: a complete layer shader in C, loaded by the host's tests.
slabfarm_test_plugin(abi_shader_in_c shader_in_c.c shader_in_c)

# The plug-in exports exactly its four entry points (and nothing else of its own).
add_test(NAME abi_shader_exports
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} -DMODULE=$<TARGET_FILE:abi_shader_in_c>
                 "-DEXPECTED=EIShaderCleanup;EIShaderInformation;EIShaderInitLayers;EIShaderInitialize"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_exports.cmake)

# The loader's test plug-ins (tests/abi/test_shader.c, one variant each).
set(SLABFARM_TEST_SHADER_VARIANTS ok wrong_major no_init_layers flag_no_symbol unknown_feature
                                  init_fails init_layers_fails bad_data_type bad_parent info_fails)
foreach(variant IN LISTS SLABFARM_TEST_SHADER_VARIANTS)
  string(TOUPPER "${variant}" upper)
  slabfarm_test_plugin(abi_test_shader_${variant} test_shader.c test_shader_${variant})
  target_compile_definitions(abi_test_shader_${variant} PRIVATE TEST_VARIANT=TEST_${upper})
endforeach()

# proc_test_shader: the Proc phase's test plug-in (tests/unit/proc_layer_render_test.cpp).
slabfarm_test_plugin(abi_proc_test_shader proc_test_shader.c proc_test_shader)
# fill_test_shader: the render phase's probe plug-in (tests/unit/layer_fill_test.cpp).
slabfarm_test_plugin(abi_fill_test_shader fill_test_shader.c fill_test_shader)

target_compile_definitions(slabfarm_unit_tests PRIVATE
  "SLABFARM_TEST_SHADER_DIR=\"$<TARGET_FILE_DIR:abi_shader_in_c>\"")
