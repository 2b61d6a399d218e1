# The installed package works from outside: `cmake --install` into a temporary prefix, then a
# project of its own (consumer/) finds it with find_package(tlqr), builds against tlqr::core
# and tlqr::client, plans the paper scenario in-process and through the installed tlqr_server
# (a DDS domain of the test pool, loopback), and checks the cost. No root, nothing of tlqr is rebuilt.
add_test(NAME install.find_package
         COMMAND ${TLQR_WITH_DOMAINS} bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${CMAKE_CURRENT_BINARY_DIR}/run
                 ${CMAKE_CXX_COMPILER} @DOMAIN@)
set_tests_properties(install.find_package PROPERTIES LABELS install TIMEOUT 600
                     RESOURCE_LOCK build_tree)
