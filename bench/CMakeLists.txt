# bench

# The full Fig. 3 sweep: wall time and rollouts per second (issue 4).
add_executable(eval_bench eval_bench.cpp)
target_link_libraries(eval_bench PRIVATE tlqr_eval tlqr_warnings)
