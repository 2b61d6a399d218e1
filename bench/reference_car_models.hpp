#pragma once
// Two references for the library's car (core/models/car_model.cpp, whose derivatives come
// from the automatic differentiation of ad_model.hpp) in the benchmark (docs/benchmarks.md,
// "Models"):
//
// - HandCarModel: the Euler car with the hand-written step, A, B and weighted second
//   derivatives the library's car had before the fixed-size scalars of dual.hpp made the
//   automatic ones as fast in a solve;
// - EigenAdCarModel: the Euler car differentiated as the template did before dual.hpp, with
//   Eigen's AutoDiffScalar nested for the second derivatives.
#include <cmath>

#include <unsupported/Eigen/AutoDiff>

#include "tlqr/models/ad_model.hpp"

namespace tlqr::bench {

class HandCarModel final : public AdModel<HandCarModel, 3, 2> {
 public:
  explicit HandCarModel(double wheelbase) : AdModel(Integrator::kEuler), L_(wheelbase) {}

  const ModelInfo& info() const override { return *FindModelInfo("car"); }

  // x = (px, py, theta), u = (v, phi).
  template <class S>
  void Rate(const S* x, const S* u, S* xdot) const {
    using std::cos, std::sin, std::tan;
    xdot[0] = u[0] * cos(x[2]);
    xdot[1] = u[0] * sin(x[2]);
    xdot[2] = u[0] * tan(u[1]) / L_;
  }

  void StepRaw(double dt, const double* x, const double* u, double* next) const override {
    if (!Euler()) return AdModel::StepRaw(dt, x, u, next);
    const double v = u[0], phi = u[1], th = x[2];
    next[0] = x[0] + dt * v * std::cos(th);
    next[1] = x[1] + dt * v * std::sin(th);
    next[2] = th + dt * (v / L_) * (std::sin(phi) / std::cos(phi));
  }

  void JacobiansRaw(double dt, const double* x, const double* u, double* A,
                    double* B) const override {
    if (!Euler()) return AdModel::JacobiansRaw(dt, x, u, A, B);
    double H[25], lambda[3] = {0, 0, 0};
    EulerDerivatives(dt, x, u, lambda, A, B, H);
  }

  void WeightedHessianRaw(double dt, const double* x, const double* u, const double* lambda,
                          double* H) const override {
    if (!Euler()) return AdModel::WeightedHessianRaw(dt, x, u, lambda, H);
    double A[9], B[6];
    EulerDerivatives(dt, x, u, lambda, A, B, H);
  }

  void DerivativesRaw(double dt, const double* x, const double* u, const double* lambda,
                      double* A, double* B, double* H) const override {
    if (!Euler()) return AdModel::DerivativesRaw(dt, x, u, lambda, A, B, H);
    EulerDerivatives(dt, x, u, lambda, A, B, H);
  }

  void Step(double dt, const VecRef& x, const VecRef& u,
            Eigen::Ref<Eigen::VectorXd> next) const override {
    double n[3];
    StepRaw(dt, x.data(), u.data(), n);
    next = Eigen::Map<const Eigen::Vector3d>(n);
  }

  void Jacobians(double dt, const VecRef& x, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B) const override {
    Eigen::Matrix3d a;
    Eigen::Matrix<double, 3, 2> b;
    JacobiansRaw(dt, x.data(), u.data(), a.data(), b.data());
    A = a;
    B = b;
  }

  void WeightedHessian(double dt, const VecRef& x, const VecRef& u, const VecRef& lambda,
                       Eigen::Ref<Eigen::MatrixXd> H) const override {
    Eigen::Matrix<double, 5, 5> h;
    WeightedHessianRaw(dt, x.data(), u.data(), lambda.data(), h.data());
    H = h;
  }

 private:
  bool Euler() const { return integrator() == Integrator::kEuler; }

  // The Euler step's A, B and weighted second derivatives over z = (px, py, theta, v, phi)
  // (docs/models.md, car), one evaluation of each sine and cosine.
  void EulerDerivatives(double dt, const double* x, const double* u, const double* lambda,
                        double* A, double* B, double* H) const {
    const double v = u[0], phi = u[1], th = x[2];
    const double c = std::cos(th), s = std::sin(th), cp = std::cos(phi), sp = std::sin(phi);
    const double sec2 = 1.0 / (cp * cp), tp = sp / cp;
    Eigen::Map<Eigen::Matrix3d> a(A);
    Eigen::Map<Eigen::Matrix<double, 3, 2>> b(B);
    Eigen::Map<Eigen::Matrix<double, 5, 5>> h(H);
    a.setIdentity();
    a(0, 2) = -dt * v * s;
    a(1, 2) = dt * v * c;
    b.setZero();
    b(0, 0) = dt * c;
    b(1, 0) = dt * s;
    b(2, 0) = dt * tp / L_;
    b(2, 1) = dt * v / (L_ * cp * cp);
    h.setZero();
    h(2, 2) = -dt * v * (lambda[0] * c + lambda[1] * s);
    h(2, 3) = h(3, 2) = dt * (-lambda[0] * s + lambda[1] * c);
    h(3, 4) = h(4, 3) = lambda[2] * dt * sec2 / L_;
    h(4, 4) = lambda[2] * dt * v / L_ * 2.0 * sec2 * tp;
  }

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
  HandCarModel step_;
};

}  // namespace tlqr::bench
