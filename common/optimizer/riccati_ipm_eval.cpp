// Function values, derivatives, optimality errors and the Newton step of the riccati
// interior point (riccati_ipm.hpp). Variables with a single bound carry Ipopt's damping
// term kappa_d * mu * (distance to the bound) in the barrier function.
#include <algorithm>
#include <cmath>

#include "optimizer/riccati_ipm.hpp"
#include "optimizer/riccati_ipm_util.hpp"

namespace tlqr::internal {

template <int NX, int NU>
void RiccatiIpm<NX, NU>::EvalValues(const Iterate& it, Values& v) {
  double cost = 0, bar = 0, theta = 0;
  for (int t = 0; t < K_; ++t) {
    model_->Step(dt_, it.x[t], it.u[t], tmpx_);
    v.c[t] = it.x[t + 1] - tmpx_;
    theta += v.c[t].template lpNorm<1>();
    tmpx_ = it.x[t] - xg_;
    cost += tmpx_.dot(Q_ * tmpx_) + it.u[t].dot(R_ * it.u[t]);
    bar += BoxBarrier(it.u[t], ulo_, uhi_, mu_);
  }
  tmpx_ = it.x[K_] - xg_;
  cost += tmpx_.dot(Qf_ * tmpx_);
  if (terminal_) {
    v.term = tmpx_;
    theta += tmpx_.template lpNorm<1>();
  }
  for (int t = 1; t <= K_; ++t) {
    bar += BoxBarrier(it.x[t], xlo_, xhi_, mu_);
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
  for (int t = 0; t < K_; ++t) model_->Jacobians(dt_, it.x[t], it.u[t], kkt_.A[t], kkt_.B[t]);
  for (int t = 1; t <= K_; ++t) {
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      gpos_x_(o) = 2 * (it.x[t](0) - ocx_[j]);
      gpos_y_(o) = 2 * (it.x[t](1) - ocy_[j]);
    }
  }
}

// Ipopt's optimality error E_mu (scaled by s_d, s_c); mu = 0 gives the NLP error.
template <int NX, int NU>
double RiccatiIpm<NX, NU>::BarrierError(double mu, double* unscaled_dual) {
  const Iterate& it = cur_;
  double dual = 0, compl_ = 0, primal = 0, ysum = 0, zsum = 0;
  int ny = 0, nz = 0;
  for (int t = 0; t < K_; ++t) {
    tmpu_.noalias() = R2_ * it.u[t];
    tmpu_.noalias() -= kkt_.B[t].transpose() * it.lam[t];
    tmpu_ += it.zuu[t] - it.zul[t];
    dual = std::max(dual, tmpu_.template lpNorm<Eigen::Infinity>());
    compl_ = std::max(compl_, BoxCompl(it.u[t], ulo_, uhi_, it.zul[t], it.zuu[t], mu, zsum, nz));
    primal = std::max(primal, vcur_.c[t].template lpNorm<Eigen::Infinity>());
    ysum += it.lam[t].template lpNorm<1>();
    ny += nx_;
  }
  for (int t = 1; t <= K_; ++t) {
    tmpx_.noalias() = (t < K_ ? Q2_ : Qf2_) * (it.x[t] - xg_);
    tmpx_ += it.lam[t - 1] + it.zxu[t] - it.zxl[t];
    if (t < K_) tmpx_.noalias() -= kkt_.A[t].transpose() * it.lam[t];
    if (t == K_ && terminal_) tmpx_ += it.nu;
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      tmpx_(0) += gpos_x_(o) * it.yd(o);
      tmpx_(1) += gpos_y_(o) * it.yd(o);
      dual = std::max(dual, std::abs(it.yd(o) + it.v(o)));
      compl_ = std::max(compl_, std::abs(it.v(o) * it.sig(o) - mu));
      primal = std::max(primal, std::abs(vcur_.dres(o)));
      ysum += std::abs(it.yd(o)), zsum += it.v(o);
      ++ny, ++nz;
    }
    dual = std::max(dual, tmpx_.template lpNorm<Eigen::Infinity>());
    compl_ = std::max(compl_, BoxCompl(it.x[t], xlo_, xhi_, it.zxl[t], it.zxu[t], mu, zsum, nz));
  }
  if (terminal_) {
    primal = std::max(primal, vcur_.term.template lpNorm<Eigen::Infinity>());
    ysum += it.nu.template lpNorm<1>();
    ny += nx_;
  }
  constexpr double kSmax = 100;
  const double sd = std::max(kSmax, (ysum + zsum) / std::max(1, ny + nz)) / kSmax;
  const double sc = std::max(kSmax, zsum / std::max(1, nz)) / kSmax;
  if (unscaled_dual) *unscaled_dual = dual / obj_scale_;
  last_primal_inf_ = primal;
  last_compl_ = compl_;
  return std::max({dual / sd, primal, compl_ / sc});
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::AssembleHessian(const Iterate& it, bool least_squares) {
  for (int t = 0; t <= K_; ++t) {
    auto& Hxx = kkt_.Hxx[t];
    if (least_squares) {
      Hxx.setIdentity(nx_, nx_);
      if (t < K_) kkt_.Huu[t].setIdentity(nu_, nu_), kkt_.Hxu[t].setZero(nx_, nu_);
    } else if (t < K_) {
      model_->WeightedHessian(dt_, it.x[t], it.u[t], it.lam[t], hess_);
      Hxx = Q2_ - hess_.topLeftCorner(nx_, nx_);
      kkt_.Hxu[t] = -hess_.topRightCorner(nx_, nu_);
      kkt_.Huu[t] = R2_ - hess_.bottomRightCorner(nu_, nu_);
      BoxSigma(it.u[t], ulo_, uhi_, it.zul[t], it.zuu[t], kkt_.Huu[t]);
    } else {
      Hxx = Qf2_;
    }
    if (t == 0) continue;
    if (!least_squares) BoxSigma(it.x[t], xlo_, xhi_, it.zxl[t], it.zxu[t], Hxx);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      const double ds = least_squares ? 1.0 : it.v(o) / it.sig(o);
      const double gx = gpos_x_(o), gy = gpos_y_(o);
      const double curv = least_squares ? 0.0 : 2 * it.yd(o);
      Hxx(0, 0) += ds * gx * gx + curv;
      Hxx(1, 1) += ds * gy * gy + curv;
      Hxx(0, 1) += ds * gx * gy;
      Hxx(1, 0) += ds * gx * gy;
    }
  }
}

// Right-hand side for constraint residuals (c, dres, term); the gradient is that of the
// barrier function (or of f - z for the least-squares multipliers), with the obstacle
// slacks condensed: g_x += J_d' (D_s r_d + grad_sigma phi).
template <int NX, int NU>
void RiccatiIpm<NX, NU>::AssembleRhs(const Iterate& it, const std::vector<VecX>& c,
                                     const Eigen::VectorXd& dres, const VecX& term,
                                     bool least_squares) {
  const double mu = least_squares ? 0.0 : mu_;
  for (int t = 0; t < K_; ++t) {
    kkt_.e[t] = least_squares ? VecX::Zero(nx_) : VecX(-c[t]);
    auto& gu = kkt_.gu[t];
    gu.noalias() = R2_ * it.u[t];
    if (least_squares) gu += it.zuu[t] - it.zul[t];
    else BoxGradient(it.u[t], ulo_, uhi_, mu, gu);
  }
  for (int t = 1; t <= K_; ++t) {
    auto& gx = kkt_.gx[t];
    gx.noalias() = (t < K_ ? Q2_ : Qf2_) * (it.x[t] - xg_);
    if (least_squares) gx += it.zxu[t] - it.zxl[t];
    else BoxGradient(it.x[t], xlo_, xhi_, mu, gx);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      const double w = least_squares
                           ? -it.v(o)
                           : it.v(o) / it.sig(o) * dres(o) - mu / it.sig(o) + kKappaD * mu;
      gx(0) += gpos_x_(o) * w;
      gx(1) += gpos_y_(o) * w;
    }
  }
  kkt_.terminal = terminal_;
  if (terminal_) {
    kkt_.r_T = least_squares ? VecX::Zero(nx_) : term;
    kkt_.nu_cur = least_squares ? VecX::Zero(nx_) : it.nu;
  }
}

// Ipopt's inertia correction: delta_w = 0 first, then from 1e-4 (or a third of the last
// one) up by 100 (first time) or 8 until every Quu_t > 0.
template <int NX, int NU>
bool RiccatiIpm<NX, NU>::FactorizeWithCorrection(bool least_squares) {
  double delta = 0;
  bool ok = kkt_.Factorize(0);
  while (!ok) {
    if (least_squares) return false;
    if (delta == 0) delta = delta_w_last_ == 0 ? 1e-4 : std::max(1e-20, delta_w_last_ / 3);
    else delta *= (delta_w_last_ == 0 || 1e5 * delta_w_last_ < delta) ? 100 : 8;
    if (delta > 1e20) return false;
    ok = kkt_.Factorize(delta);
  }
  delta_w_ = delta;
  if (delta > 0) delta_w_last_ = delta;
  double dc = 0;
  while (!kkt_.FactorizeTerminal(dc)) {
    dc = dc == 0 ? 1e-8 * std::pow(std::max(mu_, 1e-12), 0.25) : 10 * dc;
    if (dc > 1e2) return false;
  }
  delta_c_ = dc;
  return true;
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::RecoverStep(const Iterate& it, const Eigen::VectorXd& dres,
                                     Iterate& s, bool least_squares) const {
  const double mu = mu_;
  s.x[0].setZero(nx_);
  for (int t = 0; t < K_; ++t) {
    s.u[t] = kkt_.du[t];
    s.x[t + 1] = kkt_.dx[t + 1];
    s.lam[t] = kkt_.lam[t] - (least_squares ? VecX::Zero(nx_) : it.lam[t]);
    if (!least_squares) BoxDual(it.u[t], ulo_, uhi_, it.zul[t], it.zuu[t], s.u[t], mu, s.zul[t], s.zuu[t]);
  }
  if (terminal_) s.nu = kkt_.nu - (least_squares ? VecX::Zero(nx_) : it.nu);
  for (int t = 1; t <= K_; ++t) {
    if (!least_squares) BoxDual(it.x[t], xlo_, xhi_, it.zxl[t], it.zxu[t], s.x[t], mu, s.zxl[t], s.zxu[t]);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      const double dsig = gpos_x_(o) * s.x[t](0) + gpos_y_(o) * s.x[t](1) +
                          (least_squares ? 0.0 : dres(o));
      if (least_squares) {
        s.yd(o) = dsig - it.v(o);  // the new yd itself
        continue;
      }
      const double sig = it.sig(o), v = it.v(o), ds = v / sig;
      s.sig(o) = dsig;
      s.yd(o) = ds * dsig + (-mu / sig + kKappaD * mu - it.yd(o));
      s.v(o) = (mu - v * sig) / sig - ds * dsig;
    }
  }
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::ComputeStep(const Iterate& it, Iterate& step, bool least_squares) {
  AssembleHessian(it, least_squares);
  AssembleRhs(it, vcur_.c, vcur_.dres, vcur_.term, least_squares);
  if (!FactorizeWithCorrection(least_squares)) return false;
  kkt_.Solve();
  RecoverStep(it, vcur_.dres, step, least_squares);
  return true;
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
    tmpx_.noalias() = (t < K_ ? Q2_ : Qf2_) * (it.x[t] - xg_);
    BoxGradient(it.x[t], xlo_, xhi_, mu_, tmpx_);
    gd += tmpx_.dot(s.x[t]);
    for (int j = 0; j < n_obs_; ++j) {
      const int o = (t - 1) * n_obs_ + j;
      gd += (-mu_ / it.sig(o) + kKappaD * mu_) * s.sig(o);
    }
  }
  return gd;
}

template class RiccatiIpm<3, 2>;
template class RiccatiIpm<4, 2>;
template class RiccatiIpm<Eigen::Dynamic, Eigen::Dynamic>;

}  // namespace tlqr::internal
