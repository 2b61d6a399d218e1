tlqr_add_library(tlqr_problem LAYER problem
  SOURCES problem.cpp
  PUBLIC tlqr_types tlqr_models
  PRIVATE tlqr_expr)
