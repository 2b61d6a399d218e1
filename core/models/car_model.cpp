// The paper's car-like robot (LaValle's kinematic car), docs/models.md.
// State (px, py, theta), control (v, phi), wheelbase L.
#include <cmath>

#include "tlqr/models/ad_model.hpp"
#include "tlqr/models/model_params.hpp"

namespace tlqr {
namespace {

// With "rk4" every derivative comes from the automatic differentiation of the step. With
// "euler" (the paper's step, what nearly every request uses) the step and its derivatives are
// the hand-written ones below (docs/benchmarks.md, "Models", compares them with the
// automatic ones). The generic model test checks both against central differences.
class CarModel final : public AdModel<CarModel, 3, 2> {
 public:
  CarModel(double wheelbase, Integrator integrator) : AdModel(integrator), L_(wheelbase) {}

  const ModelInfo& info() const override;

  // x = (px, py, theta), u = (v, phi).
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    using std::cos, std::sin, std::tan;
    xdot[0] = u[0] * cos(x[2]);
    xdot[1] = u[0] * sin(x[2]);
    xdot[2] = u[0] * tan(u[1]) / L_;
  }

  void StepRaw(double dt, const double* x, const double* u, double* next) const override {
    if (!Euler()) return AdModel::StepRaw(dt, x, u, next);
    const double v = u[0], phi = u[1], th = x[2];
    next[0] = x[0] + dt * v * std::cos(th);
    next[1] = x[1] + dt * v * std::sin(th);
    next[2] = th + dt * (v / L_) * (std::sin(phi) / std::cos(phi));
  }

  void JacobiansRaw(double dt, const double* x, const double* u, double* A,
                    double* B) const override {
    if (!Euler()) return AdModel::JacobiansRaw(dt, x, u, A, B);
    double H[25], lambda[3] = {0, 0, 0};
    EulerDerivatives(dt, x, u, lambda, A, B, H);
  }

  void WeightedHessianRaw(double dt, const double* x, const double* u, const double* lambda,
                          double* H) const override {
    if (!Euler()) return AdModel::WeightedHessianRaw(dt, x, u, lambda, H);
    double A[9], B[6];
    EulerDerivatives(dt, x, u, lambda, A, B, H);
  }

  void DerivativesRaw(double dt, const double* x, const double* u, const double* lambda,
                      double* A, double* B, double* H) const override {
    if (!Euler()) return AdModel::DerivativesRaw(dt, x, u, lambda, A, B, H);
    EulerDerivatives(dt, x, u, lambda, A, B, H);
  }

  void Step(double dt, const VecRef& x, const VecRef& u,
            Eigen::Ref<Eigen::VectorXd> next) const override {
    double n[3];
    StepRaw(dt, x.data(), u.data(), n);
    next = Eigen::Map<const Eigen::Vector3d>(n);
  }

  void Jacobians(double dt, const VecRef& x, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B) const override {
    Eigen::Matrix3d a;
    Eigen::Matrix<double, 3, 2> b;
    JacobiansRaw(dt, x.data(), u.data(), a.data(), b.data());
    A = a;
    B = b;
  }

  void WeightedHessian(double dt, const VecRef& x, const VecRef& u, const VecRef& lambda,
                       Eigen::Ref<Eigen::MatrixXd> H) const override {
    Eigen::Matrix<double, 5, 5> h;
    WeightedHessianRaw(dt, x.data(), u.data(), lambda.data(), h.data());
    H = h;
  }

 private:
  bool Euler() const { return integrator() == Integrator::kEuler; }

  // The Euler step's A, B and weighted second derivatives over z = (px, py, theta, v, phi)
  // (docs/models.md, car), one evaluation of each sine and cosine.
  void EulerDerivatives(double dt, const double* x, const double* u, const double* lambda,
                        double* A, double* B, double* H) const {
    const double v = u[0], phi = u[1], th = x[2];
    const double c = std::cos(th), s = std::sin(th), cp = std::cos(phi), sp = std::sin(phi);
    const double sec2 = 1.0 / (cp * cp), tp = sp / cp;
    Eigen::Map<Eigen::Matrix3d> a(A);
    Eigen::Map<Eigen::Matrix<double, 3, 2>> b(B);
    Eigen::Map<Eigen::Matrix<double, 5, 5>> h(H);
    a.setIdentity();
    a(0, 2) = -dt * v * s;
    a(1, 2) = dt * v * c;
    b.setZero();
    b(0, 0) = dt * c;
    b(1, 0) = dt * s;
    b(2, 0) = dt * tp / L_;
    b(2, 1) = dt * v / (L_ * cp * cp);
    h.setZero();
    h(2, 2) = -dt * v * (lambda[0] * c + lambda[1] * s);
    h(2, 3) = h(3, 2) = dt * (-lambda[0] * s + lambda[1] * c);
    h(3, 4) = h(4, 3) = lambda[2] * dt * sec2 / L_;
    h(4, 4) = lambda[2] * dt * v / L_ * 2.0 * sec2 * tp;
  }

  double L_;
};

}  // namespace

const ModelInfo& CarModelInfo() {
  static const ModelInfo info = [] {
    ModelInfo m;
    m.name = "car";
    m.nx = 3;
    m.nu = 2;
    m.default_dt = 0.7;
    m.u_min = Eigen::Vector2d(-0.6, -1.5);
    m.u_max = Eigen::Vector2d(0.6, 1.5);
    m.param_defaults = {{"wheelbase", 0.5}};
    // Metres. Shorter than a millimetre or longer than a kilometre, the steering term
    // v tan(phi) / L dwarfs or vanishes beside the rest of the dynamics.
    m.param_ranges = {{"wheelbase", {1e-3, 1e3}}};
    m.state_names = {"px", "py", "theta"};
    m.angle_states = {2};
    m.control_names = {"v", "phi"};
    return m;
  }();
  return info;
}

const ModelInfo& CarModel::info() const { return CarModelInfo(); }

std::unique_ptr<Model> MakeCarModel(const std::map<std::string, double>& params,
                                    Integrator integrator) {
  return std::make_unique<CarModel>(internal::RangeParam(params, "wheelbase", CarModelInfo()),
                                    integrator);
}

}  // namespace tlqr
