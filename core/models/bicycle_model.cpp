// Kinematic bicycle, docs/models.md: state (px, py, theta, v, delta), control (a, sigma);
// the speed and the steering angle are states, so both change continuously and the
// steering rate is bounded.
#include <cmath>
#include <limits>

#include "tlqr/models/ad_model.hpp"
#include "tlqr/models/model_params.hpp"

namespace tlqr {
namespace {

class BicycleModel final : public AdModel<BicycleModel, 5, 2> {
 public:
  BicycleModel(double wheelbase, Integrator integrator) : AdModel(integrator), L_(wheelbase) {}

  const ModelInfo& info() const override;

  // x = (px, py, theta, v, delta), u = (a, sigma).
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    using std::cos, std::sin, std::tan;
    xdot[0] = x[3] * cos(x[2]);
    xdot[1] = x[3] * sin(x[2]);
    xdot[2] = x[3] * tan(x[4]) / L_;
    xdot[3] = u[0];
    xdot[4] = u[1];
  }

 private:
  double L_;
};

}  // namespace

const ModelInfo& BicycleModelInfo() {
  static const ModelInfo info = [] {
    constexpr double inf = std::numeric_limits<double>::infinity();
    ModelInfo m;
    m.name = "bicycle";
    m.nx = 5;
    m.nu = 2;
    m.default_dt = 0.7;
    m.u_min = Eigen::Vector2d(-0.5, -1.0);
    m.u_max = Eigen::Vector2d(0.5, 1.0);
    m.x_min = (Eigen::VectorXd(5) << -inf, -inf, -inf, -0.6, -1.0).finished();
    m.x_max = (Eigen::VectorXd(5) << inf, inf, inf, 0.6, 1.0).finished();
    m.param_defaults = {{"wheelbase", 0.5}};
    m.param_ranges = {{"wheelbase", {1e-3, 1e3}}};  // metres, as the car's
    m.state_names = {"px", "py", "theta", "v", "delta"};
    m.angle_states = {2};
    m.control_names = {"a", "sigma"};
    return m;
  }();
  return info;
}

const ModelInfo& BicycleModel::info() const { return BicycleModelInfo(); }

std::unique_ptr<Model> MakeBicycleModel(const std::map<std::string, double>& params,
                                        Integrator integrator) {
  return std::make_unique<BicycleModel>(
      internal::RangeParam(params, "wheelbase", BicycleModelInfo()), integrator);
}

}  // namespace tlqr
