# Network-namespace hosts: tests/netns/netns.sh makes them; these tests need root
# (they exit 77, skipped, without it). Label `netns`.
add_test(NAME netns.selftest COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/netns_selftest.sh)
set_tests_properties(netns.selftest PROPERTIES
  LABELS netns TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)

# The compose scenario on namespace hosts, with the programs of this build.
foreach(scenario restart faults)
  if(scenario STREQUAL "restart")
    set(name netns.replan_restart)
  else()
    set(name netns.faults)
  endif()
  add_test(NAME ${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scenario_test.sh
            --server $<TARGET_FILE:tlqr_server> --client $<TARGET_FILE:tlqr_client>
            --request ${PROJECT_SOURCE_DIR}/docker/request.json
            --scenario ${scenario}
            --log-dir ${CMAKE_CURRENT_BINARY_DIR}/${scenario})
  set_tests_properties(${name} PROPERTIES
    LABELS netns TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endforeach()

# The tuned discovery timings are in every deployment config (no root needed).
add_test(NAME netns.discovery_configs
  COMMAND ${TLQR_WITH_DOMAINS} bash ${CMAKE_CURRENT_SOURCE_DIR}/discovery_config_test.sh
          --client $<TARGET_FILE:tlqr_client> --domain @DOMAIN@)
set_tests_properties(netns.discovery_configs PROPERTIES LABELS "netns;reliability" TIMEOUT 60)

# Scale-out: 3 server hosts, 30 tracked runs; exactly once, SIGKILL takeover, cable
# pull longer than the lease. Label `netns;scaleout`.
foreach(scenario exactly_once kill partition)
  add_test(NAME netns.scaleout_${scenario}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scaleout_test.sh
            --server $<TARGET_FILE:tlqr_server> --client $<TARGET_FILE:tlqr_client>
            --request ${PROJECT_SOURCE_DIR}/docker/request.json
            --scenario ${scenario}
            --log-dir ${CMAKE_CURRENT_BINARY_DIR}/scaleout_${scenario})
  set_tests_properties(netns.scaleout_${scenario} PROPERTIES
    LABELS "netns;scaleout" TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
endforeach()

# Fencing: a server cut off while it solves publishes a stale plan when its cable
# returns; the client, the plan stores and a later takeover keep the re-addressed server's.
add_test(NAME netns.scaleout_fence
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fence_test.sh
          --server $<TARGET_FILE:tlqr_server> --client $<TARGET_FILE:tlqr_client>
          --request ${PROJECT_SOURCE_DIR}/docker/request.json
          --log-dir ${CMAKE_CURRENT_BINARY_DIR}/scaleout_fence)
set_tests_properties(netns.scaleout_fence PROPERTIES
  LABELS "netns;scaleout" TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77)
