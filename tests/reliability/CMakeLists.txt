# Reliability and security: the fuzz target, hostile input over DDS, overload,
# faults and DDS Security. Every test that starts a server stops it by pid (trap), runs
# under tlqr_test_domain (its DDS domains come from the test pool of
# tests/support/dds_domain.hpp, held for the test's life) and uses the shared loopback config
# or a namespace config it writes. Long ones carry the labels "reliability;slow".
add_subdirectory(${PROJECT_SOURCE_DIR}/tests/fuzz ${CMAKE_BINARY_DIR}/tests/fuzz)
if(TLQR_FUZZ_BUILD)
  return()  # the clang configuration builds only the fuzz target
endif()

# What the DDS tests share (child processes by pid, the reference request, a plan spy) is
# the harness library of testkit/.

set(rel_config ${CMAKE_CURRENT_SOURCE_DIR}/cyclonedds-loopback.xml)
set(rel_logs ${CMAKE_CURRENT_BINARY_DIR}/logs)
file(MAKE_DIRECTORY ${rel_logs})

# Hostile input over DDS: one ctest test (one server for the whole suite).
add_executable(hostile_test hostile_test.cpp)
target_link_libraries(hostile_test PRIVATE tlqr_harness GTest::gtest tlqr_warnings)
target_include_directories(hostile_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_test(NAME reliability.hostile_input COMMAND ${TLQR_WITH_DOMAINS} $<TARGET_FILE:hostile_test>)
set_tests_properties(reliability.hostile_input PROPERTIES
  LABELS reliability TIMEOUT 300
  ENVIRONMENT "TLQR_SERVER=$<TARGET_FILE:tlqr_server>;TLQR_DDS_CONFIG=${rel_config};TLQR_LOG_DIR=${rel_logs}")

# The load generator is testkit/'s load_gen.

# DDS Security: PKI made at test time (tools/security/make-pki.sh), a secured server, probes.
add_executable(rel_probe probe.cpp)
target_link_libraries(rel_probe PRIVATE tlqr_harness tlqr_json CLI11::CLI11 tlqr_warnings)
add_test(NAME reliability.security
  COMMAND ${TLQR_WITH_DOMAINS} --count 3 bash ${CMAKE_CURRENT_SOURCE_DIR}/security_test.sh
          --server $<TARGET_FILE:tlqr_server> --client $<TARGET_FILE:tlqr_client>
          --probe $<TARGET_FILE:rel_probe> --load-gen $<TARGET_FILE:load_gen>
          --make-pki ${PROJECT_SOURCE_DIR}/tools/security/make-pki.sh
          --plain-config ${rel_config} --domain @DOMAIN@ --bench-domains @DOMAIN2@,@DOMAIN3@ --log-dir ${rel_logs}/security)
set_tests_properties(reliability.security PROPERTIES LABELS "reliability;security" TIMEOUT 300)

# Faults on loopback: server SIGKILL + restart while clients wait; a worker killed mid-solve.
add_test(NAME reliability.faults_process
  COMMAND ${TLQR_WITH_DOMAINS} bash ${CMAKE_CURRENT_SOURCE_DIR}/faults_process_test.sh
          --server $<TARGET_FILE:tlqr_server> --probe $<TARGET_FILE:rel_probe>
          --config ${rel_config} --domain @DOMAIN@ --log-dir ${rel_logs}/faults_process)
set_tests_properties(reliability.faults_process PROPERTIES LABELS "reliability;slow" TIMEOUT 300)

# Faults on namespace hosts (root; skipped without): cable pulled and plugged, 20 % loss.
add_test(NAME reliability.faults_netns
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults_netns_test.sh
          --server $<TARGET_FILE:tlqr_server> --client $<TARGET_FILE:tlqr_client>
          --probe $<TARGET_FILE:rel_probe> --log-dir ${rel_logs}/faults_netns)
set_tests_properties(reliability.faults_netns PROPERTIES
  LABELS "reliability;slow;netns" TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# Overload: capacity, a soak well above it, normal service afterwards.
set(TLQR_SOAK_S 150 CACHE STRING "reliability.load_soak: soak duration in seconds")
add_test(NAME reliability.load_soak
  COMMAND ${TLQR_WITH_DOMAINS} bash ${CMAKE_CURRENT_SOURCE_DIR}/load_test.sh
          --server $<TARGET_FILE:tlqr_server> --load-gen $<TARGET_FILE:load_gen>
          --config ${rel_config} --domain @DOMAIN@ --log-dir ${rel_logs}/load
          --request ${CMAKE_CURRENT_SOURCE_DIR}/soak-request.json)
set_tests_properties(reliability.load_soak PROPERTIES
  LABELS "reliability;slow" TIMEOUT 600 RUN_SERIAL TRUE ENVIRONMENT "TLQR_SOAK_S=${TLQR_SOAK_S}")

# Replies under 20 % packet loss with many requests in flight per client (Cyclone's own
# transmit loss on loopback: no root needed).
add_test(NAME reliability.burst_loss
  COMMAND ${TLQR_WITH_DOMAINS} bash ${CMAKE_CURRENT_SOURCE_DIR}/burst_loss_test.sh
          --server $<TARGET_FILE:tlqr_server> --load-gen $<TARGET_FILE:load_gen>
          --config ${rel_config} --domain @DOMAIN@ --log-dir ${rel_logs}/burst_loss
          --request ${CMAKE_CURRENT_SOURCE_DIR}/load-request.json)
set_tests_properties(reliability.burst_loss PROPERTIES LABELS reliability TIMEOUT 120)

# The raw-wire hostile suite: a foreign integrator's view, with only the Cyclone C API and the
# idlc-generated types (no client library, no JSON, no mapping code). Its server runs on a
# domain of the test pool (tests/support/dds_domain.hpp).
add_executable(raw_wire_test raw_wire_test.cpp)
target_include_directories(raw_wire_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(raw_wire_test PRIVATE tlqr_idl tlqr_process GTest::gtest tlqr_warnings)
add_test(NAME reliability.raw_wire COMMAND raw_wire_test)
set_tests_properties(reliability.raw_wire PROPERTIES
  LABELS reliability TIMEOUT 600
  ENVIRONMENT "TLQR_SERVER=$<TARGET_FILE:tlqr_server>;TLQR_DDS_CONFIG=${rel_config};TLQR_LOG_DIR=${rel_logs}")

# Cyclone 0.10.2: dds_set_status_mask on a reader whose listener is taking samples hangs;
# the DDS layer's waits for matches no longer call it (status_mask_lock.cpp).
add_executable(status_mask_lock status_mask_lock.cpp)
target_link_libraries(status_mask_lock PRIVATE tlqr_dds tlqr_warnings)
add_test(NAME reliability.status_mask_lock COMMAND ${TLQR_WITH_DOMAINS} $<TARGET_FILE:status_mask_lock>)
add_test(NAME reliability.status_mask_lock_cyclone
         COMMAND ${TLQR_WITH_DOMAINS} $<TARGET_FILE:status_mask_lock> --raw)
# The second one shows the hang in Cyclone itself: it passes while the hang reproduces.
set_tests_properties(reliability.status_mask_lock_cyclone PROPERTIES WILL_FAIL TRUE)
set_tests_properties(reliability.status_mask_lock reliability.status_mask_lock_cyclone PROPERTIES
                     LABELS "reliability;dds" TIMEOUT 60)

# Replies to a client whose plan reader the server's writer matches only after the requests
# came (what lost the first replies of reliability.burst_loss): all of them arrive.
add_executable(late_plan_reader late_plan_reader.cpp)
target_link_libraries(late_plan_reader PRIVATE tlqr_harness tlqr_scenarios tlqr_warnings)
target_include_directories(late_plan_reader PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_test(NAME reliability.late_plan_reader COMMAND ${TLQR_WITH_DOMAINS} $<TARGET_FILE:late_plan_reader>)
set_tests_properties(reliability.late_plan_reader PROPERTIES LABELS reliability TIMEOUT 120
  ENVIRONMENT "TLQR_SERVER=$<TARGET_FILE:tlqr_server>;TLQR_DDS_CONFIG=${rel_config};TLQR_LOG_DIR=${rel_logs}")
