# libFuzzer target over ParseRequest + ValidateRequest.
#
# libFuzzer needs clang, the main build may use g++: so the main build configures this same
# source tree a second time, with clang and the sanitizers, in <build>/tests/fuzz/clang
# (ExternalProject), and builds only the target `fuzz_request` there. With no clang++ the
# fuzz test is not registered (a message says so). tools/install-deps.sh lists clang and
# libclang-rt-14-dev among the test packages.
if(TLQR_FUZZ_BUILD)
  # Inside the clang configuration.
  add_executable(fuzz_request fuzz_request.cpp)
  target_link_libraries(fuzz_request PRIVATE tlqr_json tlqr_core)
  target_link_options(fuzz_request PRIVATE -fsanitize=fuzzer,address,undefined)
  add_executable(fuzz_expression fuzz_expression.cpp)
  target_link_libraries(fuzz_expression PRIVATE tlqr_expr)
  target_link_options(fuzz_expression PRIVATE -fsanitize=fuzzer,address,undefined)
  return()
endif()

option(TLQR_BUILD_FUZZ "Also build the clang + sanitizer fuzz configuration (tests/fuzz); CI turns it on" OFF)
if(NOT TLQR_BUILD_FUZZ)
  message(STATUS "tests/fuzz: TLQR_BUILD_FUZZ=OFF, the fuzz test is left out")
  return()
endif()
find_program(TLQR_CLANGXX NAMES clang++ clang++-14)
find_program(TLQR_CLANG NAMES clang clang-14)
if(NOT TLQR_CLANGXX OR NOT TLQR_CLANG)
  message(STATUS "tests/fuzz: no clang++, the fuzz test is left out (tools/install-deps.sh installs it)")
  return()
endif()

include(ExternalProject)
set(fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/clang)
set(fuzz_flags "-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g")
ExternalProject_Add(tlqr_fuzz_build
  SOURCE_DIR ${PROJECT_SOURCE_DIR}
  BINARY_DIR ${fuzz_bin}
  CMAKE_ARGS -DCMAKE_C_COMPILER=${TLQR_CLANG} -DCMAKE_CXX_COMPILER=${TLQR_CLANGXX}
             -DCMAKE_BUILD_TYPE=RelWithDebInfo
             -DCMAKE_C_FLAGS=${fuzz_flags} -DCMAKE_CXX_FLAGS=${fuzz_flags}
             -DTLQR_FUZZ_BUILD=ON -DTLQR_BUILD_BENCH=OFF -DTLQR_BUILD_TESTS=ON
  BUILD_COMMAND ${CMAKE_COMMAND} --build ${fuzz_bin} --target fuzz_request fuzz_expression
  INSTALL_COMMAND ""
  BUILD_ALWAYS ON
  USES_TERMINAL_BUILD ON)

set(TLQR_FUZZ_SECONDS 60 CACHE STRING "fuzz.request: libFuzzer -max_total_time")
add_test(NAME fuzz.request
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fuzz_bin}/tests/fuzz/fuzz_request
          ${CMAKE_CURRENT_SOURCE_DIR}/corpus ${CMAKE_CURRENT_SOURCE_DIR}/json.dict
          ${TLQR_FUZZ_SECONDS} ${CMAKE_CURRENT_BINARY_DIR}/run 120)
set_tests_properties(fuzz.request PROPERTIES
  LABELS "reliability;fuzz;slow" TIMEOUT 420)
# The expressions of a model defined in the request (docs/models.md). In both fuzzers a unit
# may take 120 s: an rk4 model at the size limit compiles in a few seconds, a dozen times
# that under the sanitizers (GiNaC's differentiation with ASan's allocator); a hang is still
# one.
add_test(NAME fuzz.expression
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fuzz_bin}/tests/fuzz/fuzz_expression
          ${CMAKE_CURRENT_SOURCE_DIR}/expression_corpus ${CMAKE_CURRENT_SOURCE_DIR}/expression.dict
          ${TLQR_FUZZ_SECONDS} ${CMAKE_CURRENT_BINARY_DIR}/run_expression 120)
set_tests_properties(fuzz.expression PROPERTIES
  LABELS "reliability;fuzz;slow" TIMEOUT 420)
