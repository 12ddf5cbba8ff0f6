# What `cmake --install build --prefix P` installs (docs/packaging.md "Install"): the binary,
# the bundled shaders where the binary finds them (P/${SLABFARM_INSTALL_SHADER_DIR}, relative
# to the binary's folder: core/shaderhost's built-in folder), the shader API header, the docs
# with the example configuration files, and the systemd units generated for P. Test binaries
# and benches are never installed. Included after every add_subdirectory (it names their
# targets).
install(TARGETS slabfarm RUNTIME DESTINATION bin)
foreach(name IN LISTS SLABFARM_BUNDLED_SHADERS)
  install(TARGETS shader_${name} LIBRARY DESTINATION ${SLABFARM_INSTALL_SHADER_DIR})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/core/shaderhost/include/ei/EILayers.h DESTINATION include/ei)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION share/doc/slabfarm)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION share/doc/slabfarm)
install(FILES ${PROJECT_SOURCE_DIR}/deploy/README.md ${PROJECT_SOURCE_DIR}/deploy/master.conf
              ${PROJECT_SOURCE_DIR}/deploy/worker.conf
        DESTINATION share/doc/slabfarm/deploy)
install(SCRIPT ${PROJECT_SOURCE_DIR}/cmake/SlabfarmInstallUnits.cmake)
