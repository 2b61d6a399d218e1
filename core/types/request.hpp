#pragma once
/// @file request.hpp
/// The plan request of docs/request.md, as the user wrote it: numbers are
/// kept as plain sequences and checked by Validate() (validate.hpp) against the model's
/// dimensions. Optional fields left empty mean "the default of docs/request.md / the model".
///
/// Each struct lists its fields once, in VisitFields(); the JSON reader and writer, and the
/// check for unknown fields, are generated from that list.

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tlqr/types/limits.hpp"

namespace tlqr {

using Numbers = std::vector<double>;
using NumberRows = std::vector<std::vector<double>>;

/// Circular obstacle in the (px, py) plane; the plan keeps (px-cx)^2+(py-cy)^2 >= (r+margin)^2.
struct Obstacle {
  Numbers center;  ///< 2 numbers (cx, cy)
  double radius = 0.0;

  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("center", s.center);
    v("radius", s.radius);
  }
};

/// Box bounds; each is nu (controls) or nx (states) numbers. Empty = the model's default
/// for controls, none for states. +-inf (JSON null entries are not allowed) mean "no bound".
struct Bounds {
  std::optional<Numbers> u_min, u_max, x_min, x_max;

  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("u_min", s.u_min);
    v("u_max", s.u_max);
    v("x_min", s.x_min);
    v("x_max", s.x_max);
  }
};

/// Cost and tracking weights (docs/problem.md): n numbers (a diagonal) or n*n
/// numbers (a full matrix, row-major).
struct Weights {
  std::optional<Numbers> Q, R, Qf, Wx, Wu;

  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("Q", s.Q);
    v("R", s.R);
    v("Qf", s.Qf);
    v("Wx", s.Wx);
    v("Wu", s.Wu);
  }
};

/// A full initial trajectory: K+1 state rows and K control rows, optionally the multipliers
/// of the K dynamics constraints (K rows of nx) from a previous solve.
struct WarmStart {
  NumberRows states;
  NumberRows controls;
  std::optional<NumberRows> multipliers;

  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("states", s.states);
    v("controls", s.controls);
    v("multipliers", s.multipliers);
  }
};

/// The accepted values of Request::solver, Request::initial_guess, Request::replan_metric,
/// Request::angle_error.
inline constexpr const char* kSolverNames[] = {"auto", "ipopt", "riccati"};
inline constexpr const char* kInitialGuessNames[] = {"auto", "zero", "interpolate", "random"};
inline constexpr const char* kReplanMetricNames[] = {"euclidean", "mahalanobis"};
inline constexpr const char* kAngleErrorNames[] = {"circular", "plain"};
/// Request::integrator (docs/models.md "Integrators"); the first is the default.
inline constexpr const char* kIntegratorNames[] = {"euler", "rk4"};
/// Request::angle_error when the request leaves it out (docs/problem.md "Angle states").
inline constexpr const char* kDefaultAngleError = "circular";
// The limits of every field (kMaxHorizon, kMaxStarts, ...) are in limits.hpp.

/// A model written in the request instead of named (docs/models.md "Models defined in the
/// request"): names, bounds, parameter values and one math expression per state, either the
/// next state ("time": "discrete") or its rate ("continuous", stepped by Request::integrator).
struct ModelDefinition {
  std::vector<std::string> states;            ///< nx names
  std::vector<std::string> controls;          ///< nu names
  std::map<std::string, double> parameters;   ///< name -> value, usable in the dynamics
  std::vector<std::string> dynamics;          ///< nx expressions, in the order of states
  std::string time;                           ///< "discrete" or "continuous"
  std::optional<double> dt;                   ///< the model's default period (s)
  Numbers u_min, u_max;                       ///< nu numbers each
  std::optional<Numbers> x_min, x_max;        ///< nx numbers each; default: unbounded
  std::vector<std::string> angles;            ///< names of the angle states (radians)

  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("states", s.states);
    v("controls", s.controls);
    v("parameters", s.parameters);
    v("dynamics", s.dynamics);
    v("time", s.time);
    v("dt", s.dt);
    v("u_min", s.u_min);
    v("u_max", s.u_max);
    v("x_min", s.x_min);
    v("x_max", s.x_max);
    v("angles", s.angles);
  }
};
/// ModelDefinition::time values.
inline constexpr const char* kModelTimeNames[] = {"discrete", "continuous"};

struct Request {
  std::string model;                           ///< required: "car", "unicycle", ...
  std::map<std::string, double> model_params;  ///< e.g. {"wheelbase": 0.5}
  Numbers start;                               ///< required: nx numbers
  Numbers goal;                                ///< required: nx numbers
  int horizon = 0;                             ///< required: K in 1..kMaxHorizon
  std::optional<double> dt;                    ///< s; default: the model's
  Bounds bounds;
  Weights weights;
  std::vector<Obstacle> obstacles;
  double obstacle_margin = 0.0;
  bool terminal_equality = false;
  std::optional<double> replan_threshold;  ///< tracking error that triggers a replan
  std::optional<std::string> replan_metric;  ///< "euclidean" (default) or "mahalanobis"
  std::optional<double> deadline_ms;       ///< wall-clock budget of the solve
  std::string solver = "auto";             ///< "auto", "ipopt", "riccati"
  std::string initial_guess = "auto";      ///< "auto", "zero", "interpolate", "random"
  int starts = 1;                          ///< deterministic initial guesses; best wins
  /// Time budget of the multi-start search (docs/request.md "The search"); default: the
  /// planner's (PlannerConfig::default_search_ms).
  std::optional<double> search_ms;
  std::optional<WarmStart> warm_start;
  std::optional<double> noise_eps;  ///< asks for the predicted covariance (docs/problem.md)
  std::optional<int> max_iterations;
  /// How the cost measures the error of an angle state (the model's angle_states):
  /// "circular" (default) or "plain" (docs/problem.md "Angle states").
  std::optional<std::string> angle_error;
  /// How the model's continuous dynamics become the step: "euler" (default, the paper's) or
  /// "rk4" (docs/models.md "Integrators").
  std::optional<std::string> integrator;
  /// The model written out instead of named (then `model` is left out).
  std::optional<ModelDefinition> model_definition;

  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("model", s.model);
    v("model_params", s.model_params);
    v("start", s.start);
    v("goal", s.goal);
    v("horizon", s.horizon);
    v("dt", s.dt);
    v("bounds", s.bounds);
    v("weights", s.weights);
    v("obstacles", s.obstacles);
    v("obstacle_margin", s.obstacle_margin);
    v("terminal_equality", s.terminal_equality);
    v("replan_threshold", s.replan_threshold);
    v("replan_metric", s.replan_metric);
    v("deadline_ms", s.deadline_ms);
    v("solver", s.solver);
    v("initial_guess", s.initial_guess);
    v("starts", s.starts);
    v("search_ms", s.search_ms);
    v("warm_start", s.warm_start);
    v("noise_eps", s.noise_eps);
    v("max_iterations", s.max_iterations);
    v("angle_error", s.angle_error);
    v("integrator", s.integrator);
    v("model_definition", s.model_definition);
  }

  /// Field names that must be present in a JSON request.
  static constexpr const char* kRequired[] = {"model", "start", "goal", "horizon"};
};

}  // namespace tlqr
