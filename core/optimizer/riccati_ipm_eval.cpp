// Function values, derivatives, optimality errors and the Newton step of the riccati
// interior point (riccati_ipm.hpp). Variables with a single bound carry Ipopt's damping
// term kappa_d * mu * (distance to the bound) in the barrier function.
#include <algorithm>
#include <cmath>

#include "tlqr/optimizer/riccati_ipm.hpp"
#include "tlqr/optimizer/riccati_ipm_util.hpp"

namespace tlqr::internal {

template <int NX, int NU>
void RiccatiIpm<NX, NU>::EvalValues(const Iterate& it, Values& v) {
  double cost = 0, bar = 0, theta = 0;
  for (int t = 0; t < K_; ++t) {
    model_->StepRaw(dt_, it.x[t].data(), it.u[t].data(), tmpx_.data());
    v.c[t] = it.x[t + 1] - tmpx_;
    theta += v.c[t].template lpNorm<1>();
    tmpx_ = it.x[t] - xg_;
    ToCostError(angles_, tmpx_);
    tmpx2_.noalias() = Q_ * tmpx_;
    tmpu_.noalias() = R_ * it.u[t];
    cost += tmpx_.dot(tmpx2_) + it.u[t].dot(tmpu_);
    bar += BoxBarrier(it.u[t], ulo_, uhi_, mu_);
  }
  tmpx_ = it.x[K_] - xg_;
  if (terminal_) {
    v.term = tmpx_;  // the plain difference: xg is the goal's representative to reach
    theta += tmpx_.template lpNorm<1>();
  }
  ToCostError(angles_, tmpx_);
  tmpx2_.noalias() = Qf_ * tmpx_;
  cost += tmpx_.dot(tmpx2_);
  for (int t = 1; t <= K_; ++t) {
    if (xb_) bar += BoxBarrier(it.x[t], xlo_, xhi_, mu_);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      const double dx = it.x[t](0) - ocx_[j], dy = it.x[t](1) - ocy_[j];
      v.dres(o) = dx * dx + dy * dy - or2_[j] - it.sig(o);
      theta += std::abs(v.dres(o));
      bar += -mu_ * std::log(it.sig(o)) + kKappaD * mu_ * it.sig(o);
    }
  }
  v.cost = cost;
  v.theta = theta;
  v.barrier = obj_scale_ * cost + bar;
  v.finite = std::isfinite(v.barrier) && std::isfinite(theta);
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::EvalDerivatives(const Iterate& it) {
  for (int t = 0; t < K_; ++t) {
    auto& AB = kkt_.AB[t];
    // The model Hessian at it.lam too, for the next Newton step (AssembleHessian).
    model_->DerivativesRaw(dt_, it.x[t].data(), it.u[t].data(), it.lam[t].data(), AB.data(),
                           AB.data() + nx_ * nx_, kkt_.H[t].data());
  }
  hess_fresh_ = true;
  for (int t = 1; t <= K_; ++t) {
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      gpos_x_(o) = 2 * (it.x[t](0) - ocx_[j]);
      gpos_y_(o) = 2 * (it.x[t](1) - ocy_[j]);
    }
  }
}

// Residuals of the primal-dual equations at `it` (Jacobians of `it` in kkt_.AB).
template <int NX, int NU>
void RiccatiIpm<NX, NU>::ComputeErrors(const Iterate& it, const Values& v, double mu,
                                       ErrorTerms& e, bool with_sum) {
  e = ErrorTerms{};
  // The 1-norm (sum, n) is a serial chain over every residual: only when asked for.
  double* const sum = with_sum ? &e.sum : nullptr;
  auto dual = [&](double r) {
    e.dual = std::max(e.dual, std::abs(r));
    if (with_sum) e.sum += std::abs(r), ++e.n;
  };
  auto primal = [&](double r) {
    e.primal = std::max(e.primal, std::abs(r));
    if (with_sum) e.sum += std::abs(r), ++e.n;
  };
  for (int t = 0; t < K_; ++t) {
    tmpz_.noalias() = kkt_.AB[t].transpose() * it.lam[t];  // (A'lam, B'lam)
    tmpu_.noalias() = R2_ * it.u[t];
    tmpu_ += it.zuu[t] - it.zul[t] - Tail<NU>(tmpz_, nu_);
    for (int i = 0; i < nu_; ++i) dual(tmpu_(i));
    if (t > 0) atl_[t] = Head<NX>(tmpz_, nx_);
    for (int i = 0; i < nx_; ++i) primal(v.c[t](i));
    e.compl_ = std::max(e.compl_, BoxCompl(it.u[t], ulo_, uhi_, it.zul[t], it.zuu[t], mu, sum,
                                           e.zsum, e.nz, e.compl0));
    e.ysum += it.lam[t].template lpNorm<1>();
    e.ny += nx_;
  }
  for (int t = 1; t <= K_; ++t) {
    tmpx2_ = it.x[t] - xg_;
    tmpx_.noalias() = (t < K_ ? Q2_ : Qf2_) * tmpx2_;
    ToCircularGradient(angles_, tmpx2_, t < K_ ? Q2_ : Qf2_, 1.0, tmpx_);
    tmpx_ += it.lam[t - 1];
    if (xb_) tmpx_ += it.zxu[t] - it.zxl[t];  // without state bounds both stay zero
    if (t < K_) tmpx_ -= atl_[t];
    if (t == K_ && terminal_) tmpx_ += it.nu;
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      tmpx_(0) += gpos_x_(o) * it.yd(o);
      tmpx_(1) += gpos_y_(o) * it.yd(o);
      dual(it.yd(o) + it.v(o));
      primal(v.dres(o));
      const double vs = it.v(o) * it.sig(o), r = std::abs(vs - mu);
      e.compl_ = std::max(e.compl_, r), e.compl0 = std::max(e.compl0, std::abs(vs));
      if (with_sum) e.sum += r;
      e.ysum += std::abs(it.yd(o)), e.zsum += it.v(o);
      ++e.ny, ++e.nz;
    }
    // A terminal equality fixes x_K (Ipopt: a parameter, not a variable): no dual row.
    if (!(t == K_ && terminal_))
      for (int i = 0; i < nx_; ++i) dual(tmpx_(i));
    if (xb_) e.compl_ = std::max(e.compl_, BoxCompl(it.x[t], xlo_, xhi_, it.zxl[t], it.zxu[t], mu, sum,
                                           e.zsum, e.nz, e.compl0));
  }
  if (terminal_) {
    for (int i = 0; i < nx_; ++i) primal(v.term(i));
  }
  if (with_sum) e.n += e.nz;
}

// Ipopt's optimality error E_mu of the current iterate (scaled by s_d, s_c) from err_;
// mu = 0 gives the error of the problem itself.
template <int NX, int NU>
double RiccatiIpm<NX, NU>::BarrierError(double mu) {
  if (mu != 0 && mu != err_mu_) {  // only the complementarity depends on mu
    ErrorTerms e;
    auto box = [&](const auto& x, const auto& lo, const auto& hi, const auto& zl, const auto& zu) {
      e.compl_ = std::max(e.compl_, BoxCompl(x, lo, hi, zl, zu, mu, nullptr, e.zsum, e.nz, e.compl0));
    };
    for (int t = 0; t < K_; ++t) box(cur_.u[t], ulo_, uhi_, cur_.zul[t], cur_.zuu[t]);
    for (int t = 1; xb_ && t <= K_; ++t) box(cur_.x[t], xlo_, xhi_, cur_.zxl[t], cur_.zxu[t]);
    for (int o = 0; o < cur_.v.size(); ++o)
      e.compl_ = std::max(e.compl_, std::abs(cur_.v(o) * cur_.sig(o) - mu));
    err_.compl_ = e.compl_;
    err_mu_ = mu;
  }
  constexpr double kSmax = 100;
  const double sd = std::max(kSmax, (err_.ysum + err_.zsum) / std::max(1, err_.ny + err_.nz)) / kSmax;
  const double sc = std::max(kSmax, err_.zsum / std::max(1, err_.nz)) / kSmax;
  return std::max({err_.dual / sd, err_.primal, (mu == 0 ? err_.compl0 : err_.compl_) / sc});
}

template <int NX, int NU>
double RiccatiIpm<NX, NU>::PrimalDualError(const Iterate& it, const Values& v, double mu) {
  ErrorTerms e;
  ComputeErrors(it, v, mu, e, true);
  return e.sum / std::max(1, e.n);
}

// Newton: exact Hessian of the Lagrangian plus Sigma; least squares: identity (Ipopt's
// multiplier estimate); restoration: zeta I + Sigma (Gauss-Newton on the constraints).
template <int NX, int NU>
void RiccatiIpm<NX, NU>::AssembleHessian(const Iterate& it, KktMode mode) {
  const bool ls = mode == KktMode::kLeastSquares, newton = mode == KktMode::kNewton;
  const double diag = ls ? 1.0 : resto_zeta_;
  // Bounds and obstacles on x_t (t >= 1): Sigma, and the condensed slacks D_s g g' plus the
  // obstacle curvature 2 yd I.
  kkt_.use_rx = newton && n_obs_ > 0;
  auto state_terms = [&](int t, auto&& Hxx) {
    if (!ls && xb_) BoxSigma(it.x[t], xlo_, xhi_, it.zxl[t], it.zxu[t], Hxx);
    if (kkt_.use_rx) kkt_.Rx[t].setZero();
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      const double ds = ls ? 1.0 : it.v(o) / it.sig(o);
      const double gx = gpos_x_(o), gy = gpos_y_(o);
      const double curv = newton ? 2 * it.yd(o) : 0.0;
      Hxx(0, 0) += ds * gx * gx + curv;
      Hxx(1, 1) += ds * gy * gy + curv;
      Hxx(0, 1) += ds * gx * gy;
      Hxx(1, 0) += ds * gx * gy;
      if (!kkt_.use_rx) continue;
      auto& R = kkt_.Rx[t];
      R(0, 0) += gx * gx, R(1, 1) += gy * gy, R(0, 1) += gx * gy, R(1, 0) += gx * gy;
    }
  };
  for (int t = 0; t < K_; ++t) {
    auto& H = kkt_.H[t];
    if (newton) {
      if (!hess_fresh_)
        model_->WeightedHessianRaw(dt_, it.x[t].data(), it.u[t].data(), it.lam[t].data(), H.data());
      H = -H;
      H.template topLeftCorner<NX, NX>(nx_, nx_) += Q2_;
      if (!angles_.empty()) {
        tmpx2_ = it.x[t] - xg_;
        ToCircularHessian(angles_, tmpx2_, Q2_, 1.0, H.template topLeftCorner<NX, NX>(nx_, nx_));
      }
      H.template bottomRightCorner<NU, NU>(nu_, nu_) += R2_;
    } else {
      H.setIdentity();
      H *= diag;
    }
    if (!ls) {
      auto Huu = H.template bottomRightCorner<NU, NU>(nu_, nu_);
      BoxSigma(it.u[t], ulo_, uhi_, it.zul[t], it.zuu[t], Huu);
    }
    if (t > 0) state_terms(t, H.template topLeftCorner<NX, NX>(nx_, nx_));
  }
  hess_fresh_ = false;  // H now holds the assembled Hessian
  if (newton) {
    kkt_.HK = Qf2_;
    tmpx2_ = it.x[K_] - xg_;
    ToCircularHessian(angles_, tmpx2_, Qf2_, 1.0, kkt_.HK);
  } else {
    kkt_.HK.setIdentity(), kkt_.HK *= diag;
  }
  state_terms(K_, kkt_.HK);
}

// Right-hand side for constraint residuals (c, dres, term); the gradient is that of the
// barrier function (without the objective in restoration; f - z for the least-squares
// multipliers), with the obstacle slacks condensed: g_x += J_d' (D_s r_d + grad_sigma phi).
template <int NX, int NU>
void RiccatiIpm<NX, NU>::AssembleRhs(const Iterate& it, const std::vector<VecX>& c,
                                     const Eigen::VectorXd& dres, const VecX& term,
                                     KktMode mode) {
  const bool ls = mode == KktMode::kLeastSquares, obj = mode != KktMode::kRestoration;
  const double mu = mu_;
  for (int t = 0; t < K_; ++t) {
    if (ls) kkt_.e[t].setZero();
    else kkt_.e[t] = -c[t];
    auto& gu = kkt_.gu[t];
    if (obj) gu.noalias() = R2_ * it.u[t];
    else gu.setZero();
    if (ls) gu += it.zuu[t] - it.zul[t];
    else BoxGradient(it.u[t], ulo_, uhi_, mu, gu);
  }
  for (int t = 1; t <= K_; ++t) {
    auto& gx = kkt_.gx[t];
    tmpx2_ = it.x[t] - xg_;
    if (obj) {
      gx.noalias() = (t < K_ ? Q2_ : Qf2_) * tmpx2_;
      ToCircularGradient(angles_, tmpx2_, t < K_ ? Q2_ : Qf2_, 1.0, gx);
    } else {
      gx.setZero();
    }
    if (ls) {
      if (xb_) gx += it.zxu[t] - it.zxl[t];
    } else if (xb_) BoxGradient(it.x[t], xlo_, xhi_, mu, gx);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      const double ds = it.v(o) / it.sig(o) + (mode == KktMode::kNewton ? delta_w_ : 0.0);
      const double w = ls ? -it.v(o) : ds * dres(o) - mu / it.sig(o) + kKappaD * mu;
      gx(0) += gpos_x_(o) * w;
      gx(1) += gpos_y_(o) * w;
    }
  }
  if (terminal_ && ls) kkt_.r_T.setZero(), kkt_.nu_cur.setZero();
  if (terminal_ && !ls) kkt_.r_T = term, kkt_.nu_cur = it.nu;
  if (kkt_.dyn_reg > 0)
    for (int t = 0; t < K_; ++t) kkt_.lam_cur[t] = it.lam[t];
}

// Ipopt's inertia correction: delta_w = 0 first, then from 1e-4 (or a third of the last
// one) up by 100 (first time) or 8 until the inertia is right; a singular terminal Schur
// complement (rank-deficient Jacobian) first gets Ipopt's delta_c = 1e-8 mu^(1/4) on every
// dynamics row (RiccatiKkt::dyn_reg), then delta_w too.
template <int NX, int NU>
bool RiccatiIpm<NX, NU>::FactorizeWithCorrection(KktMode mode) {
  using Terminal = typename RiccatiKkt<NX, NU>::Terminal;
  double delta = 0;
  kkt_.dyn_reg = 0;
  for (;;) {
    Terminal tr = Terminal::kWrongInertia;
    if (kkt_.Factorize(delta)) {
      tr = kkt_.FactorizeTerminal(0);
      if (tr == Terminal::kSingular) {
        // Ipopt's delta_c on every constraint row for a rank-deficient Jacobian (not for the
        // least-squares multipliers, which Ipopt leaves at 0 then).
        if (mode == KktMode::kLeastSquares) return false;
        kkt_.dyn_reg = 1e-8 * std::pow(std::max(mu_, 1e-12), 0.25);
        tr = kkt_.Factorize(delta) ? Terminal::kOk : Terminal::kWrongInertia;
      }
    }
    if (tr == Terminal::kOk) break;
    if (mode != KktMode::kNewton) return false;
    if (delta == 0) delta = delta_w_last_ == 0 ? 1e-4 : std::max(1e-20, delta_w_last_ / 3);
    else delta *= (delta_w_last_ == 0 || 1e5 * delta_w_last_ < delta) ? 100 : 8;
    if (delta > 1e20) return false;
  }
  delta_w_ = delta;
  if (delta > 0 && mode == KktMode::kNewton) delta_w_last_ = delta;
  delta_c_ = kkt_.dyn_reg;
  return true;
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::RecoverStep(const Iterate& it, const Eigen::VectorXd& dres,
                                     Iterate& s, KktMode mode) {
  const bool least_squares = mode == KktMode::kLeastSquares;
  const double mu = mu_;
  // The Riccati solution becomes the step by exchanging the buffers (no copy pass; the
  // next Solve() overwrites every entry, dx[0] = 0 included).
  s.u.swap(kkt_.du);
  s.x.swap(kkt_.dx);
  s.lam.swap(kkt_.lam);
  for (int t = 0; t < K_; ++t) {
    if (!least_squares) s.lam[t] -= it.lam[t];
    if (!least_squares) BoxDual(it.u[t], ulo_, uhi_, it.zul[t], it.zuu[t], s.u[t], mu, s.zul[t], s.zuu[t]);
  }
  if (terminal_) s.nu = kkt_.nu;
  if (terminal_ && !least_squares) s.nu -= it.nu;
  for (int t = 1; t <= K_; ++t) {
    if (!least_squares && xb_) BoxDual(it.x[t], xlo_, xhi_, it.zxl[t], it.zxu[t], s.x[t], mu, s.zxl[t], s.zxu[t]);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      const double dsig = gpos_x_(o) * s.x[t](0) + gpos_y_(o) * s.x[t](1) +
                          (least_squares ? 0.0 : dres(o));
      if (least_squares) {
        s.yd(o) = dsig - it.v(o);  // the new yd itself
        continue;
      }
      const double sig = it.sig(o), v = it.v(o), sigma = v / sig;
      const double ds = sigma + (mode == KktMode::kNewton ? delta_w_ : 0.0);
      s.sig(o) = dsig;
      s.yd(o) = ds * dsig + (-mu / sig + kKappaD * mu - it.yd(o));
      s.v(o) = (mu - v * sig) / sig - sigma * dsig;
    }
  }
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::ComputeStep(const Iterate& it, Iterate& step, KktMode mode) {
  AssembleHessian(it, mode);
  if (!FactorizeWithCorrection(mode)) return false;
  AssembleRhs(it, vcur_.c, vcur_.dres, vcur_.term, mode);  // needs delta_w (slacks)
  kkt_.Solve();
  RecoverStep(it, vcur_.dres, step, mode);
  return StepFinite(step);
}

template <int NX, int NU>
double RiccatiIpm<NX, NU>::GradBarrierTimesStep(const Iterate& it, const Iterate& s) {
  double gd = 0;
  for (int t = 0; t < K_; ++t) {
    tmpu_.noalias() = R2_ * it.u[t];
    BoxGradient(it.u[t], ulo_, uhi_, mu_, tmpu_);
    gd += tmpu_.dot(s.u[t]);
  }
  for (int t = 1; t <= K_; ++t) {
    tmpx2_ = it.x[t] - xg_;
    tmpx_.noalias() = (t < K_ ? Q2_ : Qf2_) * tmpx2_;
    ToCircularGradient(angles_, tmpx2_, t < K_ ? Q2_ : Qf2_, 1.0, tmpx_);
    if (xb_) BoxGradient(it.x[t], xlo_, xhi_, mu_, tmpx_);
    gd += tmpx_.dot(s.x[t]);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      gd += (-mu_ / it.sig(o) + kKappaD * mu_) * s.sig(o);
    }
  }
  return gd;
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::StepFinite(const Iterate& s) const {
  double sum = s.sig.sum() + s.yd.sum() + s.v.sum();
  for (int t = 0; t < K_; ++t) {
    sum += s.u[t].sum() + s.x[t + 1].sum() + s.lam[t].sum() + s.zul[t].sum() + s.zuu[t].sum();
    if (xb_) sum += s.zxl[t + 1].sum() + s.zxu[t + 1].sum();
  }
  if (terminal_) sum += s.nu.sum();
  return std::isfinite(sum);
}

// Takes lam, yd, nu from a least-squares step (Ipopt: reset to 0 when above 1e3).
template <int NX, int NU>
void RiccatiIpm<NX, NU>::AcceptLeastSquaresMultipliers() {
  double m = step_.yd.size() ? step_.yd.cwiseAbs().maxCoeff() : 0.0;
  for (int t = 0; t < K_; ++t) m = std::max(m, step_.lam[t].cwiseAbs().maxCoeff());
  if (terminal_) m = std::max(m, step_.nu.cwiseAbs().maxCoeff());
  const bool keep = m <= 1e3;
  for (int t = 0; t < K_; ++t) {
    if (keep) cur_.lam[t] = step_.lam[t];
    else cur_.lam[t].setZero();
  }
  if (keep) cur_.yd = step_.yd;
  else cur_.yd.setZero();
  if (terminal_ && keep) cur_.nu = step_.nu;
  if (terminal_ && !keep) cur_.nu.setZero();
}

// One size per translation unit: core/optimizer/CMakeLists.txt compiles this file once for
// each of the sizes the backend is instantiated for (3x2, 4x2, 5x2, dynamic), so that no
// translation unit takes minutes and the sizes build in parallel.
#ifndef TLQR_RICCATI_INSTANCE
#error "compiled through the per-size wrappers of core/optimizer/CMakeLists.txt"
#endif
template class TLQR_RICCATI_INSTANCE;

}  // namespace tlqr::internal
