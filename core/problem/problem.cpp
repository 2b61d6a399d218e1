#include "tlqr/expr/expression_model.hpp"
#include "tlqr/problem/problem.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tlqr {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// n numbers = diagonal, n*n = full row-major; empty = `fallback` * I.
Eigen::MatrixXd WeightMatrix(const std::optional<Numbers>& w, int n, double fallback) {
  if (!w) return fallback * Eigen::MatrixXd::Identity(n, n);
  const Numbers& v = *w;
  if (static_cast<int>(v.size()) == n) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), n).asDiagonal();
  }
  if (static_cast<int>(v.size()) == n * n) {
    Eigen::MatrixXd m(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) m(i, j) = v[i * n + j];
    return 0.5 * (m + m.transpose());
  }
  throw std::invalid_argument("weight has " + std::to_string(v.size()) + " numbers, expected " +
                              std::to_string(n) + " or " + std::to_string(n * n));
}

Eigen::VectorXd VectorOr(const std::optional<Numbers>& v, const Eigen::VectorXd& fallback) {
  if (!v) return fallback;
  if (v->size() != static_cast<size_t>(fallback.size()))
    throw std::invalid_argument("bound has the wrong size");
  return Eigen::Map<const Eigen::VectorXd>(v->data(), fallback.size());
}

Eigen::VectorXd ToVector(const Numbers& v, int n, const char* field) {
  if (static_cast<int>(v.size()) != n)
    throw std::invalid_argument(std::string(field) + " must have " + std::to_string(n) +
                                " numbers");
  return Eigen::Map<const Eigen::VectorXd>(v.data(), n);
}

// Under "circular" a weight may not couple an angle state with another one: the chord of
// an angle changes sign every turn, so the product would not be 2 pi periodic.
void CheckDecoupled(const Eigen::MatrixXd& W, int a, const char* name) {
  for (int j = 0; j < W.rows(); ++j)
    if (j != a && (W(a, j) != 0 || W(j, a) != 0))
      throw std::invalid_argument(std::string("weights.") + name + " couples the angle state " +
                                  std::to_string(a) + " with state " + std::to_string(j) +
                                  ", which angle_error \"circular\" does not support");
}

}  // namespace

double NearestGoalAngle(double goal, double start, double lo, double hi) {
  // goal + 2 pi k for the whole k nearest (start - goal) / 2 pi among those inside [lo, hi].
  constexpr double kTwoPi = 2.0 * M_PI;
  const double k_lo = std::ceil((lo - goal) / kTwoPi), k_hi = std::floor((hi - goal) / kTwoPi);
  if (!(k_lo <= k_hi)) return goal;  // no representative inside the bounds
  return goal + kTwoPi * std::clamp(std::round((start - goal) / kTwoPi), k_lo, k_hi);
}

Eigen::VectorXd GoalDifference(const PlanningProblem& p, const VecRef& x) {
  Eigen::VectorXd d = x - p.xg;
  for (int a : p.circular_angles) d(a) = std::remainder(d(a), 2.0 * M_PI);
  return d;
}

Eigen::VectorXd StateTermGradient(const PlanningProblem& p, const Eigen::MatrixXd& W,
                                  const VecRef& x) {
  const Eigen::VectorXd d = x - p.xg;
  Eigen::VectorXd g = 2.0 * W * d;
  ToCircularGradient(p.circular_angles, d, W, 2.0, g);
  return g;
}

Eigen::MatrixXd StateTermHalfHessian(const PlanningProblem& p, const Eigen::MatrixXd& W,
                                     const VecRef& x) {
  const Eigen::VectorXd d = x - p.xg;
  Eigen::MatrixXd h = W;
  ToCircularHessian(p.circular_angles, d, W, 1.0, h);
  return h;
}

bool PlanningProblem::has_state_bounds() const {
  return x_min.array().isFinite().any() || x_max.array().isFinite().any();
}

PlanningProblem BuildProblem(const Request& r, std::shared_ptr<const Model> model) {
  PlanningProblem p;
  const std::string integrator = r.integrator.value_or(kIntegratorNames[0]);
  if (integrator != "euler" && integrator != "rk4")
    throw std::invalid_argument("integrator must be euler or rk4");
  const Integrator kind = integrator == "rk4" ? Integrator::kRk4 : Integrator::kEuler;
  if (model)
    p.model = std::move(model);
  else if (r.model_definition)
    p.model = MakeExpressionModel(*r.model_definition, kind);
  else
    p.model = MakeModel(r.model, r.model_params, kind);
  const ModelInfo& info = p.model->info();
  const int nx = info.nx, nu = info.nu;
  p.x0 = ToVector(r.start, nx, "start");
  p.xg = ToVector(r.goal, nx, "goal");
  p.K = r.horizon;
  if (p.K < 1) throw std::invalid_argument("horizon must be >= 1");
  p.dt = r.dt.value_or(info.default_dt);
  p.u_min = VectorOr(r.bounds.u_min, info.u_min);
  p.u_max = VectorOr(r.bounds.u_max, info.u_max);
  p.x_min = VectorOr(r.bounds.x_min, info.x_min.size() ? info.x_min : Eigen::VectorXd::Constant(nx, -kInf));
  p.x_max = VectorOr(r.bounds.x_max, info.x_max.size() ? info.x_max : Eigen::VectorXd::Constant(nx, kInf));
  p.Q = WeightMatrix(r.weights.Q, nx, 0.0);
  p.R = WeightMatrix(r.weights.R, nu, 1.0);
  p.Qf = WeightMatrix(r.weights.Qf, nx, 100.0);
  p.Wx = WeightMatrix(r.weights.Wx, nx, 1.0);
  p.Wu = WeightMatrix(r.weights.Wu, nu, 1.0);
  for (const Obstacle& o : r.obstacles) {
    if (o.center.size() != 2) throw std::invalid_argument("obstacle center must have 2 numbers");
    p.obstacles.push_back({o.center[0], o.center[1], o.radius + r.obstacle_margin});
  }
  p.terminal_equality = r.terminal_equality;
  const std::string angle_error = r.angle_error.value_or(kDefaultAngleError);
  if (angle_error != "circular" && angle_error != "plain")
    throw std::invalid_argument("angle_error must be circular or plain");
  if (angle_error == "circular") {
    for (int a : info.angle_states) {
      CheckDecoupled(p.Q, a, "Q");
      CheckDecoupled(p.Qf, a, "Qf");
      p.xg(a) = NearestGoalAngle(p.xg(a), p.x0(a), p.x_min(a), p.x_max(a));
    }
    p.circular_angles = info.angle_states;
  }
  return p;
}

double Cost(const PlanningProblem& p, const Trajectory& traj) {
  // Workspaces outside the loop: no allocation per step.
  Eigen::VectorXd e(p.nx()), Qe(p.nx()), Ru(p.nu());
  double J = 0;
  for (int t = 0; t < p.K; ++t) {
    e.noalias() = traj.states.col(t) - p.xg;
    ToCostError(p.circular_angles, e);
    Qe.noalias() = p.Q * e;
    Ru.noalias() = p.R * traj.controls.col(t);
    J += e.dot(Qe) + traj.controls.col(t).dot(Ru);
  }
  e.noalias() = traj.states.col(p.K) - p.xg;
  ToCostError(p.circular_angles, e);
  Qe.noalias() = p.Qf * e;
  return J + e.dot(Qe);
}

double ConstraintViolation::max() const {
  return std::max(std::max(dynamics, bounds), std::max(obstacles, terminal));
}

ConstraintViolation Violation(const PlanningProblem& p, const Trajectory& traj) {
  ConstraintViolation v;
  Eigen::VectorXd next(p.nx());
  v.dynamics = (traj.states.col(0) - p.x0).lpNorm<Eigen::Infinity>();
  for (int t = 0; t < p.K; ++t) {
    p.model->Step(p.dt, traj.states.col(t), traj.controls.col(t), next);
    v.dynamics = std::max(v.dynamics, (traj.states.col(t + 1) - next).lpNorm<Eigen::Infinity>());
    const auto& u = traj.controls.col(t);
    v.bounds = std::max({v.bounds, (p.u_min - u).maxCoeff(), (u - p.u_max).maxCoeff()});
  }
  for (int t = 1; t <= p.K; ++t) {
    const auto& x = traj.states.col(t);
    for (int i = 0; i < p.nx(); ++i) {
      if (std::isfinite(p.x_min(i))) v.bounds = std::max(v.bounds, p.x_min(i) - x(i));
      if (std::isfinite(p.x_max(i))) v.bounds = std::max(v.bounds, x(i) - p.x_max(i));
    }
    for (const CircleObstacle& o : p.obstacles) {
      const double d = std::hypot(x(0) - o.cx, x(1) - o.cy);
      v.obstacles = std::max(v.obstacles, o.radius - d);
    }
  }
  if (p.terminal_equality)
    v.terminal = (traj.states.col(p.K) - p.xg).lpNorm<Eigen::Infinity>();
  return v;
}

Eigen::MatrixXd Rollout(const PlanningProblem& p, const Eigen::MatrixXd& controls) {
  Eigen::MatrixXd x(p.nx(), controls.cols() + 1);
  x.col(0) = p.x0;
  for (int t = 0; t < controls.cols(); ++t) {
    p.model->Step(p.dt, x.col(t), controls.col(t), x.col(t + 1));
  }
  return x;
}

}  // namespace tlqr
