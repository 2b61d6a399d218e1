#pragma once
/// @file problem.hpp
/// The trajectory planning problem of docs/problem.md, resolved: every default filled
/// in, every weight a full matrix, every bound a vector (+-inf where there is none).
///
///   min  sum_{t=0}^{K-1} (x_t-xg)'Q(x_t-xg) + u_t'R u_t  +  (x_K-xg)'Qf(x_K-xg)
///   s.t. x_{t+1} = f(x_t,u_t), x_0 = start, u_min <= u_t <= u_max, x_min <= x_t <= x_max
///        (t = 1..K), (px-cx)^2+(py-cy)^2 >= r^2 (t = 1..K), optionally x_K = xg.
///
/// With angle_error "circular" the error x-xg of an angle state a is the chord
/// 2 sin((x_a-xg_a)/2) instead, so its term is W_aa 2 (1 - cos(x_a-xg_a)); docs/problem.md
/// "Angle states". The helpers below give that term's error, gradient and Hessian.

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <vector>

#include "tlqr/models/model.hpp"
#include "tlqr/types/plan.hpp"
#include "tlqr/types/request.hpp"

namespace tlqr {

/// A circle to stay out of; `radius` already includes the request's obstacle_margin.
struct CircleObstacle {
  double cx = 0, cy = 0, radius = 0;
};

struct PlanningProblem {
  std::shared_ptr<const Model> model;
  Eigen::VectorXd x0, xg;  ///< nx
  int K = 0;               ///< horizon (number of controls)
  double dt = 0;
  Eigen::VectorXd u_min, u_max;  ///< nu, finite
  Eigen::VectorXd x_min, x_max;  ///< nx, entries may be -inf / +inf
  Eigen::MatrixXd Q, R, Qf;      ///< cost weights (nx x nx, nu x nu, nx x nx), symmetric
  Eigen::MatrixXd Wx, Wu;        ///< tracking LQR weights (docs/problem.md)
  std::vector<CircleObstacle> obstacles;
  bool terminal_equality = false;
  /// The angle states whose error the cost measures on the circle (angle_error "circular"):
  /// empty with "plain" or for a model without angles. Q and Qf have no off-diagonal entry
  /// in their rows and columns, and xg holds, for each of them, the goal's representative
  /// (modulo 2 pi) nearest the start (docs/problem.md "Angle states").
  std::vector<int> circular_angles;

  int nx() const { return model->nx(); }
  int nu() const { return model->nu(); }
  bool has_state_bounds() const;
};

/// Resolves a request that passed Validate() into the problem it states. `model`, when given,
/// is the request's model already made (its name, parameters or definition, and integrator):
/// it is used as is instead of being made again.
/// @throws std::invalid_argument when the request is not valid (call Validate() first for a
///         message per field).
PlanningProblem BuildProblem(const Request& request, std::shared_ptr<const Model> model = nullptr);

/// The state terms e'We of the cost (W = Q or Qf) with circular angles, for the solvers'
/// inner loops (no allocation, any Eigen storage). d = x - xg throughout.
///
/// The error e that e'We weighs: d, with each circular angle's entry the chord 2 sin(d_a/2).
template <class E>
void ToCostError(const std::vector<int>& angles, E& d) {
  for (int a : angles) d(a) = 2.0 * std::sin(0.5 * d(a));
}
/// The gradient scale * W d of the plain term, made that of the circular one: each circular
/// angle's entry becomes scale * W_aa sin(d_a) (scale 2 gives the gradient of e'We).
template <class D, class W, class G>
void ToCircularGradient(const std::vector<int>& angles, const D& d, const W& w, double scale,
                        G& g) {
  for (int a : angles) g(a) = scale * w(a, a) * std::sin(d(a));
}
/// The Hessian scale * W of the plain term (added into h), made that of the circular one:
/// each circular angle's diagonal entry becomes scale * W_aa cos(d_a).
template <class D, class W, class H>
void ToCircularHessian(const std::vector<int>& angles, const D& d, const W& w, double scale,
                       H&& h) {
  for (int a : angles) h(a, a) += scale * w(a, a) * (std::cos(d(a)) - 1.0);
}

/// The gradient (nx) of the state term e'We at x, and half its Hessian (nx x nx; W itself
/// when no angle is circular), for the code outside the solvers.
Eigen::VectorXd StateTermGradient(const PlanningProblem& problem, const Eigen::MatrixXd& W,
                                  const VecRef& x);
Eigen::MatrixXd StateTermHalfHessian(const PlanningProblem& problem, const Eigen::MatrixXd& W,
                                     const VecRef& x);

/// x - xg with each circular angle's entry wrapped into [-pi, pi] (the distance to the goal
/// on the circle; plain x - xg otherwise).
Eigen::VectorXd GoalDifference(const PlanningProblem& problem, const VecRef& x);

/// The goal's representative modulo 2 pi nearest `start`, inside [lo, hi] when one is;
/// `goal` itself when none is (docs/problem.md "Angle states").
double NearestGoalAngle(double goal, double start, double lo, double hi);

/// The cost J of docs/problem.md for a trajectory (states as given, not re-simulated).
/// @pre traj has K+1 states and K controls of the problem's dimensions.
double Cost(const PlanningProblem& problem, const Trajectory& traj);

/// How far a trajectory is from satisfying the problem's constraints (all >= 0).
struct ConstraintViolation {
  double dynamics = 0;   ///< max_t ||x_{t+1} - f(x_t,u_t)||_inf, and ||x_0 - start||_inf
  double bounds = 0;     ///< largest violation of a control or state bound
  double obstacles = 0;  ///< largest penetration r - distance (0 when clear)
  double terminal = 0;   ///< ||x_K - xg||_inf when terminal_equality, else 0

  double max() const;
};

ConstraintViolation Violation(const PlanningProblem& problem, const Trajectory& traj);

/// Rolls the controls out from x0 through the model (no noise): the consistent states.
Eigen::MatrixXd Rollout(const PlanningProblem& problem, const Eigen::MatrixXd& controls);

}  // namespace tlqr
