// The replan rule and the tube's statistics: chi-square and normal quantiles against table
// values, the Mahalanobis distance against hand computations, the rule's decisions, the
// replan request, and the false-alarm rate of the chi-square threshold on Monte Carlo runs.
#include <gtest/gtest.h>

#include <cmath>

#include "tlqr/replan/replan_rule.hpp"
#include "tlqr/eval/sweep.hpp"
#include "tlqr/lqr/tracking_tube.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace tlqr {
namespace {

TEST(ChiSquareQuantile, MatchesTableValues) {
  // Abramowitz & Stegun table 26.8 / NIST handbook, 6 significant digits and more.
  struct Row { int dof; double p, x; };
  const Row table[] = {{1, 0.95, 3.841459}, {1, 0.99, 6.634897}, {1, 0.5, 0.4549364},
                       {2, 0.95, 5.991465}, {2, 0.05, 0.1025866}, {3, 0.95, 7.814728},
                       {3, 0.99, 11.344867}, {3, 0.999, 16.266236}, {3, 0.01, 0.1148318},
                       {4, 0.99, 13.276704}, {6, 0.5, 5.348121},  {10, 0.05, 3.940299},
                       {10, 0.95, 18.307038}, {30, 0.99, 50.892181}, {100, 0.95, 124.342113}};
  for (const Row& r : table)
    EXPECT_NEAR(ChiSquareQuantile(r.dof, r.p), r.x, 2e-6 * r.x) << r.dof << " " << r.p;
  // Two degrees of freedom have a closed form: x = -2 ln(1 - p).
  for (double p : {0.001, 0.3, 0.9, 0.999999})
    EXPECT_NEAR(ChiSquareQuantile(2, p), -2 * std::log1p(-p), 1e-10 * (1 - 2 * std::log1p(-p)));
}

TEST(ChiSquareQuantile, RejectsBadArguments) {
  EXPECT_THROW(ChiSquareQuantile(0, 0.5), std::invalid_argument);
  EXPECT_THROW(ChiSquareQuantile(3, 1.0), std::invalid_argument);
  EXPECT_THROW(ChiSquareQuantile(3, 0.0), std::invalid_argument);
}

TEST(NormalQuantile, MatchesTableValues) {
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-13);
  EXPECT_NEAR(NormalQuantile(0.995), 2.575829303548901, 1e-12);
  EXPECT_NEAR(NormalQuantile(0.001), -3.090232306167814, 1e-12);
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(NormalQuantile(1e-10), -6.361340902404056, 1e-9);
}

TEST(MahalanobisSquared, MatchesHandComputation) {
  Eigen::MatrixXd S = Eigen::Vector3d(4.0, 1.0, 0.25).asDiagonal();
  EXPECT_NEAR(MahalanobisSquared(S, Eigen::Vector3d(2.0, 1.0, 0.5)), 3.0, 1e-8);
  // Correlated 2x2: [[2,1],[1,2]]^-1 = [[2,-1],[-1,2]]/3, e = (1,1): d^2 = 2/3.
  Eigen::Matrix2d C;
  C << 2, 1, 1, 2;
  EXPECT_NEAR(MahalanobisSquared(C, Eigen::Vector2d(1.0, 1.0)), 2.0 / 3.0, 1e-8);
  // Sigma_0 = 0: zero error is distance 0, any other error is far outside.
  const Eigen::MatrixXd zero = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_EQ(MahalanobisSquared(zero, Eigen::Vector3d::Zero()), 0.0);
  EXPECT_GT(MahalanobisSquared(zero, Eigen::Vector3d(1e-3, 0, 0)), 1e6);
}

Plan PlanWithTube(double sigma) {
  Plan p;
  p.status = Status::kOk;
  p.nx = 3;
  p.covariance = std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Zero(3, 3),
                                              sigma * sigma * Eigen::MatrixXd::Identity(3, 3)};
  p.noise_sigma = sigma;
  return p;
}

TEST(ShouldReplan, EuclideanComparesTheErrorNorm) {
  const ReplanRule rule{ReplanMetric::kEuclidean, 0.25};
  const Plan plan = PlanWithTube(0.1);
  EXPECT_TRUE(ShouldReplan(rule, 1, Eigen::Vector3d(0.2, 0.2, 0.0), plan));  // 0.283
  EXPECT_FALSE(ShouldReplan(rule, 1, Eigen::Vector3d(0.2, 0.1, 0.0), plan));  // 0.224
  EXPECT_THROW(ShouldReplan(rule, 1, Eigen::Vector2d(0.2, 0.1), plan), std::invalid_argument);
}

TEST(ShouldReplan, MahalanobisUsesTheChiSquareQuantile) {
  const ReplanRule rule{ReplanMetric::kMahalanobis, 0.99};
  const Plan plan = PlanWithTube(0.1);  // Sigma_1 = 0.01 I: d^2 = 100 ||e||^2
  EXPECT_NEAR(TriggerLevel(rule, 3), 11.344867, 1e-5);
  EXPECT_TRUE(ShouldReplan(rule, 1, Eigen::Vector3d(0.34, 0.0, 0.0), plan));   // d^2 = 11.56
  EXPECT_FALSE(ShouldReplan(rule, 1, Eigen::Vector3d(0.33, 0.0, 0.0), plan));  // d^2 = 10.89
  EXPECT_FALSE(ShouldReplan(rule, 0, Eigen::Vector3d::Zero(), plan));
  EXPECT_TRUE(ShouldReplan(rule, 0, Eigen::Vector3d(1e-4, 0, 0), plan));
  EXPECT_THROW(ShouldReplan(rule, 2, Eigen::Vector3d::Zero(), plan), std::invalid_argument);
  Plan bare = plan;
  bare.covariance.reset();
  EXPECT_THROW(ShouldReplan(rule, 1, Eigen::Vector3d::Zero(), bare), std::invalid_argument);
}

TEST(ReplanRuleFor, DefaultsAndMessagesNameTheField) {
  Request r = testing::PaperRequest();
  ReplanRule rule = ReplanRuleFor(r);
  EXPECT_EQ(rule.metric, ReplanMetric::kEuclidean);
  EXPECT_EQ(rule.threshold, 0.25);
  r.replan_metric = "mahalanobis";
  try {
    ReplanRuleFor(r);
    ADD_FAILURE() << "mahalanobis without noise_eps accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("noise_eps"), std::string::npos) << e.what();
  }
  r.noise_eps = 0.05;
  EXPECT_EQ(ReplanRuleFor(r).threshold, 0.99);
  r.replan_threshold = 2.0;
  try {
    ReplanRuleFor(r);
    ADD_FAILURE() << "a probability level of 2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("replan_threshold"), std::string::npos) << e.what();
  }
}

TEST(TailReplanRequest, StartsAtTheStateOverTheRemainingHorizon) {
  const Request r = testing::PaperRequest();
  const Plan plan = Planner().Solve(r);
  ASSERT_TRUE(plan.ok());
  const Eigen::Vector3d x(-1.2, 0.6, 0.1);
  const std::optional<Request> q = TailReplanRequest(r, plan, 5, x);
  ASSERT_TRUE(q);
  EXPECT_EQ(q->horizon, 15);
  EXPECT_EQ(q->start, (Numbers{-1.2, 0.6, 0.1}));
  EXPECT_EQ(q->goal, r.goal);
  ASSERT_TRUE(q->warm_start);
  ASSERT_EQ(q->warm_start->states.size(), 16u);
  ASSERT_EQ(q->warm_start->controls.size(), 15u);
  EXPECT_EQ(q->warm_start->states[1][0], plan.nominal.states(0, 6));
  EXPECT_EQ(q->warm_start->controls[0][1], plan.nominal.controls(1, 5));
  EXPECT_FALSE(TailReplanRequest(r, plan, 20, x));
  const Plan replanned = Planner().Solve(*q);
  EXPECT_EQ(replanned.status, Status::kOk) << replanned.message;
}

// When the tube holds (small noise), d^2 on the predicted covariance is chi-square with nx
// degrees of freedom: the 95 % quantile is exceeded at about 5 % of the steps.
TEST(ShouldReplan, MahalanobisFalseAlarmRateMatchesTheLevel) {
  Request r = testing::PaperRequest();
  r.noise_eps = 0.01;
  const Plan plan = Planner().Solve(r);
  ASSERT_TRUE(plan.ok());
  const Evaluator ev(r, plan);
  const ReplanRule rule{ReplanMetric::kMahalanobis, 0.95};
  int alarms = 0, checks = 0;
  for (int j = 0; j < 2000; ++j) {
    const RunTriple run = ev.Simulate(0.01, SeedFor(7, 0, j), false, nullptr);
    for (int t = 1; t <= r.horizon; ++t, ++checks) {
      const Eigen::VectorXd e = run.closed.states.col(t) - plan.nominal.states.col(t);
      alarms += ShouldReplan(rule, t, e, plan);
    }
  }
  const double rate = static_cast<double>(alarms) / checks;
  EXPECT_NEAR(rate, 0.05, 0.005) << alarms << " of " << checks;  // binomial SE 0.0011
}

}  // namespace
}  // namespace tlqr
