// The paper's car-like robot (LaValle's kinematic car), PROBLEM.md section 1.
// State (px, py, theta), control (v, phi), wheelbase L.
#include <cmath>

#include "models/model.hpp"
#include "models/model_params.hpp"

namespace tlqr {
namespace {

class CarModel final : public Model {
 public:
  explicit CarModel(double wheelbase) : L_(wheelbase) {}

  const ModelInfo& info() const override;

  void Step(double dt, const VecRef& x, const VecRef& u,
            Eigen::Ref<Eigen::VectorXd> next) const override {
    const double v = u(0), phi = u(1), th = x(2);
    next(0) = x(0) + dt * v * std::cos(th);
    next(1) = x(1) + dt * v * std::sin(th);
    next(2) = th + dt * (v / L_) * std::tan(phi);
  }

  void Jacobians(double dt, const VecRef& x, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B) const override {
    const double v = u(0), phi = u(1), th = x(2);
    const double c = std::cos(th), s = std::sin(th), cp = std::cos(phi);
    A.setIdentity();
    A(0, 2) = -dt * v * s;
    A(1, 2) = dt * v * c;
    B.setZero();
    B(0, 0) = dt * c;
    B(1, 0) = dt * s;
    B(2, 0) = dt * std::tan(phi) / L_;
    B(2, 1) = dt * v / (L_ * cp * cp);
  }

  // Variables z = (px, py, theta, v, phi) = indices 0..4.
  void WeightedHessian(double dt, const VecRef& x, const VecRef& u, const VecRef& lambda,
                       Eigen::Ref<Eigen::MatrixXd> H) const override {
    const double v = u(0), phi = u(1), th = x(2);
    const double c = std::cos(th), s = std::sin(th);
    const double sec2 = 1.0 / (std::cos(phi) * std::cos(phi));
    H.setZero();
    H(2, 2) = -dt * v * (lambda(0) * c + lambda(1) * s);
    H(2, 3) = H(3, 2) = dt * (-lambda(0) * s + lambda(1) * c);
    H(3, 4) = H(4, 3) = lambda(2) * dt * sec2 / L_;
    H(4, 4) = lambda(2) * dt * v / L_ * 2.0 * sec2 * std::tan(phi);
  }

 private:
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
    m.state_names = {"px", "py", "theta"};
    m.control_names = {"v", "phi"};
    return m;
  }();
  return info;
}

const ModelInfo& CarModel::info() const { return CarModelInfo(); }

std::unique_ptr<Model> MakeCarModel(const std::map<std::string, double>& params) {
  return std::make_unique<CarModel>(internal::PositiveParam(params, "wheelbase", 0.5));
}

}  // namespace tlqr
