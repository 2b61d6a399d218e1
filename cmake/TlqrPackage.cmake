# Debian packages (docs/development.md "Installing and packaging"): `cpack -G DEB` in the
# build folder makes two, from the install components of cmake/TlqrInstall.cmake:
#   tlqr      the programs and share/tlqr; Depends from dpkg-shlibdeps (Cyclone DDS, Ipopt,
#             spdlog, ...) plus gnuplot for the plots of `tlqr_client evaluate`
#   tlqr-dev  headers, static libraries, the CMake package; Depends on tlqr and the -dev
#             packages that find_package(tlqr) looks for
#   python3-tlqr  the Python package tlqr (docs/python.md); Depends from dpkg-shlibdeps plus
#             python3 and python3-numpy
set(CPACK_PACKAGE_NAME tlqr)
set(CPACK_PACKAGE_VENDOR tlqr)
set(CPACK_PACKAGE_CONTACT "tlqr maintainers" CACHE STRING "Maintainer field of the packages")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "T-LQR motion planning (trajectory optimization + time-varying LQR) over Cyclone DDS")
set(CPACK_PACKAGE_DESCRIPTION
    "tlqr plans motions for mobile robots with T-LQR: a nominal trajectory from a trajectory\
 optimization and a time-varying LQR gain schedule that tracks it. tlqr_server serves plans\
 and replans over Eclipse Cyclone DDS; tlqr_client plans offline, requests plans, runs them\
 on a simulated noisy robot and evaluates them.")
set(CPACK_GENERATOR DEB)
set(CPACK_STRIP_FILES ON)   # the programs (install never strips static libraries)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL programs dev python)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SECTION science)

set(CPACK_DEBIAN_PROGRAMS_PACKAGE_NAME tlqr)
set(CPACK_DEBIAN_PROGRAMS_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PROGRAMS_PACKAGE_DEPENDS "gnuplot-nox | gnuplot")

set(CPACK_DEBIAN_DEV_PACKAGE_NAME tlqr-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS
    "tlqr (= ${PROJECT_VERSION}-1), libeigen3-dev, cyclonedds-dev, coinor-libipopt-dev, pkg-config, nlohmann-json3-dev, libspdlog-dev, libtomlplusplus-dev, libcli11-dev")

set(CPACK_DEBIAN_PYTHON_PACKAGE_NAME python3-tlqr)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SECTION python)
set(CPACK_DEBIAN_PYTHON_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PYTHON_PACKAGE_DEPENDS "python3 (>= 3.11), python3-numpy")

include(CPack)
cpack_add_component(programs DISPLAY_NAME "tlqr_server and tlqr_client")
cpack_add_component(dev DISPLAY_NAME "headers, static libraries, CMake package" DEPENDS programs)
cpack_add_component(python DISPLAY_NAME "the Python package tlqr")
