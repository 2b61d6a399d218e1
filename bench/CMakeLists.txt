# bench
tlqr_test_debug_info()  # line tables only (CMakeLists.txt)

# The full Fig. 3 sweep: wall time and rollouts per second.
add_executable(eval_bench eval_bench.cpp)
target_link_libraries(eval_bench PRIVATE tlqr_runtime tlqr_eval tlqr_warnings)

# The DDS service: plan latency, throughput, replan reaction, raw DDS round trips.
add_executable(service_bench service_bench.cpp)
target_link_libraries(service_bench PRIVATE tlqr_client_lib tlqr_process tlqr_runtime CLI11::CLI11 tlqr_warnings)
target_compile_definitions(service_bench PRIVATE TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>")
add_dependencies(service_bench tlqr_server)

# The core on Ipopt: cold and warm solve time vs K, TV-LQR time vs K, peak RSS.
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE tlqr_runtime tlqr_core tlqr_warnings)

# Both trajectory-optimizer backends: cold / warm solve time and iterations vs K, TV-LQR
# gains vs K, peak RSS.
add_executable(solver_bench solver_bench.cpp)
target_link_libraries(solver_bench PRIVATE tlqr_runtime tlqr_core tlqr_scenarios tlqr_expr tlqr_warnings)
target_include_directories(solver_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# As the models library (core/models/CMakeLists.txt), for the cars of reference_car_models.hpp.
target_compile_options(solver_bench PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)

# Scale-out: plans/s with 1 and 2 servers, takeover time after a kill.
add_executable(scaleout_bench scaleout_bench.cpp)
target_link_libraries(scaleout_bench PRIVATE tlqr_client_lib tlqr_harness tlqr_process tlqr_scenarios CLI11::CLI11 tlqr_warnings)
target_compile_definitions(scaleout_bench PRIVATE TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>")
add_dependencies(scaleout_bench tlqr_server)

# The multi-start strategy against a reference search of pure random starts, several
# scenarios and models (evidence that it is not tuned to the paper scenario).
add_executable(start_search start_search.cpp)
target_link_libraries(start_search PRIVATE tlqr_runtime tlqr_core tlqr_scenarios tlqr_warnings)

# Fleet capacity: N simulated robots (each its own client) against servers it starts;
# replans/s, latency, missed control deadlines, lost replies, CPU per plan, memory.
add_executable(fleet_bench fleet_bench.cpp)
target_link_libraries(fleet_bench PRIVATE tlqr_client_lib tlqr_harness tlqr_process tlqr_scenarios tlqr_sim
                      tlqr_problem CLI11::CLI11 tlqr_warnings)
target_compile_definitions(fleet_bench PRIVATE TLQR_SERVER_EXE="$<TARGET_FILE:tlqr_server>")
add_dependencies(fleet_bench tlqr_server)

