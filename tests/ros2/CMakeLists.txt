# The ROS 2 door on the wire (docs/ros2.md, "What was verified"): Foxglove's ROS 2 CDR
# (de)serializer (npm, pinned in package.json and package-lock.json) against the server's
# raw samples. The packages are installed from the lock file into the build tree by the
# fixture test ros2.npm_ci (npm ci: the npm registry only), and found through NODE_PATH.
find_program(TLQR_NODE node)
find_program(TLQR_NPM npm)
if(NOT TLQR_NODE OR NOT TLQR_NPM)
  message(STATUS "tests/ros2: node or npm not found; the ROS 2 wire tests are left out "
                 "(tools/install-deps.sh --with-tests installs nodejs)")
  return()
endif()

set(npm_dir ${CMAKE_CURRENT_BINARY_DIR}/npm)
configure_file(package.json ${npm_dir}/package.json COPYONLY)
configure_file(package-lock.json ${npm_dir}/package-lock.json COPYONLY)
add_test(NAME ros2.npm_ci
  COMMAND ${TLQR_NPM} ci --no-audit --no-fund --prefix ${npm_dir})
set_tests_properties(ros2.npm_ci PROPERTIES FIXTURES_SETUP ros2_npm LABELS "ros2" TIMEOUT 300)

add_executable(ros2_wire_test ros2_wire_test.cpp)
target_link_libraries(ros2_wire_test PRIVATE tlqr_client_lib tlqr_ros2_idl tlqr_process tlqr_scenarios
                      nlohmann_json::nlohmann_json GTest::gtest GTest::gtest_main tlqr_warnings)
target_include_directories(ros2_wire_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(ros2_wire_test PRIVATE
  TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>" TLQR_NODE_EXE="${TLQR_NODE}"
  TLQR_WIRE_JS="${CMAKE_CURRENT_SOURCE_DIR}/wire.js")
add_dependencies(ros2_wire_test tlqr_server)
gtest_discover_tests(ros2_wire_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 FIXTURES_REQUIRED ros2_npm
                                ENVIRONMENT "NODE_PATH=${npm_dir}/node_modules" LABELS "ros2;dds")
