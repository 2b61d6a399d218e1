# Value types: request, plan, status, validation. Eigen only.
add_library(tlqr_types STATIC
  types/status.cpp
  types/validate.cpp
)
target_include_directories(tlqr_types PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tlqr_types PUBLIC Eigen3::Eigen PRIVATE tlqr_warnings)

# The planner core: models, trajectory optimizers, LQR, simulation. No DDS, no JSON.
add_library(tlqr_core STATIC
  models/model_registry.cpp
  models/car_model.cpp
  models/unicycle_model.cpp
  models/double_integrator_2d_model.cpp
  optimizer/problem.cpp
  optimizer/initial_guess.cpp
  optimizer/ipopt_nlp.cpp
  optimizer/ipopt_optimizer.cpp
  optimizer/riccati_optimizer.cpp
  optimizer/riccati_ipm.cpp
  optimizer/riccati_ipm_eval.cpp
  optimizer/riccati_linesearch.cpp
  lqr/tvlqr.cpp
  lqr/tracking_tube.cpp
  sim/simulator.cpp
  planner/planner.cpp
  planner/start_pool.cpp
)
target_include_directories(tlqr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The riccati backend's small fixed-size Eigen kernels gain ~5% from -O3 (solver_bench).
set_source_files_properties(optimizer/riccati_ipm.cpp optimizer/riccati_ipm_eval.cpp
  optimizer/riccati_linesearch.cpp PROPERTIES COMPILE_OPTIONS "-O3")
target_link_libraries(tlqr_core PUBLIC tlqr_types Threads::Threads PRIVATE PkgConfig::IPOPT tlqr_warnings)

# The paper's evaluation (Fig. 3 sweep, Theorem 1, replan rule). No DDS, no JSON.
add_library(tlqr_eval STATIC
  eval/replan_rule.cpp
  eval/stats.cpp
  eval/sweep.cpp
  eval/sweep_fits.cpp
)
target_include_directories(tlqr_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tlqr_eval PUBLIC tlqr_core Threads::Threads PRIVATE tlqr_warnings)

# JSON mapping of the value types (nlohmann-json). No optimizer.
add_library(tlqr_json STATIC
  io/json_io.cpp
)
target_include_directories(tlqr_json PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tlqr_json PUBLIC tlqr_types nlohmann_json::nlohmann_json
                      PRIVATE tlqr_warnings)

# The programs' process-wide settings (heap policy, thread priorities). libc only.
add_library(tlqr_runtime STATIC
  runtime/heap.cpp
  runtime/priority.cpp
)
target_include_directories(tlqr_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tlqr_runtime PRIVATE tlqr_warnings)

# DDS layer: RAII handles over Cyclone's C API and the IDL <-> value-type mapping.
add_subdirectory(dds)
