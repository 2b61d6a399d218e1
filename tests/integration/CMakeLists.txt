# Multi-process tests of the DDS service: each test starts its own tlqr_server on its own
# DDS domain (built-in loopback configuration) and stops it, even on failure.
add_executable(service_integration_test service_test.cpp)
target_link_libraries(service_integration_test PRIVATE tlqr_client_lib tlqr_process tlqr_scenarios nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main tlqr_warnings)
target_include_directories(service_integration_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(service_integration_test PRIVATE
  TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>" TLQR_CLIENT_EXE="$<TARGET_FILE:tlqr_client>")
add_dependencies(service_integration_test tlqr_server tlqr_client)
gtest_discover_tests(service_integration_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS "integration;dds")

# Scale-out on loopback: several servers in one domain, routing and takeover.
add_executable(scaleout_integration_test scaleout_test.cpp)
target_link_libraries(scaleout_integration_test PRIVATE tlqr_client_lib tlqr_harness tlqr_process tlqr_scenarios GTest::gtest GTest::gtest_main tlqr_warnings)
target_include_directories(scaleout_integration_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(scaleout_integration_test PRIVATE
  TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>" TLQR_CLIENT_EXE="$<TARGET_FILE:tlqr_client>")
add_dependencies(scaleout_integration_test tlqr_server tlqr_client)
gtest_discover_tests(scaleout_integration_test DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 120 LABELS "integration;dds;scaleout")

# The plain C client (examples/c_client) against a real server: its cost equals
# `tlqr_client solve`'s; invalid requests and a missing server give their exit codes.
if(TARGET tlqr_c_client)
  add_test(NAME integration.c_client
    COMMAND ${TLQR_WITH_DOMAINS} --count 2 bash ${CMAKE_CURRENT_SOURCE_DIR}/c_client_test.sh
            --server $<TARGET_FILE:tlqr_server> --client $<TARGET_FILE:tlqr_client>
            --c-client $<TARGET_FILE:tlqr_c_client>
            --config ${PROJECT_SOURCE_DIR}/tools/cyclonedds-loopback.xml
            --domain @DOMAIN@ --empty-domain @DOMAIN2@ --request ${PROJECT_SOURCE_DIR}/examples/paper.json
            --log-dir ${CMAKE_CURRENT_BINARY_DIR}/logs/c_client)
  set_tests_properties(integration.c_client PROPERTIES LABELS "integration;dds" TIMEOUT 180)
endif()
