cmake_minimum_required(VERSION 3.22)
project(tlqr VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(TLQR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TLQR_BUILD_BENCH "Build the benchmark programs" ON)
option(TLQR_WERROR "Treat warnings on tlqr targets as errors" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(CycloneDDS REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# Warnings for our own targets only (generated IDL code is compiled without them).
add_library(tlqr_warnings INTERFACE)
target_compile_options(tlqr_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${TLQR_WERROR}>:-Werror>)

# Tests and benchmarks keep line tables only (-g1) in RelWithDebInfo: backtraces, sanitizer
# reports and gdb still give file and line, and they compile about a third faster and link
# objects an eighth the size (docs/benchmarks.md "Build"). The libraries and programs keep
# full debug information; a Debug build gives it to everything.
option(TLQR_TEST_FULL_DEBUG_INFO "Full debug information (-g) for tests and benchmarks in RelWithDebInfo" OFF)
macro(tlqr_test_debug_info)  # called first in tests/, bench/ and testkit/
  if(NOT TLQR_TEST_FULL_DEBUG_INFO)
    add_compile_options($<$<CONFIG:RelWithDebInfo>:-g1>)
  endif()
endmacro()

include(GNUInstallDirs)
include(cmake/TlqrLibrary.cmake)

# Layers, lowest first; each folder is one or more libraries that link only the ones below.
add_subdirectory(core)       # the planning engine (no DDS, no JSON)
add_subdirectory(io)         # JSON of requests and plans
add_subdirectory(runtime)    # process settings of the programs
add_subdirectory(idl)        # the DDS types (idlc)
add_subdirectory(transport)  # protocol rules and the DDS layer (never solves)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(python)     # the Python package tlqr (pybind11)
add_subdirectory(examples/c_client)  # option TLQR_BUILD_EXAMPLES (ON) inside
if(TLQR_BUILD_TESTS OR TLQR_BUILD_BENCH)
  add_subdirectory(testkit)  # what tests and benches share: requests, processes, load_gen
endif()
if(TLQR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(TLQR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(cmake/TlqrInstall.cmake)   # install(), export, find_package(tlqr)
include(cmake/TlqrPackage.cmake)   # cpack -G DEB
