# The ROS 2 wire conventions (docs/ros2.md): the IDL of the ROS 2 messages the server's ROS 2
# door speaks, compiled by idlc without type information (rmw_cyclonedds_cpp matches
# topics by type name), the DDS topic names and QoS of rmw_cyclonedds_cpp, and the mapping
# between those samples and the protocol's values. Never solves.
idlc_generate(TARGET tlqr_ros2_idl_gen FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/ros2.idl NO_TYPE_INFO)
add_library(tlqr_ros2_idl STATIC)
target_link_libraries(tlqr_ros2_idl PRIVATE $<BUILD_INTERFACE:tlqr_ros2_idl_gen> PUBLIC CycloneDDS::ddsc)
target_include_directories(tlqr_ros2_idl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tlqr/ros2_idl>)
set_target_properties(tlqr_ros2_idl PROPERTIES LINKER_LANGUAGE C)

tlqr_add_library(tlqr_ros2 LAYER ros2
  SOURCES names.cpp mapping.cpp
  PUBLIC tlqr_dds tlqr_protocol tlqr_types tlqr_ros2_idl CycloneDDS::ddsc)
