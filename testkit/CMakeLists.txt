# What the tests and the benches share, and neither owns: reference requests, child
# processes started and stopped by pid, a harness for DDS programs, the load generator.
# Plain libraries (no test source in them), so that bench/ never reaches into tests/ and
# tests/ never into bench/ (tests/layers/check_layers.py checks both).
tlqr_test_debug_info()  # line tables only (CMakeLists.txt)
add_subdirectory(scenarios)
add_subdirectory(process)
add_subdirectory(harness)

# The load generator: many clients at a given rate against a server (docs/benchmarks.md).
add_executable(load_gen load_gen.cpp)
target_link_libraries(load_gen PRIVATE tlqr_harness tlqr_json CLI11::CLI11 tlqr_warnings)
