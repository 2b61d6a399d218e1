# Install rules and the CMake package (docs/development.md "Installing and packaging").
#
# Every library of tlqr_add_library() (global property TLQR_LIBRARIES), the tlqr_core bundle
# and the IDL library go into one export set, tlqrTargets, as tlqr::<name> (tlqr_ and _lib
# dropped: tlqr::core, tlqr::client, tlqr::planner, tlqr::dds, ...); the same names are alias
# targets inside the build tree. Headers go to include/tlqr/<layer>/, the generated IDL header
# to include/tlqr/idl/, the programs to bin/ (exported as tlqr::tlqr_server and
# tlqr::tlqr_client). Components: `programs` (bin/, share/tlqr/) and `dev` (the rest).
include(CMakePackageConfigHelpers)

set(TLQR_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/tlqr CACHE STRING
    "Where tlqrConfig.cmake is installed, relative to the prefix")

get_property(tlqr_libs GLOBAL PROPERTY TLQR_LIBRARIES)
set(tlqr_exported ${tlqr_libs} tlqr_core tlqr_idl tlqr_ros2_idl)
foreach(lib IN LISTS tlqr_exported)
  string(REGEX REPLACE "^tlqr_" "" short ${lib})
  string(REGEX REPLACE "_lib$" "" short ${short})
  set_target_properties(${lib} PROPERTIES EXPORT_NAME ${short})
  add_library(tlqr::${short} ALIAS ${lib})
endforeach()

# A library's headers (TLQR_HEADERS) and the ones generated into its include root (files
# there that are not links to a source header, e.g. tlqr/runtime/version.hpp).
foreach(lib IN LISTS tlqr_libs)
  get_target_property(layer ${lib} TLQR_LAYER)
  get_target_property(headers ${lib} TLQR_HEADERS)
  file(GLOB in_root LIST_DIRECTORIES false ${PROJECT_BINARY_DIR}/include/${lib}/tlqr/${layer}/*)
  foreach(f IN LISTS in_root)
    if(NOT IS_SYMLINK ${f})
      list(APPEND headers ${f})
    endif()
  endforeach()
  if(headers)
    install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tlqr/${layer}
            COMPONENT dev)
  endif()
endforeach()
get_target_property(idl_dir tlqr_idl BINARY_DIR)
install(FILES ${idl_dir}/tlqr.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tlqr/idl COMPONENT dev)
get_target_property(ros2_idl_dir tlqr_ros2_idl BINARY_DIR)
install(FILES ${ros2_idl_dir}/ros2.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tlqr/ros2_idl COMPONENT dev)

install(TARGETS ${tlqr_exported} EXPORT tlqrTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev)
install(TARGETS tlqr_server tlqr_client EXPORT tlqrTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT programs)

# What a user of the programs starts from: the IDL (clients in other languages), the example
# requests, the server's example configuration and the loopback DDS configuration.
install(FILES idl/tlqr.idl tools/cyclonedds-loopback.xml server/tlqr_server.example.toml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/tlqr COMPONENT programs)
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tlqr/examples COMPONENT programs
        FILES_MATCHING PATTERN "*.json" PATTERN c_client EXCLUDE)

install(EXPORT tlqrTargets NAMESPACE tlqr:: DESTINATION ${TLQR_INSTALL_CMAKEDIR} COMPONENT dev)
configure_package_config_file(cmake/tlqrConfig.cmake.in
  ${PROJECT_BINARY_DIR}/cmake/tlqrConfig.cmake INSTALL_DESTINATION ${TLQR_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the API.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/cmake/tlqrConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/cmake/tlqrConfig.cmake
              ${PROJECT_BINARY_DIR}/cmake/tlqrConfigVersion.cmake
        DESTINATION ${TLQR_INSTALL_CMAKEDIR} COMPONENT dev)
