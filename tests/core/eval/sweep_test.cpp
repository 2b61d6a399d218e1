// The Fig. 3 sweep and Theorem 1 on the paper scenario (docs/problem.md): determinism
// across thread counts, the ordering of the curves, the independent reference figures, the
// predicted covariance and expected cost against Monte Carlo, the gap exponent.
#include <gtest/gtest.h>

#include <cmath>

#include "tlqr/eval/stats.hpp"
#include "tlqr/eval/sweep.hpp"
#include "tlqr/eval/sweep_fits.hpp"
#include "tlqr/lqr/tracking_tube.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace tlqr {
namespace {

class Sweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Planner planner;
    request_ = new Request(testing::PaperRequest());
    default_plan_ = new Plan(planner.Solve(*request_));
    Request many = *request_;
    many.starts = 128;  // "auto": interpolate, zero, then random starts (122 wins)
    best_plan_ = new Plan(planner.Solve(many));
  }
  static void TearDownTestSuite() {
    delete request_;
    delete default_plan_;
    delete best_plan_;
  }
  static Request* request_;
  static Plan* default_plan_;
  static Plan* best_plan_;
};
Request* Sweep::request_ = nullptr;
Plan* Sweep::default_plan_ = nullptr;
Plan* Sweep::best_plan_ = nullptr;

void ExpectSame(const Estimate& a, const Estimate& b) {
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_EQ(a.std_error, b.std_error);
}

TEST_F(Sweep, SameSeedSameResultWhateverTheThreadCount) {
  ASSERT_TRUE(default_plan_->ok());
  const Evaluator ev(*request_, *default_plan_);
  SweepConfig c;
  c.eps_min = 0.02, c.eps_max = 0.15, c.eps_step = 0.026;
  c.runs = 20;
  c.seed = 42;
  c.threads = 1;
  const SweepResult one = RunSweep(ev, c);
  c.threads = 2;
  const SweepResult two = RunSweep(ev, c);
  ASSERT_EQ(one.points.size(), 6u);
  ASSERT_EQ(two.points.size(), 6u);
  EXPECT_EQ(two.threads, 2);
  EXPECT_GT(one.replans, 0);  // the replanning mode did replan
  EXPECT_EQ(one.replans, two.replans);
  for (size_t i = 0; i < one.points.size(); ++i) {
    const SweepPoint &a = one.points[i], &b = two.points[i];
    EXPECT_EQ(a.eps, b.eps);
    ExpectSame(a.nmse_closed, b.nmse_closed);
    ExpectSame(a.nmse_open, b.nmse_open);
    ExpectSame(a.nmse_replan, b.nmse_replan);
    ExpectSame(a.cost_replan, b.cost_replan);
    ExpectSame(a.first_order_error, b.first_order_error);
    ExpectSame(a.cost_gap_cv, b.cost_gap_cv);
  }
  c.seed = 43;  // and another seed does change the draws
  EXPECT_NE(RunSweep(ev, c).points[0].nmse_closed.mean, one.points[0].nmse_closed.mean);
}

TEST_F(Sweep, ClosedBeatsOpenAndReplanningHelpsAtLargeNoise) {
  const Evaluator ev(*request_, *default_plan_);
  SweepConfig c;
  c.eps_min = 0.01, c.eps_max = 0.15, c.eps_step = 0.01;
  c.runs = 100;
  const SweepResult s = RunSweep(ev, c);
  ASSERT_EQ(s.points.size(), 15u);
  for (const SweepPoint& p : s.points) {
    if (p.eps <= 0.10 + 1e-9) {
      EXPECT_LT(p.nmse_closed.mean, p.nmse_open.mean) << "eps " << p.eps;
    } else {
      EXPECT_GT(p.replans_per_run, 0.5) << "eps " << p.eps;
      EXPECT_LE(p.nmse_replan.mean, p.nmse_closed.mean) << "eps " << p.eps;
      EXPECT_LT(p.terminal_replan.mean, p.terminal_closed.mean) << "eps " << p.eps;
      EXPECT_LT(p.cost_replan.mean, p.cost_closed.mean) << "eps " << p.eps;
    }
  }
}

// docs/problem.md (the paper's evaluation): on the best known nominal, 200 runs, NMSE 0.64 %
// closed and 1.60 % open at eps = 0.05, 2.5 % and 6.1 % at eps = 0.1. Their standard error is
// that of 200 runs (ours scaled by sqrt(runs / 200)), plus half a unit of the last printed
// digit.
TEST_F(Sweep, MatchesTheIndependentFiguresOnTheBestKnownOptimum) {
  ASSERT_TRUE(best_plan_->ok());
  ASSERT_NEAR(best_plan_->cost, testing::kPaperBestCost, 1e-6);
  const Evaluator ev(*request_, *best_plan_);
  SweepConfig c;
  c.eps_min = 0.05, c.eps_max = 0.1, c.eps_step = 0.05;
  c.runs = 2000;
  c.replanning = false;
  const SweepResult s = RunSweep(ev, c);
  ASSERT_EQ(s.points.size(), 2u);
  struct Ref { double closed, open, digit; };
  const Ref refs[] = {{0.64, 1.60, 0.01}, {2.5, 6.1, 0.1}};
  for (int i = 0; i < 2; ++i) {
    const SweepPoint& p = s.points[i];
    const double k = std::sqrt(1.0 + c.runs / 200.0);  // our SE and the reference's
    EXPECT_NEAR(p.nmse_closed.mean, refs[i].closed,
                3 * k * p.nmse_closed.std_error + refs[i].digit / 2) << "eps " << p.eps;
    EXPECT_NEAR(p.nmse_open.mean, refs[i].open,
                3 * k * p.nmse_open.std_error + refs[i].digit / 2) << "eps " << p.eps;
  }
}

TEST_F(Sweep, PredictedCovarianceMatchesMonteCarloAtEveryStep) {
  const Evaluator ev(*request_, *default_plan_);
  const double eps = 0.01;
  const TubeCheck mc = MonteCarloTube(ev, eps, 2000, 5);
  const std::vector<Eigen::MatrixXd> predicted = *ev.PlanAt(eps).covariance;
  ASSERT_EQ(mc.covariance.size(), predicted.size());
  EXPECT_EQ(mc.covariance[0].norm(), 0.0);  // x_0 carries no noise
  for (size_t t = 1; t < predicted.size(); ++t) {
    const double rel = (mc.covariance[t] - predicted[t]).norm() / predicted[t].norm();
    EXPECT_LT(rel, 0.10) << "step " << t;
  }
}

TEST_F(Sweep, PredictedExpectedCostMatchesMonteCarloAtSmallNoise) {
  Request r = *request_;
  r.noise_eps = 0.01;
  const Plan plan = Planner().Solve(r);
  ASSERT_TRUE(plan.ok());
  ASSERT_TRUE(plan.predicted_cost);
  const Evaluator ev(r, plan);
  for (double eps : {0.005, 0.01, 0.02}) {
    const TubeCheck mc = MonteCarloTube(ev, eps, 4000, 11);
    const double predicted = ev.unit_gap() * std::pow(ev.sigma(eps), 2);
    EXPECT_GT(predicted, 0);
    EXPECT_NEAR(mc.cost_gap_cv.mean, predicted,
                3 * mc.cost_gap_cv.std_error + 0.05 * predicted) << "eps " << eps;
    EXPECT_NEAR(mc.cost.mean, plan.cost + predicted, 3 * mc.cost.std_error + 0.05 * predicted);
  }
  // The planner's predicted_cost is the same second-order prediction at noise_eps.
  EXPECT_NEAR(*plan.predicted_cost, plan.cost + ev.unit_gap() * std::pow(*plan.noise_sigma, 2),
              1e-9);
}

// A linear model: f has no curvature, so the mean shift vanishes and E[J] - J^p is exactly
// the covariance term (no saturation at this noise).
TEST(PredictExpectedCost, LinearModelHasNoMeanShift) {
  Request r;
  r.model = "double_integrator_2d";
  r.start = {0, 0, 0, 0};
  r.goal = {1, 0.5, 0, 0};
  r.horizon = 15;
  r.dt = 0.5;
  r.noise_eps = 0.01;
  const Plan plan = Planner().Solve(r);
  ASSERT_TRUE(plan.ok()) << plan.message;
  const PlanningProblem p = BuildProblem(r);
  const Linearization lin = Linearize(*p.model, p.dt, plan.nominal);
  const ExpectedCost e = PredictExpectedCost(p, plan.nominal, lin, plan.gains, *plan.covariance, plan.cost);
  EXPECT_EQ(e.mean_shift, 0.0);
  EXPECT_GT(e.covariance, 0.0);
  const Evaluator ev(r, plan);
  const TubeCheck mc = MonteCarloTube(ev, 0.01, 4000, 3);
  EXPECT_NEAR(mc.cost_gap_cv.mean, e.gap(), 3 * mc.cost_gap_cv.std_error);
}

TEST_F(Sweep, TheoremOneFirstOrderMeanIsZeroAndTheGapGrowsLikeEpsSquared) {
  const Evaluator ev(*request_, *default_plan_);
  SweepConfig c;
  c.eps_min = 0.001, c.eps_max = 0.01, c.eps_step = 0.001;
  c.runs = 100;
  c.replanning = false;
  const SweepResult small = RunSweep(ev, c);
  ASSERT_EQ(small.points.size(), 10u);
  for (const SweepPoint& p : small.points)
    EXPECT_LE(std::abs(p.first_order_error.mean), kZ99 * p.first_order_error.std_error)
        << "eps " << p.eps;
  c.eps_min = 0.005, c.eps_max = 0.15, c.eps_step = 0.005;
  const SweepFits fits = FitSweep(RunSweep(ev, c));
  ASSERT_TRUE(fits.gap && fits.closed_small && fits.open_small);
  EXPECT_EQ(fits.gap->points, 30);
  EXPECT_GE(fits.gap->exponent, 1.7);
  EXPECT_LE(fits.gap->exponent, 2.3);
  // NMSE is quadratic in the noise too, and the open loop's prefactor the larger.
  EXPECT_NEAR(fits.closed_small->exponent, 2.0, 0.3);
  EXPECT_NEAR(fits.open_small->exponent, 2.0, 0.3);
  EXPECT_GT(fits.open_small->prefactor, 1.5 * fits.closed_small->prefactor);
}

TEST(FitPowerLaw, RecoversAnExactPowerLaw) {
  std::vector<double> x, y;
  for (int i = 1; i <= 10; ++i) {
    x.push_back(0.01 * i);
    y.push_back(3.0 * std::pow(0.01 * i, 1.5));
  }
  y.push_back(-1.0);  // non-positive points are skipped
  x.push_back(0.2);
  const PowerLawFit f = FitPowerLaw(x, y);
  EXPECT_NEAR(f.exponent, 1.5, 1e-12);
  EXPECT_NEAR(f.prefactor, 3.0, 1e-10);
  EXPECT_EQ(f.points, 10);
  EXPECT_THROW(FitPowerLaw({1.0}, {1.0}), std::invalid_argument);
}

TEST(EpsGrid, HasThePapersHundredFiftyLevels) {
  const std::vector<double> eps = EpsGrid(SweepConfig{});
  ASSERT_EQ(eps.size(), 150u);
  EXPECT_DOUBLE_EQ(eps.front(), 0.001);
  EXPECT_NEAR(eps.back(), 0.150, 1e-12);
  SweepConfig bad;
  bad.eps_step = 0;
  EXPECT_THROW(EpsGrid(bad), std::invalid_argument);
}

}  // namespace
}  // namespace tlqr
