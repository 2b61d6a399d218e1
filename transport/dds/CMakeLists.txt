# Move-only RAII handles over Cyclone DDS's C API, the service's topics and QoS, and the
# mapping between the value types and the IDL samples.
tlqr_add_library(tlqr_dds LAYER dds
  SOURCES error.cpp endpoint.cpp participant.cpp qos.cpp waitset.cpp mapping.cpp
          server_directory.cpp plan_writers.cpp
  PUBLIC tlqr_types tlqr_protocol tlqr_idl CycloneDDS::ddsc)
