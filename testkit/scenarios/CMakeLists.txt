# Reference requests: the paper scenario and variations (docs/problem.md).
tlqr_add_library(tlqr_scenarios LAYER scenarios PUBLIC tlqr_types INTERNAL)
