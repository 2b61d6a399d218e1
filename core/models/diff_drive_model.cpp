// Differential drive, docs/models.md: state (px, py, theta, v, omega), control
// (a, alpha): the speed and the turn rate are states, driven by their accelerations.
#include <cmath>
#include <limits>

#include "tlqr/models/ad_model.hpp"

namespace tlqr {
namespace {

class DiffDriveModel final : public AdModel<DiffDriveModel, 5, 2> {
 public:
  using AdModel::AdModel;

  const ModelInfo& info() const override;

  // x = (px, py, theta, v, omega), u = (a, alpha).
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    using std::cos, std::sin;
    xdot[0] = x[3] * cos(x[2]);
    xdot[1] = x[3] * sin(x[2]);
    xdot[2] = x[4];
    xdot[3] = u[0];
    xdot[4] = u[1];
  }
};

}  // namespace

const ModelInfo& DiffDriveModelInfo() {
  static const ModelInfo info = [] {
    constexpr double inf = std::numeric_limits<double>::infinity();
    ModelInfo m;
    m.name = "diff_drive";
    m.nx = 5;
    m.nu = 2;
    m.default_dt = 0.7;
    m.u_min = Eigen::Vector2d(-0.5, -1.0);
    m.u_max = Eigen::Vector2d(0.5, 1.0);
    m.x_min = (Eigen::VectorXd(5) << -inf, -inf, -inf, -0.6, -1.0).finished();
    m.x_max = (Eigen::VectorXd(5) << inf, inf, inf, 0.6, 1.0).finished();
    m.state_names = {"px", "py", "theta", "v", "omega"};
    m.angle_states = {2};
    m.control_names = {"a", "alpha"};
    return m;
  }();
  return info;
}

const ModelInfo& DiffDriveModel::info() const { return DiffDriveModelInfo(); }

std::unique_ptr<Model> MakeDiffDriveModel(const std::map<std::string, double>&,
                                          Integrator integrator) {
  return std::make_unique<DiffDriveModel>(integrator);
}

}  // namespace tlqr
