#pragma once
// The paper's car with every derivative from automatic differentiation (the models' generic
// template, docs/models.md "Adding a model"), also for the Euler step, where the library's
// car uses hand-written ones; and the same car differentiated as the template did before
// dual.hpp, with Eigen's AutoDiffScalar nested for the second derivatives. The benchmark
// compares the three (docs/benchmarks.md, "Models").
#include <cmath>

#include <unsupported/Eigen/AutoDiff>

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

/// The Euler car's derivatives with nested Eigen::AutoDiffScalar (the former template).
class EigenAdCarModel final : public Model {
 public:
  static constexpr int kNz = 5;
  using Ad1 = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNz, 1>>;
  using Ad2 = Eigen::AutoDiffScalar<Eigen::Matrix<Ad1, kNz, 1>>;

  explicit EigenAdCarModel(double wheelbase) : L_(wheelbase), step_(wheelbase) {}
  const ModelInfo& info() const override { return *FindModelInfo("car"); }

  void Step(double dt, const VecRef& x, const VecRef& u, Eigen::Ref<Eigen::VectorXd> next) const override {
    step_.Step(dt, x, u, next);
  }
  void Jacobians(double dt, const VecRef& x, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B) const override {
    Eigen::Matrix<double, kNz, kNz> h;
    Eigen::Matrix3d a;
    Eigen::Matrix<double, 3, 2> b;
    const double lambda[3] = {0, 0, 0};
    DerivativesRaw(dt, x.data(), u.data(), lambda, a.data(), b.data(), h.data());
    A = a;
    B = b;
  }
  void WeightedHessian(double dt, const VecRef& x, const VecRef& u, const VecRef& lambda,
                       Eigen::Ref<Eigen::MatrixXd> H) const override {
    Eigen::Matrix<double, kNz, kNz> h;
    Eigen::Matrix3d a;
    Eigen::Matrix<double, 3, 2> b;
    DerivativesRaw(dt, x.data(), u.data(), lambda.data(), a.data(), b.data(), h.data());
    H = h;
  }
  void StepRaw(double dt, const double* x, const double* u, double* next) const override {
    step_.StepRaw(dt, x, u, next);
  }

  void DerivativesRaw(double dt, const double* x, const double* u, const double* lambda, double* A, double* B,
                      double* H) const override {
    auto seed = [](double v, int k) {
      Eigen::Matrix<Ad1, kNz, 1> d;
      for (int a = 0; a < kNz; ++a) d(a) = Ad1(a == k ? 1.0 : 0.0);
      return Ad2(Ad1(v, kNz, k), d);
    };
    Ad2 z[kNz], out[3];
    for (int i = 0; i < 3; ++i) z[i] = seed(x[i], i);
    for (int j = 0; j < 2; ++j) z[3 + j] = seed(u[j], 3 + j);
    const Ad2 h = Ad2(Ad1(dt));
    using std::cos, std::sin, std::tan;
    out[0] = z[0] + h * (z[3] * cos(z[2]));
    out[1] = z[1] + h * (z[3] * sin(z[2]));
    out[2] = z[2] + h * (z[3] * tan(z[4]) / Ad2(Ad1(L_)));
    for (int i = 0; i < 3; ++i) {
      const auto& g = out[i].value().derivatives();
      for (int k = 0; k < 3; ++k) A[i + 3 * k] = g(k);
      for (int k = 0; k < 2; ++k) B[i + 3 * k] = g(3 + k);
    }
    for (int b = 0; b < kNz; ++b) {
      for (int a = b; a < kNz; ++a) {
        double s = 0;
        for (int i = 0; i < 3; ++i) s += lambda[i] * out[i].derivatives()(a).derivatives()(b);
        H[a + kNz * b] = s;
        H[b + kNz * a] = s;
      }
    }
  }

 private:
  double L_;
  AdCarModel step_;
};

}  // namespace tlqr::bench
