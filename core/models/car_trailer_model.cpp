// The car pulling one trailer, docs/models.md: state (px, py, theta, psi), control
// (v, phi). (px, py, theta) is the car as in the car model; psi = theta - theta_trailer is
// the hitch angle, bounded so that the pair does not jackknife. The trailer is hitched at
// the car's rear axle, its axle `hitch_length` behind the hitch.
#include <cmath>
#include <limits>

#include "tlqr/models/ad_model.hpp"
#include "tlqr/models/model_params.hpp"

namespace tlqr {
namespace {

class CarTrailerModel final : public AdModel<CarTrailerModel, 4, 2> {
 public:
  CarTrailerModel(double wheelbase, double hitch_length, Integrator integrator)
      : AdModel(integrator), L_(wheelbase), d_(hitch_length) {}

  const ModelInfo& info() const override;

  // x = (px, py, theta, psi), u = (v, phi).
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    using std::cos, std::sin, std::tan;
    xdot[0] = u[0] * cos(x[2]);
    xdot[1] = u[0] * sin(x[2]);
    xdot[2] = u[0] * tan(u[1]) / L_;
    xdot[3] = xdot[2] - u[0] * sin(x[3]) / d_;
  }

 private:
  double L_, d_;
};

}  // namespace

const ModelInfo& CarTrailerModelInfo() {
  static const ModelInfo info = [] {
    constexpr double inf = std::numeric_limits<double>::infinity();
    ModelInfo m;
    m.name = "car_trailer";
    m.nx = 4;
    m.nu = 2;
    m.default_dt = 0.7;
    m.u_min = Eigen::Vector2d(-0.6, -1.5);
    m.u_max = Eigen::Vector2d(0.6, 1.5);
    m.x_min = (Eigen::VectorXd(4) << -inf, -inf, -inf, -1.0).finished();
    m.x_max = (Eigen::VectorXd(4) << inf, inf, inf, 1.0).finished();
    m.param_defaults = {{"wheelbase", 0.5}, {"hitch_length", 0.5}};
    m.param_ranges = {{"wheelbase", {1e-3, 1e3}}, {"hitch_length", {1e-3, 1e3}}};  // metres
    m.state_names = {"px", "py", "theta", "psi"};
    m.angle_states = {2};
    m.control_names = {"v", "phi"};
    return m;
  }();
  return info;
}

const ModelInfo& CarTrailerModel::info() const { return CarTrailerModelInfo(); }

std::unique_ptr<Model> MakeCarTrailerModel(const std::map<std::string, double>& params,
                                           Integrator integrator) {
  const ModelInfo& info = CarTrailerModelInfo();
  return std::make_unique<CarTrailerModel>(internal::RangeParam(params, "wheelbase", info),
                                           internal::RangeParam(params, "hitch_length", info),
                                           integrator);
}

}  // namespace tlqr
