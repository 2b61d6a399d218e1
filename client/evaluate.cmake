# `tlqr_client evaluate` (issue 4): the paper's evaluation, in its own library so the rest
# of the client does not depend on the evaluation code. Included from client/CMakeLists.txt.
add_library(tlqr_evaluate_cmd STATIC
  ${CMAKE_CURRENT_LIST_DIR}/evaluate_command.cpp
  ${CMAKE_CURRENT_LIST_DIR}/evaluate_plots.cpp
)
target_include_directories(tlqr_evaluate_cmd PUBLIC ${CMAKE_CURRENT_LIST_DIR})
target_link_libraries(tlqr_evaluate_cmd
  PUBLIC tlqr_eval
  PRIVATE tlqr_json CLI11::CLI11 tlqr_warnings)
target_link_libraries(tlqr_client PRIVATE tlqr_evaluate_cmd)
