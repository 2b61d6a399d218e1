# The programs' command-line convention (docs/cli.md) on the real binaries: exit statuses,
# error lines, --help/--version, standard input, run's checks and summary, the server's
# flag and configuration errors. Included from tests/CMakeLists.txt; label cli. Each test
# runs under tlqr_test_domain (domains from the test pool, built-in loopback configuration)
# and stops its servers.
set(_cli ${CMAKE_CURRENT_LIST_DIR})
add_test(NAME cli.client
  COMMAND ${TLQR_WITH_DOMAINS} --count 2 bash ${_cli}/client/cli_test.sh
          --client $<TARGET_FILE:tlqr_client> --server $<TARGET_FILE:tlqr_server>
          --config ${PROJECT_SOURCE_DIR}/tools/cyclonedds-loopback.xml
          --domain @DOMAIN@ --empty-domain @DOMAIN2@ --examples ${PROJECT_SOURCE_DIR}/examples
          --version ${PROJECT_VERSION} --log-dir ${CMAKE_CURRENT_BINARY_DIR}/logs/cli_client)
add_test(NAME cli.server
  COMMAND ${TLQR_WITH_DOMAINS} bash ${_cli}/server/cli_test.sh
          --server $<TARGET_FILE:tlqr_server> --client $<TARGET_FILE:tlqr_client>
          --config ${PROJECT_SOURCE_DIR}/tools/cyclonedds-loopback.xml --domain @DOMAIN@
          --example ${PROJECT_SOURCE_DIR}/server/tlqr_server.example.toml
          --version ${PROJECT_VERSION} --log-dir ${CMAKE_CURRENT_BINARY_DIR}/logs/cli_server)
set_tests_properties(cli.client cli.server PROPERTIES LABELS cli TIMEOUT 300)
