// Fraction-to-boundary rule, Ipopt's filter line search with second-order corrections,
// its soft restoration, and a feasibility restoration (riccati_ipm.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "tlqr/optimizer/riccati_ipm.hpp"
#include "tlqr/optimizer/riccati_ipm_util.hpp"

namespace tlqr::internal {
namespace {

constexpr double kGammaTheta = 1e-5, kGammaPhi = 1e-8, kEtaPhi = 1e-8, kDelta = 1;
constexpr double kSTheta = 1.1, kSPhi = 2.3, kAlphaMinFrac = 0.05, kKappaSoc = 0.99;
constexpr double kKappaSigma = 1e10, kSoftRestoFactor = 0.9999;
constexpr int kMaxSoc = 4, kMaxSoftResto = 10, kMaxRestoIters = 40;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// Ipopt's Compare_le: lhs <= rhs up to rounding relative to basval.
bool CompareLe(double lhs, double rhs, double basval) {
  return lhs - rhs <= 10. * kEps * std::abs(basval);
}

}  // namespace

template <int NX, int NU>
double RiccatiIpm<NX, NU>::PrimalFracToBound(const Iterate& it, const Iterate& s) const {
  double a = 1;
  for (int t = 0; t < K_; ++t) a = BoxFracToBound(it.u[t], ulo_, uhi_, s.u[t], tau_, a);
  for (int t = 1; xb_ && t <= K_; ++t) a = BoxFracToBound(it.x[t], xlo_, xhi_, s.x[t], tau_, a);
  return PositiveFracToBound(it.sig, s.sig, tau_, a);
}

template <int NX, int NU>
double RiccatiIpm<NX, NU>::DualFracToBound(const Iterate& it, const Iterate& s) const {
  double a = 1;
  for (int t = 0; t < K_; ++t) {
    a = PositiveFracToBound(it.zul[t], s.zul[t], tau_, a);
    a = PositiveFracToBound(it.zuu[t], s.zuu[t], tau_, a);
  }
  for (int t = 1; xb_ && t <= K_; ++t) {  // without state bounds the zx stay zero
    a = PositiveFracToBound(it.zxl[t], s.zxl[t], tau_, a);
    a = PositiveFracToBound(it.zxu[t], s.zxu[t], tau_, a);
  }
  return PositiveFracToBound(it.v, s.v, tau_, a);
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::SetTrialPrimal(const Iterate& it, const Iterate& s, double alpha,
                                        Iterate& tr) const {
  tr.x[0] = it.x[0];
  for (int t = 0; t < K_; ++t) {
    tr.u[t] = it.u[t] + alpha * s.u[t];
    tr.x[t + 1] = it.x[t + 1] + alpha * s.x[t + 1];
  }
  tr.sig = it.sig + alpha * s.sig;
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::SetTrialDual(const Iterate& it, const Iterate& s, double ap,
                                      double ad, Iterate& tr) const {
  for (int t = 0; t < K_; ++t) {
    tr.lam[t] = it.lam[t] + ap * s.lam[t];
    tr.zul[t] = it.zul[t] + ad * s.zul[t];
    tr.zuu[t] = it.zuu[t] + ad * s.zuu[t];
  }
  for (int t = 1; xb_ && t <= K_; ++t) {
    tr.zxl[t] = it.zxl[t] + ad * s.zxl[t];
    tr.zxu[t] = it.zxu[t] + ad * s.zxu[t];
  }
  tr.yd = it.yd + ap * s.yd;
  tr.v = it.v + ad * s.v;
  if (terminal_) tr.nu = it.nu + ap * s.nu;
  ResetDualsToBounds(tr);
}

// Ipopt's safeguard: mu / (kappa_sigma s) <= z <= kappa_sigma mu / s.
template <int NX, int NU>
void RiccatiIpm<NX, NU>::ResetDualsToBounds(Iterate& it) const {
  auto clip = [&](double& z, double s) {
    z = std::max(std::min(z, kKappaSigma * mu_ / s), mu_ / (kKappaSigma * s));
  };
  auto box = [&](const auto& x, const auto& lo, const auto& hi, auto& zl, auto& zu) {
    for (int i = 0; i < x.size(); ++i) {
      if (std::isfinite(lo(i))) clip(zl(i), x(i) - lo(i));
      if (std::isfinite(hi(i))) clip(zu(i), hi(i) - x(i));
    }
  };
  for (int t = 0; t < K_; ++t) box(it.u[t], ulo_, uhi_, it.zul[t], it.zuu[t]);
  for (int t = 1; xb_ && t <= K_; ++t) box(it.x[t], xlo_, xhi_, it.zxl[t], it.zxu[t]);
  for (int o = 0; o < it.v.size(); ++o) clip(it.v(o), it.sig(o));
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::IsFtype(double alpha_test) const {
  return ref_gd_ < 0 && alpha_test * std::pow(-ref_gd_, kSPhi) > kDelta * std::pow(ref_theta_, kSTheta);
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::ArmijoHolds(double alpha_test, const Values& tr) const {
  return CompareLe(tr.barrier - ref_phi_, kEtaPhi * alpha_test * ref_gd_, ref_phi_);
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::FilterAcceptable(double phi, double theta) const {
  for (const auto& [fphi, ftheta] : filter_) {
    if (!(phi <= fphi || theta <= ftheta)) return false;
  }
  return true;
}

template <int NX, int NU>
void RiccatiIpm<NX, NU>::AugmentFilter() {
  const double phi = ref_phi_ - kGammaPhi * ref_theta_, theta = (1 - kGammaTheta) * ref_theta_;
  std::erase_if(filter_, [&](const auto& e) { return e.first >= phi && e.second >= theta; });
  filter_.emplace_back(phi, theta);
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::Acceptable(double alpha_test, const Values& tr) {
  if (theta_max_ > 0 && tr.theta > theta_max_) return false;
  bool accept;
  if (alpha_test > 0 && IsFtype(alpha_test) && ref_theta_ <= theta_min_) {
    accept = ArmijoHolds(alpha_test, tr);
  } else {
    if (tr.barrier > ref_phi_) {  // Ipopt's obj_max_inc = 5 orders of magnitude
      const double bas = std::abs(ref_phi_) > 10 ? std::log10(std::abs(ref_phi_)) : 1.0;
      if (std::log10(tr.barrier - ref_phi_) > 5 + bas) return last_rejection_filter_ = false;
    }
    accept = CompareLe(tr.theta, (1 - kGammaTheta) * ref_theta_, ref_theta_) ||
             CompareLe(tr.barrier - ref_phi_, -kGammaPhi * ref_theta_, ref_phi_);
  }
  if (!accept) return last_rejection_filter_ = false;
  if (!FilterAcceptable(tr.barrier, tr.theta)) {
    last_rejection_filter_ = true;
    return false;
  }
  if (filter_resets_ < 5) {  // Ipopt's filter reset heuristic
    if (last_rejection_filter_) {
      if (++filter_rejects_ >= 5) {
        filter_.clear(), filter_rejects_ = 0, ++filter_resets_;
      }
    } else {
      filter_rejects_ = 0;
    }
  }
  last_rejection_filter_ = false;
  return true;
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::TrySoc(double alpha_max, double& alpha) {
  csoc_ = vcur_.c;
  dsoc_ = vcur_.dres;
  tsoc_ = vcur_.term;
  double theta_old = 0, theta_trial = vtrial_.theta, a_soc = alpha_max;
  for (int k = 0; k < kMaxSoc && (k == 0 || theta_trial <= kKappaSoc * theta_old); ++k) {
    theta_old = theta_trial;
    for (int t = 0; t < K_; ++t) csoc_[t] = a_soc * csoc_[t] + vtrial_.c[t];
    dsoc_ = a_soc * dsoc_ + vtrial_.dres;
    if (terminal_) tsoc_ = a_soc * tsoc_ + vtrial_.term;
    AssembleRhs(cur_, csoc_, dsoc_, tsoc_, KktMode::kNewton);
    kkt_.Solve();
    RecoverStep(cur_, dsoc_, soc_step_, KktMode::kNewton);
    a_soc = PrimalFracToBound(cur_, soc_step_);
    SetTrialPrimal(cur_, soc_step_, a_soc, trial_);
    EvalValues(trial_, vtrial_);
    if (!vtrial_.finite) return false;
    if (Acceptable(alpha_max, vtrial_)) {
      alpha = a_soc;
      return true;
    }
    theta_trial = vtrial_.theta;
  }
  return false;
}

template <int NX, int NU>
bool RiccatiIpm<NX, NU>::TinyStep() const {
  double m = 0;
  for (int t = 0; t < K_; ++t) {
    m = std::max(m, (step_.u[t].array().abs() / (1 + cur_.u[t].array().abs())).maxCoeff());
    m = std::max(m, (step_.x[t + 1].array().abs() / (1 + cur_.x[t + 1].array().abs())).maxCoeff());
  }
  for (int o = 0; o < cur_.sig.size(); ++o)
    m = std::max(m, std::abs(step_.sig(o)) / (1 + std::abs(cur_.sig(o))));
  return m <= 10 * kEps && err_.primal < 1e-4;
}

template <int NX, int NU>
typename RiccatiIpm<NX, NU>::LsResult RiccatiIpm<NX, NU>::LineSearch() {
  accepted_from_trial_ = true;
  ref_theta_ = vcur_.theta;
  ref_phi_ = vcur_.barrier;
  ref_gd_ = GradBarrierTimesStep(cur_, step_);
  if (theta_max_ < 0) theta_max_ = 1e4 * std::max(1.0, ref_theta_);
  if (theta_min_ < 0) theta_min_ = 1e-4 * std::max(1.0, ref_theta_);
  const double alpha_max = PrimalFracToBound(cur_, step_);
  const Iterate* step = &step_;
  double alpha = alpha_max, alpha_test = alpha_max;
  bool accept = false;
  if (TinyStep()) {
    tiny_step_ = true;
    SetTrialPrimal(cur_, step_, alpha, trial_);
    EvalValues(trial_, vtrial_);
    accept = vtrial_.finite;
  } else if (!in_soft_resto_) {
    double amin = kGammaTheta;
    if (ref_gd_ < 0) {
      amin = std::min(kGammaTheta, kGammaPhi * ref_theta_ / -ref_gd_);
      if (ref_theta_ <= theta_min_)
        amin = std::min(amin, kDelta * std::pow(ref_theta_, kSTheta) / std::pow(-ref_gd_, kSPhi));
    }
    amin *= kAlphaMinFrac;
    ls_count_ = 0;
    for (int n = 0; alpha > amin || n == 0; ++n, alpha *= 0.5) {
      ++ls_count_;
      SetTrialPrimal(cur_, step_, alpha, trial_);
      EvalValues(trial_, vtrial_);
      if (!vtrial_.finite) continue;
      alpha_test = alpha;
      if ((accept = Acceptable(alpha_test, vtrial_))) break;
      if (alpha == alpha_max && ref_theta_ <= vtrial_.theta && TrySoc(alpha_max, alpha)) {
        accept = true;
        step = &soc_step_;
        break;
      }
    }
    if (accept && !(IsFtype(alpha_test) && ArmijoHolds(alpha_test, vtrial_))) AugmentFilter();
  }
  if (accept) {
    alpha_pr_ = alpha, alpha_du_ = DualFracToBound(cur_, *step);
    SetTrialDual(cur_, *step, alpha, alpha_du_, trial_);
    return LsResult::kAccepted;
  }
  if (SoftRestoration()) return LsResult::kAccepted;
  return Restoration() ? LsResult::kAccepted : LsResult::kFailed;
}

// Ipopt's soft restoration: the full step in primal and dual variables is taken when it
// reduces the primal-dual error of the barrier problem; up to 10 times in a row.
template <int NX, int NU>
bool RiccatiIpm<NX, NU>::SoftRestoration() {
  in_soft_resto_ = true;
  if (++soft_resto_iters_ > kMaxSoftResto) {
    in_soft_resto_ = false;
    soft_resto_iters_ = 0;
    return false;
  }
  const double a = std::min(PrimalFracToBound(cur_, step_), DualFracToBound(cur_, step_));
  SetTrialPrimal(cur_, step_, a, trial_);
  EvalValues(trial_, vtrial_);
  if (!vtrial_.finite) return false;
  SetTrialDual(cur_, step_, a, a, trial_);
  if (Acceptable(0.0, vtrial_)) {
    in_soft_resto_ = false;
    soft_resto_iters_ = 0;
    return true;
  }
  const double cur_err = PrimalDualError(cur_, vcur_, mu_);
  const double trial_err = PrimalDualError(trial_, vtrial_, mu_);
  EvalDerivatives(cur_);  // PrimalDualError evaluated the trial Jacobians
  return trial_err <= kSoftRestoFactor * cur_err;
}

// Feasibility restoration: Gauss-Newton steps toward the linearized constraints, kept in
// the interior by the barrier, each reducing theta, until theta has dropped by 10% and the
// point is acceptable to the filter (augmented by the point where restoration started).
// Failure means no step reduces the constraint violation: local infeasibility.
template <int NX, int NU>
bool RiccatiIpm<NX, NU>::Restoration() {
  AugmentFilter();
  accepted_from_trial_ = false;
  in_soft_resto_ = false, soft_resto_iters_ = 0;
  const double theta0 = vcur_.theta;
  resto_zeta_ = std::sqrt(mu_);
  for (int r = 0; r < kMaxRestoIters; ++r) {
    if (DeadlinePassed()) return false;
    if (!ComputeStep(cur_, step_, KktMode::kRestoration)) return false;
    const double amax = PrimalFracToBound(cur_, step_);
    bool accept = false;
    double alpha = amax;
    for (; alpha > 1e-10; alpha *= 0.5) {
      SetTrialPrimal(cur_, step_, alpha, trial_);
      EvalValues(trial_, vtrial_);
      if ((accept = vtrial_.finite && vtrial_.theta <= (1 - 1e-4 * alpha) * vcur_.theta)) break;
    }
    if (!accept) return false;
    SetTrialDual(cur_, step_, alpha, DualFracToBound(cur_, step_), trial_);
    for (int t = 0; t < K_; ++t) trial_.lam[t] = cur_.lam[t];
    trial_.yd = cur_.yd;
    trial_.nu = cur_.nu;
    std::swap(cur_, trial_);
    std::swap(vcur_, vtrial_);
    EvalDerivatives(cur_);
    ++resto_steps_;
    if (vcur_.theta <= 0.9 * theta0 && FilterAcceptable(vcur_.barrier, vcur_.theta)) {
      // Back to the problem: multipliers by least squares, as after Ipopt's restoration.
      if (ComputeStep(cur_, step_, KktMode::kLeastSquares)) AcceptLeastSquaresMultipliers();
      return true;
    }
  }
  return false;
}

// One size per translation unit: core/optimizer/CMakeLists.txt compiles this file once for
// each of the sizes the backend is instantiated for (3x2, 4x2, 5x2, dynamic), so that no
// translation unit takes minutes and the sizes build in parallel.
#ifndef TLQR_RICCATI_INSTANCE
#error "compiled through the per-size wrappers of core/optimizer/CMakeLists.txt"
#endif
template class TLQR_RICCATI_INSTANCE;

}  // namespace tlqr::internal
