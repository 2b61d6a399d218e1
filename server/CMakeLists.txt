# The DDS planning service: a library plus a one-file main.
find_package(tomlplusplus REQUIRED)

add_library(tlqr_server_lib STATIC
  codec.cpp
  config.cpp
  monitor.cpp
  plan_store.cpp
  request_cache.cpp
  server.cpp
  signals.cpp
  worker.cpp
  worker_pool.cpp
)
target_include_directories(tlqr_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tlqr_server_lib
  PUBLIC tlqr_dds tlqr_core tlqr_eval spdlog::spdlog Threads::Threads
  PRIVATE tlqr_runtime tomlplusplus::tomlplusplus tlqr_warnings)

add_executable(tlqr_server main.cpp)
target_link_libraries(tlqr_server PRIVATE tlqr_server_lib tlqr_runtime CLI11::CLI11 tlqr_warnings)
