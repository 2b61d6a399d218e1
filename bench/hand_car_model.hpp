#pragma once
// The paper's car with hand-written derivatives: the model as it was before the models were
// defined once and differentiated automatically (docs/models.md). Kept here, outside the
// library, as the reference the benchmark compares the automatically differentiated car
// with (docs/benchmarks.md). Same equations, same bounds, same info.
#include <cmath>

#include "tlqr/models/fixed_size_model.hpp"

namespace tlqr::bench {

class HandCarModel final : public FixedSizeModel<HandCarModel, 3, 2> {
 public:
  explicit HandCarModel(double wheelbase) : L_(wheelbase) {}

  const ModelInfo& info() const override { return *FindModelInfo("car"); }

  void DerivativesRaw(double dt, const double* x, const double* u, const double* lambda,
                      double* A, double* B, double* H) const override {
    // The same entries as JacobiansT and WeightedHessianT, one evaluation of each sine
    // and cosine.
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

 private:
  friend class FixedSizeModel<HandCarModel, 3, 2>;
  template <class X, class U, class N>
  void StepT(double dt, const X& x, const U& u, N& next) const {
    const double v = u(0), phi = u(1), th = x(2);
    next(0) = x(0) + dt * v * std::cos(th);
    next(1) = x(1) + dt * v * std::sin(th);
    next(2) = th + dt * (v / L_) * (std::sin(phi) / std::cos(phi));
  }

  template <class X, class U, class MA, class MB>
  void JacobiansT(double dt, const X& x, const U& u, MA& A, MB& B) const {
    const double v = u(0), phi = u(1), th = x(2);
    const double c = std::cos(th), s = std::sin(th), cp = std::cos(phi), sp = std::sin(phi);
    A.setIdentity();
    A(0, 2) = -dt * v * s;
    A(1, 2) = dt * v * c;
    B.setZero();
    B(0, 0) = dt * c;
    B(1, 0) = dt * s;
    B(2, 0) = dt * (sp / cp) / L_;
    B(2, 1) = dt * v / (L_ * cp * cp);
  }

  // Variables z = (px, py, theta, v, phi) = indices 0..4.
  template <class X, class U, class Lam, class MH>
  void WeightedHessianT(double dt, const X& x, const U& u, const Lam& lambda, MH& H) const {
    const double v = u(0), phi = u(1), th = x(2);
    const double c = std::cos(th), s = std::sin(th), cp = std::cos(phi), sp = std::sin(phi);
    const double sec2 = 1.0 / (cp * cp);
    H.setZero();
    H(2, 2) = -dt * v * (lambda(0) * c + lambda(1) * s);
    H(2, 3) = H(3, 2) = dt * (-lambda(0) * s + lambda(1) * c);
    H(3, 4) = H(4, 3) = lambda(2) * dt * sec2 / L_;
    H(4, 4) = lambda(2) * dt * v / L_ * 2.0 * sec2 * (sp / cp);
  }

  double L_;
};


}  // namespace tlqr::bench
