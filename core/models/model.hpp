#pragma once
/// @file model.hpp
/// The process model interface (docs/models.md): x_{t+1} = f(x_t, u_t), the model's
/// continuous dynamics integrated over the period dt (explicit Euler or RK4), its exact
/// Jacobians and second derivatives, and its default bounds.
///
/// A Model is immutable after construction (its parameters are fixed) and safe to share
/// between threads. All evaluation methods write into caller-owned storage and never
/// allocate, so solvers can call them in their inner loops.

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tlqr {

using VecRef = Eigen::Ref<const Eigen::VectorXd>;

/// How a continuous model x' = f(x, u) becomes the step x_{t+1} (docs/models.md
/// "Integrators"): explicit Euler x + dt f (the paper's, the default) or classical RK4.
enum class Integrator { kEuler, kRk4 };

/// "euler" or "rk4".
const char* IntegratorName(Integrator integrator);

/// Static facts about a model, enough to validate a request against it.
struct ModelInfo {
  std::string name;
  int nx = 0;
  int nu = 0;
  double default_dt = 0;
  Eigen::VectorXd u_min, u_max;                 ///< default control bounds (nu)
  std::map<std::string, double> param_defaults;  ///< every accepted parameter
  /// The range [min, max] of every parameter (docs/models.md): inside it the model's
  /// equations stay numerically meaningful; a request outside it is invalid.
  std::map<std::string, std::pair<double, double>> param_ranges;
  std::vector<std::string> state_names;         ///< nx names, e.g. px, py, theta
  std::vector<std::string> control_names;       ///< nu names
  bool planar_position = true;  ///< px, py are states 0 and 1 (obstacles allowed)
  /// Indices of the states that are angles in radians (2 pi periodic): the cost can
  /// measure their error on the circle (docs/problem.md "Angle states").
  std::vector<int> angle_states;
  /// Default state bounds (nx each, +-infinity where unbounded); empty: none. A request's
  /// bounds.x_min / x_max replace them.
  Eigen::VectorXd x_min, x_max;
};

class Model {
 public:
  virtual ~Model() = default;

  virtual const ModelInfo& info() const = 0;
  int nx() const { return info().nx; }
  int nu() const { return info().nu; }
  /// The integrator of the step (fixed when the model is made).
  virtual Integrator integrator() const { return Integrator::kEuler; }

  /// next = f(x, u) with period dt. @pre x.size() == nx, u.size() == nu, next.size() == nx.
  virtual void Step(double dt, const VecRef& x, const VecRef& u,
                    Eigen::Ref<Eigen::VectorXd> next) const = 0;

  /// A = df/dx (nx x nx) and B = df/du (nx x nu) at (x, u).
  virtual void Jacobians(double dt, const VecRef& x, const VecRef& u,
                         Eigen::Ref<Eigen::MatrixXd> A,
                         Eigen::Ref<Eigen::MatrixXd> B) const = 0;

  /// H = sum_i lambda_i * d^2 f_i / d(x,u)^2, a symmetric (nx+nu) x (nx+nu) matrix over the
  /// stacked variable (x, u). Used for the Hessian of the Lagrangian.
  virtual void WeightedHessian(double dt, const VecRef& x, const VecRef& u,
                               const VecRef& lambda,
                               Eigen::Ref<Eigen::MatrixXd> H) const = 0;

  /// The same three functions on contiguous arrays, for solvers' inner loops (no Eigen::Ref,
  /// fixed sizes inside the model): x (nx), u (nu), lambda (nx), next (nx); A (nx x nx),
  /// B (nx x nu) and H ((nx+nu) x (nx+nu)) column-major without padding. The defaults map
  /// the arrays and call the functions above; the registered models override them.
  virtual void StepRaw(double dt, const double* x, const double* u, double* next) const;
  virtual void JacobiansRaw(double dt, const double* x, const double* u, double* A,
                            double* B) const;
  virtual void WeightedHessianRaw(double dt, const double* x, const double* u,
                                  const double* lambda, double* H) const;
  /// JacobiansRaw and WeightedHessianRaw at the same point in one call (shared terms).
  virtual void DerivativesRaw(double dt, const double* x, const double* u,
                              const double* lambda, double* A, double* B, double* H) const;
};

/// Builds a model with the given parameters (missing ones take their defaults).
/// @throws std::invalid_argument naming the parameter when one is unknown or out of range.
using ModelFactory = std::unique_ptr<Model> (*)(const std::map<std::string, double>& params,
                                                Integrator integrator);

/// Facts about a registered model; nullptr when no model has this name.
const ModelInfo* FindModelInfo(std::string_view name);

/// Names of all registered models, comma separated (for error messages).
std::string ModelNames();

/// Creates a registered model, stepped with `integrator`.
/// @throws std::invalid_argument for an unknown name or parameter (message says which).
std::unique_ptr<Model> MakeModel(std::string_view name,
                                 const std::map<std::string, double>& params = {},
                                 Integrator integrator = Integrator::kEuler);

}  // namespace tlqr
