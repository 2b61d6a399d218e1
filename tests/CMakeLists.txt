tlqr_test_debug_info()  # line tables only (CMakeLists.txt)
find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per library folder, mirroring the tree.
# LOCK: a ctest resource the cases of this binary hold one at a time (one they share). Not
# for DDS domains: a test takes its own from tests/support/dds_domain.hpp.
function(tlqr_add_gtest name)
  cmake_parse_arguments(ARG "" "LOCK" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/support)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} tlqr_scenarios GTest::gtest GTest::gtest_main tlqr_warnings)
  if(ARG_LOCK)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 RESOURCE_LOCK ${ARG_LOCK})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endfunction()

# Shell and program tests that start DDS processes run under tlqr_test_domain, which takes
# free domains of the same flock pool as tests/support/dds_domain.hpp for the test's life and
# puts them where the command says @DOMAIN@ (@DOMAIN2@, ...): no hand-numbered domains.
#   add_test(NAME x COMMAND ${TLQR_WITH_DOMAINS} --count 2 bash x.sh --domain @DOMAIN@ ...)
add_executable(tlqr_test_domain support/tlqr_test_domain.cpp)
target_include_directories(tlqr_test_domain PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(tlqr_test_domain PRIVATE tlqr_warnings)
set(TLQR_WITH_DOMAINS $<TARGET_FILE:tlqr_test_domain>)

tlqr_add_gtest(types_test
  SOURCES core/types/validate_test.cpp
          core/types/matrix_sequence_test.cpp
  LIBS tlqr_core)
tlqr_add_gtest(models_test
  SOURCES core/models/model_test.cpp
  LIBS tlqr_core)
tlqr_add_gtest(lqr_test
  SOURCES core/lqr/tvlqr_test.cpp
  LIBS tlqr_core)
tlqr_add_gtest(problem_test
  SOURCES core/problem/angle_cost_test.cpp
  LIBS tlqr_core)
tlqr_add_gtest(optimizer_test
  SOURCES core/optimizer/ipopt_optimizer_test.cpp
          core/optimizer/initial_guess_test.cpp
  LIBS tlqr_core)
tlqr_add_gtest(planner_test
  SOURCES core/planner/planner_test.cpp
          core/planner/vehicles_test.cpp
  LIBS tlqr_core tlqr_json)
find_library(TLQR_TEST_GINAC ginac REQUIRED)  # the oracle of expression_build_test
find_library(TLQR_TEST_CLN cln REQUIRED)
tlqr_add_gtest(expr_test
  SOURCES core/expr/expression_model_test.cpp
          core/expr/expression_build_test.cpp
  LIBS tlqr_core tlqr_expr tlqr_json ${TLQR_TEST_GINAC} ${TLQR_TEST_CLN})
tlqr_add_gtest(sim_test
  SOURCES core/sim/simulator_test.cpp
  LIBS tlqr_core)
tlqr_add_gtest(runtime_test
  SOURCES runtime/heap_test.cpp
          runtime/priority_test.cpp
  LIBS tlqr_runtime)
tlqr_add_gtest(io_test
  SOURCES io/json_io_test.cpp
          io/plan_json_test.cpp
          io/docs_coverage_test.cpp
  LIBS tlqr_json)
target_compile_definitions(io_test PRIVATE TLQR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples"
                                           TLQR_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

# --- riccati backend ---
tlqr_add_gtest(riccati_test
  SOURCES core/optimizer/riccati_optimizer_test.cpp
  LIBS tlqr_core)

# --- DDS layer, service and client ---
include(${CMAKE_CURRENT_SOURCE_DIR}/service_tests.cmake)

# --- the programs' command line (docs/cli.md) ---
include(${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake)

# --- containers and network-namespace hosts ---
add_subdirectory(netns)        # root; tests/netns/netns.sh hosts, label netns
add_subdirectory(containers)   # root; docker/compose.yaml for real, labels containers;slow

# --- the ROS 2 door on the wire, decoded by Foxglove's ROS 2 CDR (docs/ros2.md) ---
add_subdirectory(ros2)

# --- reliability and security ---
add_subdirectory(reliability)

# --- the layers: forbidden includes fail (docs/development.md) ---
add_subdirectory(layers)

# --- the installed package used from outside: find_package(tlqr) (docs/development.md) ---
add_subdirectory(install)

# --- evaluation: Fig. 3 sweep, Theorem 1, tube, replan rule ---
tlqr_add_gtest(eval_test
  SOURCES core/replan/replan_rule_test.cpp
          core/eval/sweep_test.cpp
  LIBS tlqr_eval)

# --- examples/: every request solves through tlqr_client, its plan checked independently.
# The test lists the folder when it runs. ---
add_executable(examples_test examples/examples_test.cpp)
target_include_directories(examples_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(examples_test PRIVATE tlqr_core tlqr_json GTest::gtest GTest::gtest_main
                      tlqr_warnings)
target_compile_definitions(examples_test PRIVATE
  TLQR_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples" TLQR_CLIENT_EXE="$<TARGET_FILE:tlqr_client>")
add_dependencies(examples_test tlqr_client)
gtest_discover_tests(examples_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS examples)

# Smoke tests of bench/fleet_bench (ctest -L bench): 20 robots for 3 s in each mode, so that
# the benchmark cannot rot.
if(TARGET fleet_bench)
  foreach(mode mpc report)
    add_test(NAME bench.fleet_smoke_${mode}
             COMMAND ${CMAKE_COMMAND} -DFLEET_BENCH=$<TARGET_FILE:fleet_bench> -DMODE=${mode} -DROBOTS=20
                     -DSECONDS=3 -P ${CMAKE_CURRENT_SOURCE_DIR}/bench/fleet_smoke.cmake)
    set_tests_properties(bench.fleet_smoke_${mode} PROPERTIES LABELS "bench;dds" TIMEOUT 300)
  endforeach()
endif()

# --- the Python package (python/, docs/python.md): pytest, label python ---
add_subdirectory(python)
