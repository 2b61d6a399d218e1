#include "tlqr/types/validate.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <string_view>

namespace tlqr {
namespace {

// Collects the first failure; each check returns false once something failed.
class Checker {
 public:
  bool ok() const { return message_.empty(); }
  const std::string& message() const { return message_; }

  bool Fail(const std::string& field, const std::string& what, const std::string& fix) {
    if (ok()) message_ = field + ": " + what + "; " + fix;
    return false;
  }
  /// A whole message of that form (none when empty).
  bool Message(const std::string& message) {
    if (message.empty()) return true;
    if (ok()) message_ = message;
    return false;
  }

  bool Finite(const std::string& field, double v) {
    return std::isfinite(v) || Fail(field, "must be a finite number, got " + Str(v),
                                    "give a finite number");
  }

  /// Finite and |v| <= max_abs (limits.hpp).
  bool Bounded(const std::string& field, double v, double max_abs) {
    if (!Finite(field, v)) return false;
    if (std::abs(v) <= max_abs) return true;
    return Fail(field, "is " + Str(v) + ", beyond the limit " + Str(max_abs),
                "give a number from " + Str(-max_abs) + " to " + Str(max_abs));
  }

  bool Size(const std::string& field, const Numbers& v, int n) {
    if (static_cast<int>(v.size()) == n) return true;
    return Fail(field, "has " + std::to_string(v.size()) + " numbers, expected " +
                           std::to_string(n),
                "give exactly " + std::to_string(n) + " numbers");
  }

  bool BoundedVector(const std::string& field, const Numbers& v, int n, double max_abs) {
    if (!Size(field, v, n)) return false;
    for (size_t i = 0; i < v.size(); ++i)
      if (!Bounded(field + "[" + std::to_string(i) + "]", v[i], max_abs)) return false;
    return true;
  }

  bool Rows(const std::string& field, const NumberRows& rows, int count, int n, double max_abs) {
    if (static_cast<int>(rows.size()) != count)
      return Fail(field, "has " + std::to_string(rows.size()) + " rows, expected " +
                             std::to_string(count),
                  "give one row per step (" + std::to_string(count) + ")");
    for (size_t t = 0; t < rows.size(); ++t)
      if (!BoundedVector(field + "[" + std::to_string(t) + "]", rows[t], n, max_abs)) return false;
    return true;
  }

  static std::string Str(double v) {
    std::ostringstream os;
    os << v;
    return os.str();
  }

 private:
  std::string message_;
};

template <size_t N>
bool OneOf(std::string_view v, const char* const (&names)[N], std::string* list) {
  bool found = false;
  for (const char* n : names) {
    if (v == n) found = true;
    *list += (list->empty() ? "" : ", ") + std::string(n);
  }
  return found;
}

enum class Definiteness { kSemi, kPositive };

// A weight: n numbers (diagonal) or n*n (row-major), finite, symmetric, PSD or PD.
bool CheckWeight(Checker& c, const std::string& field, const std::optional<Numbers>& w, int n,
                 Definiteness def) {
  if (!w) return true;
  const int size = static_cast<int>(w->size());
  if (size != n && size != n * n)
    return c.Fail(field, "has " + std::to_string(size) + " numbers",
                  "give " + std::to_string(n) + " (a diagonal) or " + std::to_string(n * n) +
                      " (a full matrix, row-major)");
  for (int i = 0; i < size; ++i)
    if (!c.Bounded(field + "[" + std::to_string(i) + "]", (*w)[i], kMaxAbsWeight)) return false;
  Eigen::MatrixXd M(n, n);
  if (size == n) {
    M = Eigen::Map<const Eigen::VectorXd>(w->data(), n).asDiagonal();
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = (*w)[i * n + j];
  }
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  if ((M - M.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    return c.Fail(field, "is not symmetric", "make entry (i,j) equal to entry (j,i)");
  const double min_eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues()(0);
  if (def == Definiteness::kPositive && min_eig <= 1e-12 * scale)
    return c.Fail(field, "is not positive definite (smallest eigenvalue " + Checker::Str(min_eig) +
                             ")",
                  "make every eigenvalue > 0 (e.g. all diagonal entries > 0)");
  if (def == Definiteness::kSemi && min_eig < -1e-12 * scale)
    return c.Fail(field, "is not positive semidefinite (smallest eigenvalue " +
                             Checker::Str(min_eig) + ")",
                  "make every eigenvalue >= 0");
  return true;
}

// lo <= hi entrywise; NaN never allowed; infinities allowed only when allow_inf; finite
// entries within +-max_abs.
bool CheckBoxes(Checker& c, const char* lo_name, const char* hi_name, const Numbers& lo,
                const Numbers& hi, int n, bool allow_inf, double max_abs) {
  const std::string lo_f = std::string("bounds.") + lo_name, hi_f = std::string("bounds.") + hi_name;
  if (!c.Size(lo_f, lo, n) || !c.Size(hi_f, hi, n)) return false;
  for (int i = 0; i < n; ++i) {
    for (auto [f, v] : {std::pair{lo_f, lo[i]}, std::pair{hi_f, hi[i]}}) {
      const std::string name = f + "[" + std::to_string(i) + "]";
      if (std::isnan(v) || (!allow_inf && !std::isfinite(v)))
        return c.Fail(name, "must be a finite number, got " + Checker::Str(v),
                      "give a finite number");
      if (std::isfinite(v) && !c.Bounded(name, v, max_abs)) return false;
    }
    if (lo[i] > hi[i])
      return c.Fail(lo_f + "[" + std::to_string(i) + "]",
                    "is above " + hi_f + "[" + std::to_string(i) + "] (" + Checker::Str(lo[i]) +
                        " > " + Checker::Str(hi[i]) + ")",
                    "order the bounds so that min <= max");
  }
  return true;
}

void CheckScalars(Checker& c, const Request& r) {
  if (r.horizon < 1 || r.horizon > kMaxHorizon)
    c.Fail("horizon", "is " + std::to_string(r.horizon),
           "give a whole number from 1 to " + std::to_string(kMaxHorizon));
  const auto str = Checker::Str;
  if (r.dt && (!std::isfinite(*r.dt) || *r.dt <= 0))
    c.Fail("dt", "must be > 0 and finite, got " + str(*r.dt), "give a positive period in seconds");
  else if (r.dt && !kDtRange.Contains(*r.dt))
    c.Fail("dt", "is " + str(*r.dt) + " s, outside [" + str(kDtRange.min) + ", " + str(kDtRange.max) + "]",
           "give a period from " + str(kDtRange.min) + " to " + str(kDtRange.max) + " seconds");
  if (!std::isfinite(r.obstacle_margin) || r.obstacle_margin < 0)
    c.Fail("obstacle_margin", "must be >= 0, got " + str(r.obstacle_margin),
           "give a non-negative distance");
  else if (r.obstacle_margin > kMaxMargin)
    c.Fail("obstacle_margin", "is " + str(r.obstacle_margin) + ", beyond the limit " + str(kMaxMargin),
           "give a distance from 0 to " + str(kMaxMargin));
  if (r.replan_threshold && (!std::isfinite(*r.replan_threshold) || *r.replan_threshold <= 0))
    c.Fail("replan_threshold", "must be > 0, got " + str(*r.replan_threshold),
           "give a positive tracking error");
  else if (r.replan_threshold && *r.replan_threshold > kMaxReplanThreshold)
    c.Fail("replan_threshold", "is " + str(*r.replan_threshold) + ", beyond the limit " +
                                   str(kMaxReplanThreshold),
           "give a tracking error up to " + str(kMaxReplanThreshold));
  if (r.deadline_ms && (!std::isfinite(*r.deadline_ms) || *r.deadline_ms <= 0))
    c.Fail("deadline_ms", "must be > 0, got " + str(*r.deadline_ms),
           "give a positive number of milliseconds, or leave it out");
  else if (r.deadline_ms && *r.deadline_ms > kMaxDeadlineMs)
    c.Fail("deadline_ms", "is " + str(*r.deadline_ms) + ", beyond the limit " + str(kMaxDeadlineMs) +
                              " (one hour)",
           "give at most " + std::to_string(static_cast<long>(kMaxDeadlineMs)) +
               " milliseconds, or leave it out");
  if (r.noise_eps && (!std::isfinite(*r.noise_eps) || !kNoiseEpsRange.Contains(*r.noise_eps)))
    c.Fail("noise_eps", "must be in [" + str(kNoiseEpsRange.min) + ", " + str(kNoiseEpsRange.max) +
                            "], got " + str(*r.noise_eps),
           "give the noise level eps of the noise model in docs/problem.md (e.g. 0.05)");
  if (r.starts < 1 || r.starts > kMaxStarts)
    c.Fail("starts", "is " + std::to_string(r.starts),
           "give a whole number from 1 to " + std::to_string(kMaxStarts));
  if (r.search_ms && (!std::isfinite(*r.search_ms) || *r.search_ms <= 0))
    c.Fail("search_ms", "must be > 0, got " + str(*r.search_ms),
           "give a positive number of milliseconds, or leave it out for the default");
  else if (r.search_ms && *r.search_ms > kMaxSearchMs)
    c.Fail("search_ms", "is " + str(*r.search_ms) + ", beyond the limit " + str(kMaxSearchMs) +
                            " (one minute)",
           "give at most " + std::to_string(static_cast<long>(kMaxSearchMs)) +
               " milliseconds, or leave it out for the default");
  if (r.max_iterations && (*r.max_iterations < 1 || *r.max_iterations > kMaxIterationsLimit))
    c.Fail("max_iterations", "is " + std::to_string(*r.max_iterations),
           "give a whole number from 1 to " + std::to_string(kMaxIterationsLimit));
  std::string list;
  if (!OneOf(r.solver, kSolverNames, &list))
    c.Fail("solver", "unknown solver " + Quote(r.solver), "use one of " + list);
  list.clear();
  if (!OneOf(r.initial_guess, kInitialGuessNames, &list))
    c.Fail("initial_guess", "unknown strategy " + Quote(r.initial_guess), "use one of " + list);
  list.clear();
  if (r.replan_metric && !OneOf(*r.replan_metric, kReplanMetricNames, &list))
    c.Fail("replan_metric", "unknown metric " + Quote(*r.replan_metric), "use one of " + list);
  list.clear();
  if (r.angle_error && !OneOf(*r.angle_error, kAngleErrorNames, &list))
    c.Fail("angle_error", "unknown angle error " + Quote(*r.angle_error), "use one of " + list);
  list.clear();
  if (r.integrator && !OneOf(*r.integrator, kIntegratorNames, &list))
    c.Fail("integrator", "unknown integrator " + Quote(*r.integrator), "use one of " + list);
  if (r.replan_metric == "mahalanobis") {
    if (!r.noise_eps)
      c.Fail("replan_metric", "mahalanobis needs the predicted covariance",
             "give noise_eps too, or use replan_metric \"euclidean\"");
    if (r.replan_threshold && *r.replan_threshold >= 1)
      c.Fail("replan_threshold", "is a probability level with replan_metric mahalanobis, got " +
                                     Checker::Str(*r.replan_threshold),
             "give a level in (0, 1), e.g. 0.99");
  }
}

void CheckObstacles(Checker& c, const Request& r, const ModelShape& m) {
  if (r.obstacles.empty()) return;
  if (!m.planar_position) {
    c.Fail("obstacles", "model " + Quote(r.model) + " has no planar position", "remove the obstacles");
    return;
  }
  if (static_cast<int>(r.obstacles.size()) > kMaxObstacles) {
    c.Fail("obstacles", "has " + std::to_string(r.obstacles.size()) + " entries",
           "give at most " + std::to_string(kMaxObstacles));
    return;
  }
  for (size_t i = 0; i < r.obstacles.size(); ++i) {
    const Obstacle& o = r.obstacles[i];
    const std::string f = "obstacles[" + std::to_string(i) + "]";
    if (!c.BoundedVector(f + ".center", o.center, 2, kMaxAbsState)) return;
    if (!std::isfinite(o.radius) || o.radius <= 0) {
      c.Fail(f + ".radius", "must be > 0, got " + Checker::Str(o.radius), "give a positive radius");
      return;
    }
    if (o.radius > kMaxRadius) {
      c.Fail(f + ".radius", "is " + Checker::Str(o.radius) + ", beyond the limit " + Checker::Str(kMaxRadius),
             "give a radius from 0 to " + Checker::Str(kMaxRadius));
      return;
    }
    if (r.start.size() >= 2) {
      const double d = std::hypot(r.start[0] - o.center[0], r.start[1] - o.center[1]);
      if (d <= o.radius + r.obstacle_margin) {
        c.Fail("start", "lies inside " + f + " (distance " + Checker::Str(d) +
                            " <= radius + margin " + Checker::Str(o.radius + r.obstacle_margin) + ")",
               "move the start or the obstacle");
        return;
      }
    }
  }
}

void CheckBoundsAndStart(Checker& c, const Request& r, const ModelShape& m) {
  const Numbers u_min = r.bounds.u_min.value_or(m.u_min);
  const Numbers u_max = r.bounds.u_max.value_or(m.u_max);
  if (!CheckBoxes(c, "u_min", "u_max", u_min, u_max, m.nu, false, kMaxAbsControl)) return;
  if (!r.bounds.x_min && !r.bounds.x_max && m.x_min.empty() && m.x_max.empty()) return;
  const Numbers x_min = r.bounds.x_min.value_or(m.x_min.empty() ? Numbers(m.nx, -INFINITY) : m.x_min);
  const Numbers x_max = r.bounds.x_max.value_or(m.x_max.empty() ? Numbers(m.nx, INFINITY) : m.x_max);
  if (!CheckBoxes(c, "x_min", "x_max", x_min, x_max, m.nx, true, kMaxAbsState)) return;
  // A start or goal of the wrong size was already reported (Validate checks them first);
  // its entries are only read when it has nx of them.
  const bool start_sized = static_cast<int>(r.start.size()) == m.nx;
  const bool goal_sized = static_cast<int>(r.goal.size()) == m.nx;
  for (int i = 0; i < m.nx; ++i) {
    if (start_sized && (r.start[i] < x_min[i] || r.start[i] > x_max[i])) {
      c.Fail("start[" + std::to_string(i) + "]",
             "is outside the state bounds [" + Checker::Str(x_min[i]) + ", " +
                 Checker::Str(x_max[i]) + "]",
             "move the start inside bounds.x_min..x_max");
      return;
    }
    if (goal_sized && r.terminal_equality && (r.goal[i] < x_min[i] || r.goal[i] > x_max[i])) {
      c.Fail("goal[" + std::to_string(i) + "]",
             "is outside the state bounds but terminal_equality demands reaching it",
             "move the goal inside the bounds or set terminal_equality to false");
      return;
    }
  }
}

// Under angle_error "circular" an angle state's error is measured on the circle, which a
// weight coupling it with another state cannot be (docs/problem.md "Angle states").
void CheckAngleWeights(Checker& c, const Request& r, const ModelShape& m) {
  if (r.angle_error.value_or(kDefaultAngleError) != std::string_view("circular")) return;
  const int n = m.nx;
  for (auto [field, w] : {std::pair{"weights.Q", &r.weights.Q}, std::pair{"weights.Qf", &r.weights.Qf}}) {
    if (!*w || static_cast<int>((*w)->size()) != n * n) continue;  // diagonal or reported
    for (int a : m.angle_states)
      for (int j = 0; j < n; ++j) {
        if (j == a || ((**w)[a * n + j] == 0 && (**w)[j * n + a] == 0)) continue;
        const int k = (**w)[a * n + j] != 0 ? a * n + j : j * n + a;  // row-major entry
        c.Fail(std::string(field) + "[" + std::to_string(k) + "]",
               "couples the angle state " + std::to_string(a) + " with state " +
                   std::to_string(j) + ", which angle_error \"circular\" cannot measure on the circle",
               "make row and column " + std::to_string(a) +
                   " zero off the diagonal, or set angle_error to \"plain\"");
        return;
      }
  }
}

void CheckWarmStart(Checker& c, const Request& r, const ModelShape& m) {
  if (!r.warm_start || r.horizon < 1 || r.horizon > kMaxHorizon) return;
  const WarmStart& w = *r.warm_start;
  if (!c.Rows("warm_start.states", w.states, r.horizon + 1, m.nx, kMaxAbsState)) return;
  if (!c.Rows("warm_start.controls", w.controls, r.horizon, m.nu, kMaxAbsControl)) return;
  if (w.multipliers) c.Rows("warm_start.multipliers", *w.multipliers, r.horizon, m.nx, kMaxAbsMultiplier);
}

void CheckNameLengths(Checker& c, const Request& r) {
  auto length = [&c](const std::string& field, const std::string& text) {
    c.Message(LengthError(field, text.size(), kMaxNameLength));
  };
  length("model", r.model);
  if (r.model_params.size() > kMaxModelParams)
    c.Fail("model_params", "has " + std::to_string(r.model_params.size()) + " entries",
           "give at most " + std::to_string(kMaxModelParams) + " (the model's own parameters)");
  for (const auto& [name, unused] : r.model_params) length("model_params." + Shown(name), name);
  length("solver", r.solver);
  length("initial_guess", r.initial_guess);
  if (r.replan_metric) length("replan_metric", *r.replan_metric);
  if (r.angle_error) length("angle_error", *r.angle_error);
  if (r.integrator) length("integrator", *r.integrator);
}

bool AllFinite(const double* data, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(data[i])) return false;
  return true;
}

}  // namespace

StatusMessage CheckNames(const Request& r) {
  Checker c;
  CheckNameLengths(c, r);
  if (c.ok()) return {Status::kOk, ""};
  return {Status::kInvalidRequest, c.message()};
}

std::string NonFiniteField(const Plan& p) {
  if (!std::isfinite(p.cost)) return "cost";
  if (!std::isfinite(p.dt)) return "dt";
  if (!p.nominal.states.allFinite()) return "states";
  if (!p.nominal.controls.allFinite()) return "controls";
  if (!AllFinite(p.gains.data(), static_cast<Eigen::Index>(p.gains.values()))) return "gains";
  if (p.covariance)
    for (const auto& S : *p.covariance)
      if (!S.allFinite()) return "covariance";
  if (p.noise_sigma && !std::isfinite(*p.noise_sigma)) return "noise_sigma";
  if (p.predicted_cost && !std::isfinite(*p.predicted_cost)) return "predicted_cost";
  if (!std::isfinite(p.details.solve_time_ms)) return "solve_time_ms";
  if (!std::isfinite(p.trigger_error)) return "trigger_error";
  return "";
}

StatusMessage Validate(const Request& r, const ModelShape& m) {
  Checker c;
  CheckNameLengths(c, r);
  c.BoundedVector("start", r.start, m.nx, kMaxAbsState) && c.BoundedVector("goal", r.goal, m.nx, kMaxAbsState);
  CheckScalars(c, r);
  CheckBoundsAndStart(c, r, m);
  CheckWeight(c, "weights.Q", r.weights.Q, m.nx, Definiteness::kSemi);
  CheckWeight(c, "weights.R", r.weights.R, m.nu, Definiteness::kPositive);
  CheckWeight(c, "weights.Qf", r.weights.Qf, m.nx, Definiteness::kSemi);
  CheckWeight(c, "weights.Wx", r.weights.Wx, m.nx, Definiteness::kSemi);
  CheckWeight(c, "weights.Wu", r.weights.Wu, m.nu, Definiteness::kPositive);
  CheckAngleWeights(c, r, m);
  CheckObstacles(c, r, m);
  CheckWarmStart(c, r, m);
  if (c.ok()) return {Status::kOk, ""};
  return {Status::kInvalidRequest, c.message()};
}

}  // namespace tlqr
