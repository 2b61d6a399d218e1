#pragma once
/// @file plan.hpp
/// The plan of docs/plan.md: the nominal trajectory and the gain schedule of
/// docs/problem.md, with the solver's details.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "tlqr/types/fields.hpp"
#include "tlqr/types/matrix_sequence.hpp"
#include "tlqr/types/status.hpp"

namespace tlqr {

/// Nominal trajectory: column t of `states` is x_t (t = 0..K), column t of `controls` u_t.
struct Trajectory {
  Eigen::MatrixXd states;    ///< nx x (K+1)
  Eigen::MatrixXd controls;  ///< nu x K

  int horizon() const { return static_cast<int>(controls.cols()); }
};

/// What the optimizer reports besides the trajectory.
struct SolverDetails {
  std::string solver;        ///< backend that produced the plan: "ipopt", "riccati"
  int iterations = 0;        ///< iterations of the winning solve
  double solve_time_ms = 0;  ///< wall time of the whole request (all starts)
  int raw_code = 0;          ///< the backend's own return code (Ipopt ApplicationReturnStatus)
  std::string raw_message;   ///< its name, e.g. "Solve_Succeeded"
  int starts_tried = 0;      ///< solves run (initial guesses and refinement moves)
  int start_index = 0;       ///< the solve, in order, that found the plan returned
  double search_ms = 0;      ///< wall time of the search (the solves), ms
  /// Why the search stopped: "converged", "starts", "budget", "deadline" (docs/plan.md).
  std::string stop_reason;
};

struct Plan {
  Status status = Status::kInternalError;
  std::string message;
  std::string model;
  int nx = 0;
  int nu = 0;
  int horizon = 0;
  double dt = 0;
  double cost = 0;  ///< J^p, the planned cost (docs/problem.md)
  Trajectory nominal;
  MatrixSequence gains;  ///< K matrices nu x nx: u_t = u^o_t - L_t (x_t - x^o_t)
  SolverDetails details;
  /// Predicted closed-loop error covariance Sigma_0..Sigma_K (nx x nx each), present when
  /// the request gave noise_eps (Lemma 1: Sigma_{t+1} = D_t Sigma_t D_t' + Sigma_w).
  std::optional<std::vector<Eigen::MatrixXd>> covariance;
  std::optional<double> noise_sigma;     ///< sigma used for `covariance`
  std::optional<double> predicted_cost;  ///< second-order expected cost at noise_eps

  // Service bookkeeping (empty/zero for offline plans).
  std::string plan_id;
  int revision = 0;    ///< 0 for the first plan, +1 per replan
  int start_step = 0;  ///< step of the original plan this revision starts from
  std::string replan_reason;
  double trigger_error = 0;

  bool ok() const { return status == Status::kOk; }

  /// The plan's fields, once, in the order of the plan JSON (status and message first); the
  /// JSON writer and reader, the DDS mapping and the worker codec are generated from this
  /// list (docs/development.md, "One list of fields"). A new field is one line here, its
  /// member in idl/tlqr.idl and mapping (the DDS mapping does not compile without it) and
  /// its row in docs/plan.md.
  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("status"_field, s.status, Presence::kAlways);
    v("message"_field, s.message, Presence::kAlways);
    v("model"_field, s.model);
    v("nx"_field, s.nx);
    v("nu"_field, s.nu);
    v("horizon"_field, s.horizon);
    v("dt"_field, s.dt);
    v("cost"_field, s.cost);
    v("states"_field, s.nominal.states, StepColumns{s.nx, s.horizon + 1});
    v("controls"_field, s.nominal.controls, StepColumns{s.nu, s.horizon});
    v("gains"_field, s.gains, StepMatrices{s.horizon, s.nu, s.nx});
    v("iterations"_field, s.details.iterations);
    v("solve_time_ms"_field, s.details.solve_time_ms);
    v("solver"_field, s.details.solver);
    v("details.raw_code"_field, s.details.raw_code);
    v("details.raw_message"_field, s.details.raw_message);
    v("details.starts_tried"_field, s.details.starts_tried);
    v("details.start_index"_field, s.details.start_index);
    v("details.search_ms"_field, s.details.search_ms);
    v("details.stop_reason"_field, s.details.stop_reason);
    v("covariance"_field, s.covariance, StepMatrices{s.horizon + 1, s.nx, s.nx, true});
    v("noise_sigma"_field, s.noise_sigma);
    v("predicted_cost"_field, s.predicted_cost);
    v("plan_id"_field, s.plan_id);
    v("revision"_field, s.revision);
    v("start_step"_field, s.start_step);
    v("replan_reason"_field, s.replan_reason, Presence::kWhenSet);
    v("trigger_error"_field, s.trigger_error, Presence::kWhenSet);
  }

  /// A plan that carries only a status and its message.
  static Plan Failure(Status status, std::string message) {
    Plan p;
    p.status = status;
    p.message = std::move(message);
    return p;
  }
};

}  // namespace tlqr
