#pragma once
/// @file riccati_kkt.hpp
/// Newton (KKT) step of an optimal-control problem by a backward Riccati sweep and a
/// forward rollout, O(K (nx+nu)^3). Internal to the riccati backend (riccati_optimizer.cpp).
///
/// Solves, for dx_0 = 0, the equality-constrained QP
///
///   min  sum_{t<K} [ 1/2 (dx,du)' H_t (dx,du) + gx_t'dx_t + gu_t'du_t ]
///        + 1/2 dx_K' H_K dx_K + gx_K'dx_K
///   s.t. dx_{t+1} = A_t dx_t + B_t du_t + e_t            (multiplier lam_t, new value)
///        dx_K - delta_c (nu - nu_cur) = -r_T              (only with a terminal equality)
///
/// where H_t has blocks Hxx_t, Hxu_t, Huu_t (Hxx_0 and Hxu_0 are unused). With the sign of
/// trajectory_optimizer.hpp (Lagrangian J + lam'(x_{t+1} - f)), lam_t = -dV_{t+1}/dx_{t+1}.
/// The terminal multiplier nu enters through a Schur complement: dx_K = a + M nu with
/// M = -sum Gamma' B Quu^{-1} B' Gamma <= 0, so the step exists whenever every Quu_t > 0.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace tlqr::internal {

template <int NX, int NU>
struct StageTypes {
  static constexpr int kNxu = (NX == Eigen::Dynamic || NU == Eigen::Dynamic) ? Eigen::Dynamic
                                                                              : NX + NU;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatXU = Eigen::Matrix<double, NX, NU>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;
  using MatZZ = Eigen::Matrix<double, kNxu, kNxu>;
};

template <int NX, int NU>
class RiccatiKkt {
 public:
  using T = StageTypes<NX, NU>;
  using VecX = typename T::VecX;
  using VecU = typename T::VecU;
  using MatXX = typename T::MatXX;
  using MatXU = typename T::MatXU;
  using MatUX = typename T::MatUX;
  using MatUU = typename T::MatUU;

  /// Sizes every stage; allocates only when (K, nx, nu) differ from the last call.
  void Resize(int K, int nx, int nm);
  int K() const { return K_; }

  /// Backward matrix sweep with delta_w added to the whole Hessian diagonal.
  /// @return false when some Quu_t is not positive definite (the caller raises delta_w).
  bool Factorize(double delta_w);
  /// Factorizes the terminal Schur complement -M + delta_c I; false when singular.
  bool FactorizeTerminal(double delta_c);
  /// Vector sweep and rollout for the current gx, gu, e, r_T: fills dx, du, lam, nu.
  void Solve();

  // Inputs (stage t = 0..K-1; index K of Hxx / gx is the terminal stage).
  std::vector<MatXX> A, Hxx;
  std::vector<MatXU> B, Hxu;
  std::vector<MatUU> Huu;
  std::vector<VecX> gx, e;
  std::vector<VecU> gu;
  bool terminal = false;
  VecX r_T, nu_cur;
  // Outputs.
  std::vector<VecX> dx, lam;  ///< dx: K+1 (dx[0] = 0), lam: K
  std::vector<VecU> du;
  VecX nu;

 private:
  void Rollout();

  int K_ = -1, nx_ = 0, nu_ = 0;
  double delta_c_ = 0;
  std::vector<MatXX> P_, Gam_;
  std::vector<VecX> p_;
  std::vector<MatUX> Kfb_, Knu_;
  std::vector<VecU> kff_;
  std::vector<Eigen::LLT<MatUU>> llt_;
  Eigen::LLT<MatXX> schur_;
  MatXX M_, PA_, Qxx_, Cl_, S_;
  MatXU PB_, BG_;
  MatUX Qux_, BtG_;
  MatUU Quu_;
  VecX pe_, rhs_;
  VecU qu_;
};

template <int NX, int NU>
void RiccatiKkt<NX, NU>::Resize(int K, int nx, int nm) {
  if (K == K_ && nx == nx_ && nm == nu_) return;
  K_ = K, nx_ = nx, nu_ = nm;
  auto mats = [](auto& v, int n, int r, int c) {
    v.resize(n);
    for (auto& m : v) m.setZero(r, c);
  };
  mats(A, K, nx, nx), mats(Hxx, K + 1, nx, nx), mats(B, K, nx, nm), mats(Hxu, K, nx, nm);
  mats(Huu, K, nm, nm), mats(gx, K + 1, nx, 1), mats(e, K, nx, 1), mats(gu, K, nm, 1);
  mats(dx, K + 1, nx, 1), mats(lam, K, nx, 1), mats(du, K, nm, 1);
  mats(P_, K + 1, nx, nx), mats(Gam_, K + 1, nx, nx), mats(p_, K + 1, nx, 1);
  mats(Kfb_, K, nm, nx), mats(Knu_, K, nm, nx), mats(kff_, K, nm, 1);
  llt_.resize(K);
  for (auto& l : llt_) l.compute(MatUU::Identity(nm, nm));
  schur_.compute(MatXX::Identity(nx, nx));
  r_T.setZero(nx), nu_cur.setZero(nx), nu.setZero(nx);
  M_.setZero(nx, nx), PA_.setZero(nx, nx), Qxx_.setZero(nx, nx), Cl_.setZero(nx, nx);
  S_.setZero(nx, nx), PB_.setZero(nx, nm), BG_.setZero(nx, nm), Qux_.setZero(nm, nx);
  BtG_.setZero(nm, nx), Quu_.setZero(nm, nm), pe_.setZero(nx), rhs_.setZero(nx);
  qu_.setZero(nm);
}

template <int NX, int NU>
bool RiccatiKkt<NX, NU>::Factorize(double delta_w) {
  P_[K_] = Hxx[K_];
  P_[K_].diagonal().array() += delta_w;
  if (terminal) {
    Gam_[K_].setIdentity(nx_, nx_);
    M_.setZero(nx_, nx_);
  }
  for (int t = K_ - 1; t >= 0; --t) {
    PA_.noalias() = P_[t + 1] * A[t];
    PB_.noalias() = P_[t + 1] * B[t];
    Quu_ = Huu[t];
    Quu_.diagonal().array() += delta_w;
    Quu_.noalias() += B[t].transpose() * PB_;
    llt_[t].compute(Quu_);
    if (llt_[t].info() != Eigen::Success) return false;
    const auto& L = llt_[t].matrixLLT();
    if (!(L.diagonal().minCoeff() > 1e-10 * (1.0 + L.diagonal().maxCoeff()))) return false;
    Qux_ = Hxu[t].transpose();
    Qux_.noalias() += B[t].transpose() * PA_;
    Kfb_[t] = Qux_;
    llt_[t].solveInPlace(Kfb_[t]);
    Kfb_[t] = -Kfb_[t];
    if (terminal) {
      BtG_.noalias() = B[t].transpose() * Gam_[t + 1];
      Knu_[t] = BtG_;
      llt_[t].solveInPlace(Knu_[t]);
      Knu_[t] = -Knu_[t];
      M_.noalias() += BtG_.transpose() * Knu_[t];
      Cl_ = A[t];
      Cl_.noalias() += B[t] * Kfb_[t];
      Gam_[t].noalias() = Cl_.transpose() * Gam_[t + 1];
    }
    if (t == 0) break;
    Qxx_ = Hxx[t];
    Qxx_.diagonal().array() += delta_w;
    Qxx_.noalias() += A[t].transpose() * PA_;
    Qxx_.noalias() += Qux_.transpose() * Kfb_[t];
    P_[t] = 0.5 * (Qxx_ + Qxx_.transpose());
  }
  return true;
}

template <int NX, int NU>
bool RiccatiKkt<NX, NU>::FactorizeTerminal(double delta_c) {
  delta_c_ = delta_c;
  if (!terminal) return true;
  S_ = -M_;
  S_.diagonal().array() += delta_c;
  schur_.compute(S_);
  if (schur_.info() != Eigen::Success) return false;
  const auto& L = schur_.matrixLLT();
  return L.diagonal().minCoeff() > 1e-7 * (1.0 + L.diagonal().maxCoeff());
}

template <int NX, int NU>
void RiccatiKkt<NX, NU>::Rollout() {
  dx[0].setZero(nx_);
  for (int t = 0; t < K_; ++t) {
    du[t] = kff_[t];
    du[t].noalias() += Kfb_[t] * dx[t];
    dx[t + 1] = e[t];
    dx[t + 1].noalias() += A[t] * dx[t];
    dx[t + 1].noalias() += B[t] * du[t];
  }
}

template <int NX, int NU>
void RiccatiKkt<NX, NU>::Solve() {
  p_[K_] = gx[K_];
  for (int t = K_ - 1; t >= 0; --t) {
    pe_ = p_[t + 1];
    pe_.noalias() += P_[t + 1] * e[t];
    qu_ = gu[t];
    qu_.noalias() += B[t].transpose() * pe_;
    kff_[t] = qu_;
    llt_[t].solveInPlace(kff_[t]);
    kff_[t] = -kff_[t];
    if (t == 0) break;
    p_[t] = gx[t];
    p_[t].noalias() += A[t].transpose() * pe_;
    p_[t].noalias() += Kfb_[t].transpose() * qu_;
  }
  Rollout();
  if (terminal) {
    // (M - delta_c) nu = -r_T - a - delta_c nu_cur, with a = dx_K at nu = 0.
    rhs_ = r_T + dx[K_] + delta_c_ * nu_cur;
    nu = rhs_;
    schur_.solveInPlace(nu);
    for (int t = 0; t < K_; ++t) kff_[t].noalias() += Knu_[t] * nu;
    Rollout();
  }
  for (int t = 0; t < K_; ++t) {
    lam[t] = -p_[t + 1];
    lam[t].noalias() -= P_[t + 1] * dx[t + 1];
    if (terminal) lam[t].noalias() -= Gam_[t + 1] * nu;
  }
}

}  // namespace tlqr::internal
