// Planar double integrator, docs/models.md: state (px, py, vx, vy), control (ax, ay),
// p' = v, v' = a; with explicit Euler p+ = p + dt v, v+ = v + dt a (no dt^2/2 term), with
// RK4 the exact discretization.
#include "tlqr/models/ad_model.hpp"

namespace tlqr {
namespace {

class DoubleIntegrator2dModel final : public AdModel<DoubleIntegrator2dModel, 4, 2> {
 public:
  using AdModel::AdModel;

  const ModelInfo& info() const override;

  // x = (px, py, vx, vy), u = (ax, ay).
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    xdot[0] = x[2];
    xdot[1] = x[3];
    xdot[2] = u[0];
    xdot[3] = u[1];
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

std::unique_ptr<Model> MakeDoubleIntegrator2dModel(const std::map<std::string, double>&,
                                                   Integrator integrator) {
  return std::make_unique<DoubleIntegrator2dModel>(integrator);
}

}  // namespace tlqr
