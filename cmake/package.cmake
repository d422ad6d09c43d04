# CPack: `cpack -G DEB` (or `cmake --build build --target package`) builds wncs_<version>_<arch>.deb with
# everything `cmake --install` installs: the program, its completion and man page, docs, examples, and
# the libraries, headers, CMake package and pkg-config file for other projects.
# Depends: computed by dpkg-shlibdeps from the binary (the Debian runtime libraries it links to).
# Recommends: what the commands call at run time (gnuplot for --plot, the AVR toolchain for codegen --check /
# --report) and the -dev packages find_package(wncs) needs.
set(CPACK_PACKAGE_NAME wncs)
set(CPACK_PACKAGE_VENDOR "wncs")
set(CPACK_PACKAGE_CONTACT "wncs maintainers <wncs@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "design control loops that run over a wireless network with random delay")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS
    "gnuplot-nox, gcc-avr, avr-libc, binutils-avr, libeigen3-dev, libfmt-dev, libnlopt-cxx-dev, nlohmann-json3-dev, libtomlplusplus-dev, libsuitesparse-dev, libsdp-dev, pkg-config")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "arduino-mk, arduino-core-avr, simavr, gcc-arm-none-eabi")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "From a motor's logged data to firmware: time-delay stability analysis (critical delay, rightmost roots),\nrational delay approximations, exact discretization of the Smith predictor, identification,\nMonte Carlo simulation of the networked loop, and Arduino firmware generation.")
set(CPACK_PACKAGE_DESCRIPTION "${CPACK_DEBIAN_PACKAGE_DESCRIPTION}")
set(CPACK_STRIP_FILES ON)
include(CPack)
