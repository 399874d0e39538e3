# The Debian package (README.md, "A Debian package"): in the build folder,
#   cpack -G DEB        ->  gibbsflock_<version>_<arch>.deb
# holding what `cmake --install` installs under /usr: the command, its libraries and plugins, the
# headers and the CMake package (find_package(gibbsflock)), the test kit when it was built, the
# scenes and presets. The libraries' Debian dependencies come from dpkg-shlibdeps (dpkg-dev); the
# headers' (Eigen) are declared below. Installed binaries find their libraries, plugins and presets
# relative to themselves, so the package works under any root (tests/host/debian_package.sh).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME gibbsflock)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "gibbsflock developers <dev@gibbsflock.invalid>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "multi-robot flocking in congested places: GRF predictive control, baselines, plugin SDK and test kit")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # gibbsflock_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# The package's own libraries, for dpkg-shlibdeps (they are not in any other package).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS ${CMAKE_BINARY_DIR}/lib ${GIBBSFLOCK_PLUGIN_BUILD_DIR})
# What the installed headers and CMake package need to build a plugin against it.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libeigen3-dev (>= 3.4)")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "cmake (>= 3.22), g++, libgtest-dev, python3-matplotlib")
include(CPack)
