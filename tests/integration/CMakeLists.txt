# Multi-process tests of the DDS service: each test starts its own tlqr_server on its own
# DDS domain (built-in loopback configuration) and stops it, even on failure.
add_executable(service_integration_test service_test.cpp)
target_link_libraries(service_integration_test PRIVATE tlqr_client_lib nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main tlqr_warnings)
target_include_directories(service_integration_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(service_integration_test PRIVATE
  TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>" TLQR_CLIENT_EXE="$<TARGET_FILE:tlqr_client>")
add_dependencies(service_integration_test tlqr_server tlqr_client)
gtest_discover_tests(service_integration_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS "integration;dds")

# Scale-out on loopback (issue 8): several servers in one domain, routing and takeover.
add_executable(scaleout_integration_test scaleout_test.cpp)
target_link_libraries(scaleout_integration_test PRIVATE tlqr_client_lib GTest::gtest GTest::gtest_main tlqr_warnings)
target_include_directories(scaleout_integration_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(scaleout_integration_test PRIVATE
  TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>" TLQR_CLIENT_EXE="$<TARGET_FILE:tlqr_client>")
add_dependencies(scaleout_integration_test tlqr_server tlqr_client)
gtest_discover_tests(scaleout_integration_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS "integration;dds;scaleout")
