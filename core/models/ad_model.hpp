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
/// classical RK4) and differentiates that step exactly with Eigen's forward-mode
/// AutoDiffScalar: first order for A and B, nested (forward over forward) for the second
/// derivatives of the weighted step. No derivative is written by hand; the derivatives of
/// the RK4 step are those of the RK4 step itself, not of f.

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "tlqr/models/model.hpp"

namespace tlqr {

namespace internal {
/// A constant of the scalar type S (double, or AutoDiffScalar nested any number of times).
template <class S>
struct Lift {
  static S Of(double v) { return S(Lift<typename S::Scalar>::Of(v)); }
};
template <>
struct Lift<double> {
  static double Of(double v) { return v; }
};
}  // namespace internal

template <class Derived, int NX, int NU>
class AdModel : public Model {
 public:
  static constexpr int kNz = NX + NU;
  /// First order: value and the kNz partial derivatives over z = (x, u).
  using Ad1 = Eigen::AutoDiffScalar<Eigen::Matrix<double, kNz, 1>>;
  /// Second order: value and derivatives are themselves Ad1.
  using Ad2 = Eigen::AutoDiffScalar<Eigen::Matrix<Ad1, kNz, 1>>;

  explicit AdModel(Integrator integrator) : integrator_(integrator) {}

  Integrator integrator() const override { return integrator_; }

  /// The step x_{t+1} in any scalar type (double for Step, Ad1 / Ad2 for the derivatives).
  template <class S>
  void StepS(double dt, const S* x, const S* u, S* next) const {
    const Derived& d = static_cast<const Derived&>(*this);
    const S h = internal::Lift<S>::Of(dt);
    S k1[NX];
    d.Rate(x, u, k1);
    if (integrator_ == Integrator::kEuler) {
      for (int i = 0; i < NX; ++i) next[i] = x[i] + h * k1[i];
      return;
    }
    const S half = internal::Lift<S>::Of(0.5 * dt), sixth = internal::Lift<S>::Of(dt / 6.0);
    const S two = internal::Lift<S>::Of(2.0);
    S k2[NX], k3[NX], k4[NX], y[NX];
    for (int i = 0; i < NX; ++i) y[i] = x[i] + half * k1[i];
    d.Rate(y, u, k2);
    for (int i = 0; i < NX; ++i) y[i] = x[i] + half * k2[i];
    d.Rate(y, u, k3);
    for (int i = 0; i < NX; ++i) y[i] = x[i] + h * k3[i];
    d.Rate(y, u, k4);
    for (int i = 0; i < NX; ++i) next[i] = x[i] + sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
  }

  // --- the raw-array forms (the riccati backend's inner loops) ---
  void StepRaw(double dt, const double* x, const double* u, double* next) const override {
    StepS<double>(dt, x, u, next);
  }

  void JacobiansRaw(double dt, const double* x, const double* u, double* A,
                    double* B) const override {
    Ad1 ax[NX], au[NU], an[NX];
    for (int i = 0; i < NX; ++i) ax[i] = Ad1(x[i], kNz, i);
    for (int j = 0; j < NU; ++j) au[j] = Ad1(u[j], kNz, NX + j);
    StepS<Ad1>(dt, ax, au, an);
    for (int i = 0; i < NX; ++i) {
      for (int k = 0; k < NX; ++k) A[i + NX * k] = an[i].derivatives()(k);
      for (int k = 0; k < NU; ++k) B[i + NX * k] = an[i].derivatives()(NX + k);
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
  // One forward-over-forward pass: out[i].value().derivatives() is row i of (A B), and
  // out[i].derivatives()(a).derivatives()(b) is d^2 f_i / dz_a dz_b. H is the weighted sum,
  // its lower triangle mirrored (exactly symmetric).
  void Derivatives(double dt, const double* x, const double* u, const double* lambda, double* A,
                   double* B, double* H) const {
    Ad2 zx[NX], zu[NU], out[NX];
    auto seed = [](double v, int k) {
      Eigen::Matrix<Ad1, kNz, 1> d;
      for (int a = 0; a < kNz; ++a) d(a) = Ad1(a == k ? 1.0 : 0.0);
      return Ad2(Ad1(v, kNz, k), d);
    };
    for (int i = 0; i < NX; ++i) zx[i] = seed(x[i], i);
    for (int j = 0; j < NU; ++j) zu[j] = seed(u[j], NX + j);
    StepS<Ad2>(dt, zx, zu, out);
    if (A) {
      for (int i = 0; i < NX; ++i) {
        const auto& g = out[i].value().derivatives();
        for (int k = 0; k < NX; ++k) A[i + NX * k] = g(k);
        for (int k = 0; k < NU; ++k) B[i + NX * k] = g(NX + k);
      }
    }
    for (int b = 0; b < kNz; ++b) {
      for (int a = b; a < kNz; ++a) {
        double s = 0;
        for (int i = 0; i < NX; ++i) s += lambda[i] * out[i].derivatives()(a).derivatives()(b);
        H[a + kNz * b] = s;
        H[b + kNz * a] = s;
      }
    }
  }

  Integrator integrator_;
};

}  // namespace tlqr
