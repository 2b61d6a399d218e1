tlqr_add_library(tlqr_planner LAYER planner
  SOURCES planner.cpp start_pool.cpp
  PUBLIC tlqr_types Threads::Threads
  PRIVATE tlqr_expr tlqr_optimizer tlqr_lqr tlqr_sim)
