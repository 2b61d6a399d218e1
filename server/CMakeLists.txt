# The DDS planning service: a library plus a one-file main.
find_package(tomlplusplus REQUIRED)

tlqr_add_library(tlqr_server_lib LAYER server
  SOURCES codec.cpp config.cpp dispatch.cpp intake.cpp monitor.cpp monitor_link.cpp plan_store.cpp reply.cpp
          request_cache.cpp ros2_door.cpp server.cpp signals.cpp worker.cpp worker_pool.cpp
  PUBLIC tlqr_dds tlqr_ros2 tlqr_planner tlqr_replan spdlog::spdlog Threads::Threads
  PRIVATE tlqr_runtime tomlplusplus::tomlplusplus)

add_executable(tlqr_server main.cpp)
target_link_libraries(tlqr_server PRIVATE tlqr_server_lib tlqr_runtime CLI11::CLI11 tlqr_warnings)
