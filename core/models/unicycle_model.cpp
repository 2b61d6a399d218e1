// Unicycle, docs/models.md: state (px, py, theta), control (v, omega).
#include <cmath>

#include "tlqr/models/ad_model.hpp"

namespace tlqr {
namespace {

class UnicycleModel final : public AdModel<UnicycleModel, 3, 2> {
 public:
  using AdModel::AdModel;

  const ModelInfo& info() const override;

  // x = (px, py, theta), u = (v, omega).
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    using std::cos, std::sin;
    xdot[0] = u[0] * cos(x[2]);
    xdot[1] = u[0] * sin(x[2]);
    xdot[2] = u[1];
  }
};

}  // namespace

const ModelInfo& UnicycleModelInfo() {
  static const ModelInfo info = [] {
    ModelInfo m;
    m.name = "unicycle";
    m.nx = 3;
    m.nu = 2;
    m.default_dt = 0.7;
    m.u_min = Eigen::Vector2d(-0.6, -1.0);
    m.u_max = Eigen::Vector2d(0.6, 1.0);
    m.state_names = {"px", "py", "theta"};
    m.angle_states = {2};
    m.control_names = {"v", "omega"};
    return m;
  }();
  return info;
}

const ModelInfo& UnicycleModel::info() const { return UnicycleModelInfo(); }

std::unique_ptr<Model> MakeUnicycleModel(const std::map<std::string, double>&,
                                         Integrator integrator) {
  return std::make_unique<UnicycleModel>(integrator);
}

}  // namespace tlqr
