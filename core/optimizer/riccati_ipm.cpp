// Setup, initialization and main loop of the riccati interior point (riccati_ipm.hpp).
#include "tlqr/optimizer/riccati_ipm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "tlqr/optimizer/riccati_ipm_util.hpp"

namespace tlqr::internal {
namespace {

constexpr double kBoundPush = 1e-2, kWarmBoundPush = 1e-6;
constexpr double kMuInit = 0.1, kWarmMuInit = 1e-6;
// Absolute tolerance on the constraint violation, as the Ipopt backend sets it.
constexpr double kConstrViolTol = 1e-10;
constexpr double kKappaEps = 10, kKappaMu = 0.2, kThetaMu = 1.5, kTauMin = 0.99;

// Ipopt's push of a starting value into the interior of [lo, hi].
double Push(double x, double lo, double hi, double k) {
  const bool hl = std::isfinite(lo), hh = std::isfinite(hi);
  if (hl && hh) {
    const double pl = std::min(k * std::max(1.0, std::abs(lo)), k * (hi - lo));
    const double pu = std::min(k * std::max(1.0, std::abs(hi)), k * (hi - lo));
    return std::clamp(x, lo + pl, hi - pu);
  }
  if (hl) return std::max(x, lo + k * std::max(1.0, std::abs(lo)));
  if (hh) return std::min(x, hi - k * std::max(1.0, std::abs(hi)));
  return x;
}

template <class V>
void SetBoundDuals(const V& lo, const V& hi, double value, V& zl, V& zu) {
  for (int i = 0; i < lo.size(); ++i) {
    zl(i) = std::isfinite(lo(i)) ? value : 0.0;
    zu(i) = std::isfinite(hi(i)) ? value : 0.0;
  }
}

}  // namespace

template <int NX, int NU>
void RiccatiIpm<NX, NU>::Resize(Iterate& it) const {
  auto vecs = [](auto& v, int n, int size) {
    v.resize(n);
    for (auto& e : v) e.setZero(size);
  };
  vecs(it.x, K_ + 1, nx_), vecs(it.lam, K_, nx_), vecs(it.zxl, K_ + 1, nx_);
  vecs(it.zxu, K_ + 1, nx_), vecs(it.u, K_, nu_), vecs(it.zul, K_, nu_), vecs(it.zuu, K_, nu_);
  it.sig.setZero(K_ * n_obs_), it.yd.setZero(K_ * n_obs_), it.v.setZero(K_ * n_obs_);
  it.nu.setZero(nx_);
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::Setup(const PlanningProblem& p) {
  const int nobs = static_cast<int>(p.obstacles.size());
  if (p.K != K_ || p.nx() != nx_ || p.nu() != nu_ || nobs != n_obs_) {
    K_ = p.K, nx_ = p.nx(), nu_ = p.nu(), n_obs_ = nobs;
    for (Iterate* it : {&cur_, &trial_, &step_, &soc_step_}) Resize(*it);
    for (Values* v : {&vcur_, &vtrial_}) {
      v->c.assign(K_, VecX::Zero(nx_));
      v->dres.setZero(K_ * n_obs_);
      v->term.setZero(nx_);
    }
    kkt_.Resize(K_, nx_, nu_);
    csoc_.assign(K_, VecX::Zero(nx_));
    dsoc_.setZero(K_ * n_obs_), gpos_x_.setZero(K_ * n_obs_), gpos_y_.setZero(K_ * n_obs_);
    tsoc_.setZero(nx_), tmpx_.setZero(nx_), tmpx2_.setZero(nx_), tmpu_.setZero(nu_);
    tmpz_.setZero(nx_ + nu_);
    atl_.assign(K_, VecX::Zero(nx_));
    filter_.reserve(256);
  }
  model_ = p.model.get();
  dt_ = p.dt;
  terminal_ = p.terminal_equality;
  kkt_.terminal = terminal_;  // before the first factorization
  x0_ = p.x0, xg_ = p.xg, xlo_ = p.x_min, xhi_ = p.x_max, ulo_ = p.u_min, uhi_ = p.u_max;
  xb_ = p.has_state_bounds();
  if (!xb_) {  // state-bound multipliers stay 0 (the loops over them are skipped)
    for (Iterate* it : {&cur_, &trial_, &step_, &soc_step_})
      for (int t = 0; t <= K_; ++t) it->zxl[t].setZero(), it->zxu[t].setZero();
  }
  Q_ = p.Q, R_ = p.R, Qf_ = p.Qf;
  angles_ = p.circular_angles;
  ocx_.resize(n_obs_), ocy_.resize(n_obs_), or2_.resize(n_obs_);
  for (int j = 0; j < n_obs_; ++j) {
    ocx_[j] = p.obstacles[j].cx, ocy_[j] = p.obstacles[j].cy;
    or2_[j] = p.obstacles[j].radius * p.obstacles[j].radius;
  }
}

// Primal start: the guess pushed into the bounds, slacks from the obstacle values, and
// Ipopt's gradient-based objective scaling (max gradient 100) at the guess.
template <int NX, int NU>
void RiccatiIpm<NX, NU>::InitPrimal(const InitialGuess& guess, bool warm) {
  const Trajectory& g = guess.traj;
  const double k = warm ? kWarmBoundPush : kBoundPush;
  double gmax = 0;
  cur_.x[0] = x0_;
  for (int t = 0; t < K_; ++t) {
    tmpu_.noalias() = R_ * g.controls.col(t);
    gmax = std::max(gmax, 2 * tmpu_.template lpNorm<Eigen::Infinity>());
    tmpx_ = g.states.col(t + 1) - xg_;
    tmpx2_.noalias() = (t + 1 < K_ ? Q_ : Qf_) * tmpx_;
    ToCircularGradient(angles_, tmpx_, t + 1 < K_ ? Q_ : Qf_, 1.0, tmpx2_);
    // A terminal equality fixes x_K: Ipopt makes it a parameter, without a gradient.
    if (!(terminal_ && t + 1 == K_))
      gmax = std::max(gmax, 2 * tmpx2_.template lpNorm<Eigen::Infinity>());
    for (int i = 0; i < nu_; ++i) cur_.u[t](i) = Push(g.controls(i, t), ulo_(i), uhi_(i), k);
    for (int i = 0; i < nx_; ++i)
      cur_.x[t + 1](i) = Push(g.states(i, t + 1), xlo_(i), xhi_(i), k);
  }
  obj_scale_ = gmax > 100 ? 100 / gmax : 1.0;
  Q2_ = 2 * obj_scale_ * Q_, Qf2_ = 2 * obj_scale_ * Qf_, R2_ = 2 * obj_scale_ * R_;
  for (int t = 1; t <= K_; ++t) {
    for (int j = 0; j < n_obs_; ++j) {
      const double dx = cur_.x[t](0) - ocx_[j], dy = cur_.x[t](1) - ocy_[j];
      cur_.sig((t - 1) * n_obs_ + j) =
          std::max(dx * dx + dy * dy - or2_[j], k);
    }
  }
  if (terminal_) cur_.x[K_] = xg_;  // as Ipopt's fixed variables (make_parameter)
}

// Dual start. Cold: bound multipliers 1, lam / yd / nu by least squares (Ipopt). Warm: the
// given lam, bound multipliers from the stationarity of the Lagrangian in u and x.
template <int NX, int NU>
void RiccatiIpm<NX, NU>::InitDuals(const InitialGuess& guess, bool warm) {
  hess_fresh_ = false;  // lam changes here
  for (int t = 0; t < K_; ++t) SetBoundDuals(ulo_, uhi_, 1.0, cur_.zul[t], cur_.zuu[t]);
  for (int t = 1; t <= K_; ++t) SetBoundDuals(xlo_, xhi_, 1.0, cur_.zxl[t], cur_.zxu[t]);
  cur_.v.setOnes();
  cur_.yd.setZero();
  cur_.nu.setZero();
  if (!warm) {
    for (auto& l : cur_.lam) l.setZero();
    if (ComputeStep(cur_, step_, KktMode::kLeastSquares)) AcceptLeastSquaresMultipliers();
    return;
  }
  for (int t = 0; t < K_; ++t) cur_.lam[t] = obj_scale_ * guess.multipliers->col(t);
  auto split = [&](const auto& x, const auto& lo, const auto& hi, const auto& g, auto& zl,
                   auto& zu) {
    // A bound within 100 pushes of the value can be active: it takes the gradient's sign.
    for (int i = 0; i < x.size(); ++i) {
      const double sl = x(i) - lo(i), su = hi(i) - x(i);
      const bool near_l = sl <= 100 * kWarmBoundPush * std::max(1.0, std::abs(lo(i)));
      const bool near_u = su <= 100 * kWarmBoundPush * std::max(1.0, std::abs(hi(i)));
      if (std::isfinite(lo(i))) zl(i) = mu_ / sl + (near_l ? std::max(0.0, g(i)) : 0.0);
      if (std::isfinite(hi(i))) zu(i) = mu_ / su + (near_u ? std::max(0.0, -g(i)) : 0.0);
    }
  };
  for (int t = 0; t < K_; ++t) {
    tmpu_.noalias() = R2_ * cur_.u[t];
    tmpu_.noalias() -= kkt_.B(t).transpose() * cur_.lam[t];
    split(cur_.u[t], ulo_, uhi_, tmpu_, cur_.zul[t], cur_.zuu[t]);
  }
  for (int t = 1; t <= K_; ++t) {
    tmpx2_ = cur_.x[t] - xg_;
    tmpx_.noalias() = (t < K_ ? Q2_ : Qf2_) * tmpx2_;
    ToCircularGradient(angles_, tmpx2_, t < K_ ? Q2_ : Qf2_, 1.0, tmpx_);
    tmpx_ += cur_.lam[t - 1];
    if (t < K_) tmpx_.noalias() -= kkt_.A(t).transpose() * cur_.lam[t];
    if (xb_) split(cur_.x[t], xlo_, xhi_, tmpx_, cur_.zxl[t], cur_.zxu[t]);
    if (t == K_ && terminal_) cur_.nu = -tmpx_;
  }
  for (int o = 0; o < cur_.v.size(); ++o) cur_.v(o) = mu_ / cur_.sig(o), cur_.yd(o) = -cur_.v(o);
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::DeadlinePassed() const {
  return options_->deadline && Clock::now() >= *options_->deadline;
}

// Ipopt's monotone update: while E_mu <= kappa_eps mu, mu <- max(min(kappa_mu mu,
// mu^theta_mu), tol / 11), tau = max(tau_min, 1 - mu), and the filter starts afresh.
template <int NX, int NU>
void RiccatiIpm<NX, NU>::UpdateBarrier() {
  const double mu_min = std::min(1e-4, tol_) / (kKappaEps + 1);
  while (tiny_step_ || BarrierError(mu_) <= kKappaEps * mu_) {
    const double mu = std::max(std::min(kKappaMu * mu_, std::pow(mu_, kThetaMu)), mu_min);
    const bool changed = mu != mu_;
    mu_ = mu;
    tau_ = std::max(kTauMin, 1 - mu_);
    filter_.clear();
    filter_rejects_ = filter_resets_ = 0;
    in_soft_resto_ = false, soft_resto_iters_ = 0, last_rejection_filter_ = false;
    tiny_step_ = false;
    if (!changed) break;
    EvalValues(cur_, vcur_);  // the barrier function at the new mu
  }
}

template <int NX, int NU>
RiccatiCode RiccatiIpm<NX, NU>::MainLoop() {
  static const bool trace = std::getenv("TLQR_RICCATI_TRACE") != nullptr;
  if (trace) std::fprintf(stderr, "obj_scale %g\n", obj_scale_);
  for (;;) {
    ComputeErrors(cur_, vcur_, mu_, err_);
    err_mu_ = mu_;
    const double err = BarrierError(0);
    if (DeadlinePassed()) return RiccatiCode::kTimeout;
    if (err <= tol_ && err_.dual / obj_scale_ <= 1 && err_.primal <= kConstrViolTol &&
        err_.compl0 <= 1e-4)
      return RiccatiCode::kSolveSucceeded;
    if (iterations_ >= options_->max_iterations) return RiccatiCode::kMaxIterations;
    UpdateBarrier();
    if (!ComputeStep(cur_, step_, KktMode::kNewton)) return RiccatiCode::kNonFinite;
    if (LineSearch() != LsResult::kAccepted) {
      if (DeadlinePassed()) return RiccatiCode::kTimeout;
      return err_.primal > 1e-6 ? RiccatiCode::kLocalInfeasibility
                                : RiccatiCode::kLineSearchFailed;
    }
    if (trace) {
      std::fprintf(stderr, "%4d %14.7e %8.2e %8.2e %5.1f %5.1f %8.2e %8.2e %d\n", iterations_,
                   vcur_.cost, err_.primal, err_.dual / obj_scale_, std::log10(mu_),
                   delta_w_ > 0 ? std::log10(delta_w_) : -99.0, alpha_du_, alpha_pr_, ls_count_);
    }
    if (accepted_from_trial_) {
      std::swap(cur_, trial_);
      std::swap(vcur_, vtrial_);
      EvalDerivatives(cur_);
    }
    ++iterations_;
  }
}

template <int NX, int NU>
SolveResult RiccatiIpm<NX, NU>::Solve(const PlanningProblem& problem, const InitialGuess& guess,
                                      const SolveOptions& options) {
  const Trajectory& g = guess.traj;
  if (g.states.rows() != problem.nx() || g.states.cols() != problem.K + 1 ||
      g.controls.rows() != problem.nu() || g.controls.cols() != problem.K)
    throw std::invalid_argument("initial guess: expected " + std::to_string(problem.K + 1) +
                                " states and " + std::to_string(problem.K) + " controls");
  Setup(problem);
  options_ = &options;
  tol_ = options.tolerance;
  const bool warm = guess.multipliers && guess.multipliers->rows() == nx_ &&
                    guess.multipliers->cols() == K_;
  mu_ = warm ? kWarmMuInit : kMuInit;
  tau_ = std::max(kTauMin, 1 - mu_);
  filter_.clear();
  theta_max_ = theta_min_ = -1;
  delta_w_last_ = 0;
  filter_rejects_ = filter_resets_ = soft_resto_iters_ = iterations_ = resto_steps_ = 0;
  tiny_step_ = in_soft_resto_ = last_rejection_filter_ = false;
  InitPrimal(guess, warm);
  EvalValues(cur_, vcur_);
  EvalDerivatives(cur_);
  RiccatiCode code = RiccatiCode::kNonFinite;
  if (vcur_.finite) {
    InitDuals(guess, warm);
    code = MainLoop();
  }
  SolveResult out;
  Fill(problem, out, code);
  return out;
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::Fill(const PlanningProblem& p, SolveResult& out, RiccatiCode code) {
  out.traj.states.resize(nx_, K_ + 1);
  out.traj.controls.resize(nu_, K_);
  out.multipliers.resize(nx_, K_);
  for (int t = 0; t <= K_; ++t) out.traj.states.col(t) = cur_.x[t];
  for (int t = 0; t < K_; ++t) {
    out.traj.controls.col(t) = cur_.u[t];
    out.multipliers.col(t) = cur_.lam[t] / obj_scale_;
  }
  out.cost = Cost(p, out.traj);
  out.iterations = iterations_;
  out.raw_code = static_cast<int>(code);
  out.raw_message = RiccatiCodeName(code);
  const std::string its = std::to_string(iterations_) + " iterations";
  switch (code) {
    case RiccatiCode::kSolveSucceeded:
      out.status = Status::kOk;
      break;
    case RiccatiCode::kMaxIterations:
      out.status = Status::kMaxIterations;
      out.message = "max_iterations: the riccati solver did not converge within " + its +
                    "; raise max_iterations or try another initial_guess";
      break;
    case RiccatiCode::kTimeout:
      out.status = Status::kTimeout;
      out.message = "deadline_ms: the riccati solver ran out of time after " + its +
                    "; raise deadline_ms or shorten the horizon";
      break;
    case RiccatiCode::kLocalInfeasibility:
      out.status = Status::kInfeasible;
      out.message = InfeasibleMessage(p, out.traj);
      break;
    case RiccatiCode::kLineSearchFailed:
      out.status = Status::kInternalError;
      out.message = "solver: the riccati line search failed after " + its +
                    " near a feasible point; try another initial_guess or solver \"ipopt\"";
      break;
    case RiccatiCode::kNonFinite:
      out.status = Status::kInternalError;
      out.message = "solver: non-finite values after " + its +
                    " (check the initial guess, bounds and weights for NaN or huge numbers)";
      break;
  }
}

// Names the constraint that could not be met and what to change.
template <int NX, int NU>
std::string RiccatiIpm<NX, NU>::InfeasibleMessage(const PlanningProblem& p,
                                                  const Trajectory& traj) const {
  const ConstraintViolation v = Violation(p, traj);
  const std::string amount = " (violated by " + std::to_string(v.max()) + ")";
  if (v.terminal >= v.max() && v.terminal > 0)
    return "terminal_equality: the goal cannot be reached within the horizon under the "
           "control bounds" + amount + "; lengthen horizon or dt, widen bounds.u_min/u_max, "
           "or set terminal_equality to false";
  if (v.obstacles >= v.max() && v.obstacles > 0)
    return "obstacles: no trajectory clear of the obstacles was found" + amount +
           "; move start and goal out of the obstacles, shrink radius or obstacle_margin";
  if (v.bounds >= v.max() && v.bounds > 0)
    return "bounds: the state bounds cannot be met" + amount +
           "; widen bounds.x_min/x_max or move start and goal inside them";
  return "constraints: the dynamics cannot be met" + amount +
         "; check bounds, horizon and terminal_equality";
}

// One size per translation unit: core/optimizer/CMakeLists.txt compiles this file once for
// each of the sizes the backend is instantiated for (3x2, 4x2, 5x2, dynamic), so that no
// translation unit takes minutes and the sizes build in parallel.
#ifndef TLQR_RICCATI_INSTANCE
#error "compiled through the per-size wrappers of core/optimizer/CMakeLists.txt"
#endif
template class TLQR_RICCATI_INSTANCE;

}  // namespace tlqr::internal
