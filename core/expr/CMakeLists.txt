find_library(GINAC_LIBRARY ginac REQUIRED)
find_library(CLN_LIBRARY cln REQUIRED)
tlqr_add_library(tlqr_expr LAYER expr
  SOURCES expression_model.cpp expression_check.cpp expression_build.cpp
  PUBLIC tlqr_types tlqr_models
  PRIVATE ${GINAC_LIBRARY} ${CLN_LIBRARY})
