// Planar double integrator, PROBLEM.md section 1: state (px, py, vx, vy), control (ax, ay),
// explicit Euler p' = p + dt v, v' = v + dt a (no dt^2/2 term).
#include "models/model.hpp"

namespace tlqr {
namespace {

class DoubleIntegrator2dModel final : public Model {
 public:
  const ModelInfo& info() const override;

  void Step(double dt, const VecRef& x, const VecRef& u,
            Eigen::Ref<Eigen::VectorXd> next) const override {
    next.head<2>() = x.head<2>() + dt * x.tail<2>();
    next.tail<2>() = x.tail<2>() + dt * u;
  }

  void Jacobians(double dt, const VecRef&, const VecRef&, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B) const override {
    A.setIdentity();
    A(0, 2) = dt;
    A(1, 3) = dt;
    B.setZero();
    B(2, 0) = dt;
    B(3, 1) = dt;
  }

  void WeightedHessian(double, const VecRef&, const VecRef&, const VecRef&,
                       Eigen::Ref<Eigen::MatrixXd> H) const override {
    H.setZero();
  }
};

}  // namespace

const ModelInfo& DoubleIntegrator2dModelInfo() {
  static const ModelInfo info = [] {
    ModelInfo m;
    m.name = "double_integrator_2d";
    m.nx = 4;
    m.nu = 2;
    m.default_dt = 0.7;
    m.u_min = Eigen::Vector2d(-0.5, -0.5);
    m.u_max = Eigen::Vector2d(0.5, 0.5);
    m.state_names = {"px", "py", "vx", "vy"};
    m.control_names = {"ax", "ay"};
    return m;
  }();
  return info;
}

const ModelInfo& DoubleIntegrator2dModel::info() const { return DoubleIntegrator2dModelInfo(); }

std::unique_ptr<Model> MakeDoubleIntegrator2dModel(const std::map<std::string, double>&) {
  return std::make_unique<DoubleIntegrator2dModel>();
}

}  // namespace tlqr
