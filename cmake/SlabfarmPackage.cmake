# `cpack -G DEB` in the build folder (docs/packaging.md "Debian package"): a .deb of what
# cmake/SlabfarmInstall.cmake installs, under /usr (so usr/bin/slabfarm, usr/lib/slabfarm/shaders,
# usr/lib/systemd/system/*.service with ExecStart=/usr/bin/slabfarm), its Depends computed by
# dpkg-shlibdeps from the binary's shared libraries (dpkg-dev, scripts/setup --test), binaries
# stripped. DESTDIR staging, so the install step sees the real prefix /usr and the units name
# /usr/bin/slabfarm rather than the staging folder.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME slabfarm)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "slabfarm maintainers <slabfarm@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "distributed slab renderer (EIAS Multi-Layers API): render, master and worker daemons")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)
set(CPACK_INSTALL_PREFIX /usr)  # the prefix the install step sees with DESTDIR staging
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# postinst's useradd.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "passwd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${PROJECT_SOURCE_DIR}/deploy/package/postinst)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
