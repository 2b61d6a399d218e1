# The planning engine: value types, models, the problem, both optimizers, TV-LQR, simulation,
# the replan rule, the planner and the paper's evaluation. No DDS, no JSON. One library per
# folder, each linking only the layers below it (docs/development.md).
add_subdirectory(types)      # tlqr_types:     request, plan, status, Validate (Eigen only)
add_subdirectory(models)     # tlqr_models:    process models behind one interface
add_subdirectory(expr)       # tlqr_expr:      models defined in the request (GiNaC)
add_subdirectory(problem)    # tlqr_problem:   the planning problem: model + cost + constraints
add_subdirectory(optimizer)  # tlqr_optimizer: initial guesses, Ipopt and Riccati backends
add_subdirectory(lqr)        # tlqr_lqr:       TV-LQR gains, predicted tracking tube
add_subdirectory(sim)        # tlqr_sim:       executing a policy on the noisy model
add_subdirectory(replan)     # tlqr_replan:    when a tracking report asks for a replan
add_subdirectory(planner)    # tlqr_planner:   Planner::Solve(Request) -> Plan
add_subdirectory(eval)       # tlqr_eval:      the paper's evaluation (Fig. 3, Theorem 1)

# The core in one name: the planner and every layer below it, with their headers (exported
# as tlqr::core). The evaluation stays apart (tlqr_eval).
add_library(tlqr_core INTERFACE)
target_link_libraries(tlqr_core INTERFACE tlqr_planner tlqr_replan tlqr_optimizer tlqr_lqr tlqr_sim)
