// The paper's car-like robot (LaValle's kinematic car), docs/models.md.
// State (px, py, theta), control (v, phi), wheelbase L.
#include <cmath>

#include "tlqr/models/ad_model.hpp"
#include "tlqr/models/model_params.hpp"

namespace tlqr {
namespace {

// Every derivative, with both integrators, comes from the automatic differentiation of the
// template (ad_model.hpp). The hand-written ones of the Euler step that the car had make a
// riccati solve a few per cent faster only (docs/benchmarks.md, "Models"); the benchmark keeps
// them as a reference.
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
