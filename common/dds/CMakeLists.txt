# DDS layer: move-only RAII handles over Cyclone DDS's C API, the service's topics and QoS,
# and the mapping between the value types and the IDL samples. Never the optimizer.
add_library(tlqr_dds STATIC
  error.cpp
  endpoint.cpp
  participant.cpp
  qos.cpp
  waitset.cpp
  mapping.cpp
  membership.cpp
  reply_fence.cpp
  server_directory.cpp
)
target_include_directories(tlqr_dds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(tlqr_dds PUBLIC tlqr_types tlqr_idl CycloneDDS::ddsc PRIVATE tlqr_warnings)
