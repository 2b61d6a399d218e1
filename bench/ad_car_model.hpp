#pragma once
// The paper's car with every derivative from automatic differentiation (the models' generic
// template, docs/models.md "Adding a model"), also for the Euler step, where the library's
// car uses hand-written ones. The benchmark compares the two (docs/benchmarks.md, "Models").
#include <cmath>

#include "tlqr/models/ad_model.hpp"

namespace tlqr::bench {

class AdCarModel final : public AdModel<AdCarModel, 3, 2> {
 public:
  explicit AdCarModel(double wheelbase) : AdModel(Integrator::kEuler), L_(wheelbase) {}
  const ModelInfo& info() const override { return *FindModelInfo("car"); }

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

}  // namespace tlqr::bench
