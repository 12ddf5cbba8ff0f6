# Run by `cmake --install` (install(SCRIPT), cmake/SlabfarmInstall.cmake): writes the systemd
# units from deploy/*.service.in into PREFIX/lib/systemd/system with ExecStart naming
# PREFIX/bin/slabfarm. It runs at install time because the prefix is only known then
# (`cmake --install build --prefix P`, or cpack's /usr); DESTDIR (cpack's staging folder) is
# prepended to where the file goes, never to the path it names.
set(SLABFARM_BINARY "${CMAKE_INSTALL_PREFIX}/bin/slabfarm")
set(units_dir "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}/lib/systemd/system")
foreach(unit slabfarm-master.service slabfarm-worker.service)
  message(STATUS "Installing: ${units_dir}/${unit}")
  configure_file("${CMAKE_CURRENT_LIST_DIR}/../deploy/${unit}.in" "${units_dir}/${unit}" @ONLY)
endforeach()
