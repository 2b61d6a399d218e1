# DDS programs seen from outside: the reference request, an independent plan check, a spy on
# the plan topic, waiting for a set of live servers.
tlqr_add_library(tlqr_harness LAYER harness SOURCES harness.cpp
  PUBLIC tlqr_client_lib tlqr_dds tlqr_process tlqr_core
  PRIVATE tlqr_scenarios INTERNAL)
