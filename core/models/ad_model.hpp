#pragma once
/// @file ad_model.hpp
/// A model written once (docs/models.md "Adding a model"). The derived class gives its
/// continuous dynamics x' = f(x, u) as one template on the scalar type,
///
///     template <class S> void Rate(const S* x, const S* u, S* xdot) const;
///
/// (x: NX values, u: NU values, xdot: NX values; call sin, cos, ... unqualified after
/// `using std::sin;` so that the automatic-differentiation scalars find theirs). AdModel
/// integrates it over the period dt with the model's integrator (explicit Euler or
/// classical RK4) and differentiates that step exactly in forward mode with the fixed-size
/// scalars of dual.hpp: Dual (first derivatives) for A and B, HyperDual (first derivatives
/// and the upper triangle of the second) for the weighted second derivatives. No derivative
/// is written by hand; the derivatives of the RK4 step are those of the RK4 step itself, not
/// of f.

#include <Eigen/Core>

#include "tlqr/models/dual.hpp"
#include "tlqr/models/model.hpp"

namespace tlqr {

template <class Derived, int NX, int NU>
class AdModel : public Model {
 public:
  static constexpr int kNz = NX + NU;
  /// First order: value and the kNz partial derivatives over z = (x, u).
  using Ad1 = Dual<kNz>;
  /// Second order: value, first derivatives and the upper triangle of the second.
  using Ad2 = HyperDual<kNz>;

  explicit AdModel(Integrator integrator) : integrator_(integrator) {}

  Integrator integrator() const override { return integrator_; }

  /// The step x_{t+1} in any scalar type (double for Step, Ad1 / Ad2 for the derivatives).
  template <class S>
  void StepS(double dt, const S* x, const S* u, S* next) const {
    const Derived& d = static_cast<const Derived&>(*this);
    const double h = dt;
    S k1[NX];
    d.Rate(x, u, k1);
    if (integrator_ == Integrator::kEuler) {
      TLQR_UNROLL
      for (int i = 0; i < NX; ++i) next[i] = x[i] + h * k1[i];
      return;
    }
    const double half = 0.5 * dt, sixth = dt / 6.0, two = 2.0;
    S k2[NX], k3[NX], k4[NX], y[NX];
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) y[i] = x[i] + half * k1[i];
    d.Rate(y, u, k2);
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) y[i] = x[i] + half * k2[i];
    d.Rate(y, u, k3);
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) y[i] = x[i] + h * k3[i];
    d.Rate(y, u, k4);
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) next[i] = x[i] + sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
  }

  // --- the raw-array forms (the riccati backend's inner loops) ---
  void StepRaw(double dt, const double* x, const double* u, double* next) const override {
    StepS<double>(dt, x, u, next);
  }

  TLQR_FLATTEN void JacobiansRaw(double dt, const double* x, const double* u, double* A,
                                 double* B) const override {
    Ad1 ax[NX], au[NU], an[NX];
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) ax[i] = Ad1::Variable(x[i], i);
    TLQR_UNROLL
    for (int j = 0; j < NU; ++j) au[j] = Ad1::Variable(u[j], NX + j);
    StepS<Ad1>(dt, ax, au, an);
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) {
      TLQR_UNROLL
      for (int k = 0; k < NX; ++k) A[i + NX * k] = an[i].g[k];
      TLQR_UNROLL
      for (int k = 0; k < NU; ++k) B[i + NX * k] = an[i].g[NX + k];
    }
  }

  void WeightedHessianRaw(double dt, const double* x, const double* u, const double* lambda,
                          double* H) const override {
    Derivatives(dt, x, u, lambda, nullptr, nullptr, H);
  }

  void DerivativesRaw(double dt, const double* x, const double* u, const double* lambda,
                      double* A, double* B, double* H) const override {
    Derivatives(dt, x, u, lambda, A, B, H);
  }

  // --- the Eigen::Ref forms ---
  void Step(double dt, const VecRef& x, const VecRef& u,
            Eigen::Ref<Eigen::VectorXd> next) const override {
    double n[NX];
    StepS<double>(dt, x.data(), u.data(), n);
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) next(i) = n[i];
  }

  void Jacobians(double dt, const VecRef& x, const VecRef& u, Eigen::Ref<Eigen::MatrixXd> A,
                 Eigen::Ref<Eigen::MatrixXd> B) const override {
    Eigen::Matrix<double, NX, NX> a;
    Eigen::Matrix<double, NX, NU> b;
    JacobiansRaw(dt, x.data(), u.data(), a.data(), b.data());
    A = a;
    B = b;
  }

  void WeightedHessian(double dt, const VecRef& x, const VecRef& u, const VecRef& lambda,
                       Eigen::Ref<Eigen::MatrixXd> H) const override {
    Eigen::Matrix<double, kNz, kNz> h;
    Derivatives(dt, x.data(), u.data(), lambda.data(), nullptr, nullptr, h.data());
    H = h;
  }

 private:
  // One forward pass in HyperDual: out[i].g is row i of (A B), out[i].h the upper triangle
  // of d^2 f_i / dz^2. H is the weighted sum, mirrored (exactly symmetric).
  TLQR_FLATTEN void Derivatives(double dt, const double* x, const double* u, const double* lambda,
                                double* A, double* B, double* H) const {
    Ad2 zx[NX], zu[NU], out[NX];
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) zx[i] = Ad2::Variable(x[i], i);
    TLQR_UNROLL
    for (int j = 0; j < NU; ++j) zu[j] = Ad2::Variable(u[j], NX + j);
    StepS<Ad2>(dt, zx, zu, out);
    if (A) {
      TLQR_UNROLL
      for (int i = 0; i < NX; ++i) {
        TLQR_UNROLL
        for (int k = 0; k < NX; ++k) A[i + NX * k] = out[i].g[k];
        TLQR_UNROLL
        for (int k = 0; k < NU; ++k) B[i + NX * k] = out[i].g[NX + k];
      }
    }
    double w[Ad2::kTriangle] = {};
    TLQR_UNROLL
    for (int i = 0; i < NX; ++i) {
      TLQR_UNROLL
      for (int k = 0; k < Ad2::kTriangle; ++k) w[k] += lambda[i] * out[i].h[k];
    }
    int k = 0;
    TLQR_UNROLL
    for (int a = 0; a < kNz; ++a) {
      TLQR_UNROLL
      for (int b = a; b < kNz; ++b, ++k) {
        H[a + kNz * b] = w[k];
        H[b + kNz * a] = w[k];
      }
    }
  }

  Integrator integrator_;
};

}  // namespace tlqr
