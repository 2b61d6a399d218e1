# The client: a library (request plans, follow revisions, report tracking, simulated runs)
# plus a one-file main with the subcommands solve / plan / run.
add_library(tlqr_client_lib STATIC
  client.cpp
  run.cpp
  status.cpp
)
target_include_directories(tlqr_client_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tlqr_client_lib
  PUBLIC tlqr_dds tlqr_core Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json tlqr_warnings)

add_executable(tlqr_client main.cpp)
target_link_libraries(tlqr_client PRIVATE tlqr_client_lib tlqr_json tlqr_runtime CLI11::CLI11 tlqr_warnings)
include(evaluate.cmake)
