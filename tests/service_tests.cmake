# Tests of the DDS layer, the server and the client, included from
# tests/CMakeLists.txt. Paths are absolute so that this file does not depend on the includer.
set(_svc ${CMAKE_CURRENT_LIST_DIR})
# DDS cases take their domains from the harness (tests/support/dds_domain.hpp): no locks.
tlqr_add_gtest(dds_test
  SOURCES ${_svc}/transport/dds/mapping_test.cpp ${_svc}/transport/dds/endpoint_test.cpp
          ${_svc}/transport/protocol/membership_test.cpp ${_svc}/transport/protocol/reply_fence_test.cpp
          ${_svc}/support/dds_domain_test.cpp
  LIBS tlqr_dds tlqr_process)
tlqr_add_gtest(ros2_mapping_test
  SOURCES ${_svc}/transport/ros2/mapping_test.cpp
  LIBS tlqr_ros2)
add_executable(plan_reader_child ${_svc}/transport/dds/plan_reader_child.cpp)
target_link_libraries(plan_reader_child PRIVATE tlqr_dds tlqr_warnings)
target_compile_definitions(dds_test PRIVATE TLQR_PLAN_READER_CHILD="$<TARGET_FILE:plan_reader_child>")
add_dependencies(dds_test plan_reader_child)
tlqr_add_gtest(server_test
  SOURCES ${_svc}/server/codec_test.cpp ${_svc}/server/request_cache_test.cpp
          ${_svc}/server/config_test.cpp ${_svc}/server/monitor_test.cpp
          ${_svc}/server/worker_pool_test.cpp
          ${_svc}/server/adaptive_poll_test.cpp
          ${_svc}/server/plan_store_test.cpp
          ${_svc}/server/intake_test.cpp
          ${_svc}/server/monitor_link_test.cpp
  LIBS tlqr_server_lib)
target_compile_definitions(server_test PRIVATE
  TLQR_SERVER_EXAMPLE_TOML="${_svc}/../server/tlqr_server.example.toml"
  TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>")
add_dependencies(server_test tlqr_server)
add_subdirectory(${_svc}/integration ${CMAKE_CURRENT_BINARY_DIR}/integration)
tlqr_add_gtest(client_test
  SOURCES ${_svc}/client/client_test.cpp ${_svc}/client/output_test.cpp
  LIBS tlqr_client_lib tlqr_dds nlohmann_json::nlohmann_json)
target_compile_definitions(client_test PRIVATE TLQR_CLIENT_EXE="$<TARGET_FILE:tlqr_client>")
add_dependencies(client_test tlqr_client)
# The run's trace and picture (client/plot.hpp, docs/trace.md): a server and tlqr_client
# processes, so labelled like the service suites.
add_executable(plot_test ${_svc}/client/plot_test.cpp)
target_include_directories(plot_test PRIVATE ${_svc} ${_svc}/support)
target_link_libraries(plot_test PRIVATE tlqr_client_lib tlqr_process tlqr_scenarios nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main tlqr_warnings)
gtest_discover_tests(plot_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS "integration;dds")
target_compile_definitions(plot_test PRIVATE
  TLQR_CLIENT_EXE="$<TARGET_FILE:tlqr_client>" TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>"
  TLQR_TEST_DATA="${_svc}/data" TLQR_DOCS_DIR="${_svc}/../docs")
add_dependencies(plot_test tlqr_client tlqr_server)
