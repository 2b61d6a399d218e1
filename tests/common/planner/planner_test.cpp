// The planner end to end (request in, plan out), default settings included.
#include <gtest/gtest.h>

#include "optimizer/problem.hpp"
#include "plan_checks.hpp"
#include "planner/planner.hpp"
#include "scenarios.hpp"

namespace tlqr {
namespace {

Plan SolveAndCheck(Planner& planner, const Request& r) {
  const Plan plan = planner.Solve(r);
  if (plan.ok()) testing::ExpectPlanConsistent(BuildProblem(r), plan);
  return plan;
}

TEST(Planner, DefaultsOnThePaperScenarioAreWithinTenPercentOfTheBestKnownOptimum) {
  Planner planner;
  const Plan plan = SolveAndCheck(planner, testing::PaperRequest());
  ASSERT_EQ(plan.status, Status::kOk) << plan.message;
  EXPECT_LE(plan.cost, 1.10 * testing::kPaperBestCost);
  EXPECT_GE(plan.cost, testing::kPaperBestCost - 1e-6);  // nothing beats the best known
  EXPECT_EQ(plan.model, "car");
  EXPECT_EQ(plan.nx, 3);
  EXPECT_EQ(plan.nu, 2);
  EXPECT_EQ(plan.horizon, 20);
  EXPECT_DOUBLE_EQ(plan.dt, 0.7);
  EXPECT_FALSE(plan.details.solver.empty());
}

TEST(Planner, DefaultsDoNotStopAtTheZeroControlStationaryPointForASidewaysGoal) {
  Planner planner;
  const Plan plan = SolveAndCheck(planner, testing::SidewaysRequest());
  ASSERT_EQ(plan.status, Status::kOk) << plan.message;
  // Reference: the best of 32 diverse starts with the same planner.
  Request many = testing::SidewaysRequest();
  many.starts = 32;
  const Plan best = planner.Solve(many);
  ASSERT_EQ(best.status, Status::kOk);
  EXPECT_LT(best.cost, 5.0);  // the stationary point costs 100
  EXPECT_LE(plan.cost, 1.10 * best.cost);
}

TEST(Planner, ZeroGuessOnIpoptReproducesThePaperNumber) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.initial_guess = "zero";
  r.solver = "ipopt";
  const Plan plan = SolveAndCheck(planner, r);
  ASSERT_EQ(plan.status, Status::kOk);
  EXPECT_NEAR(plan.cost, testing::kPaperZeroGuessCost, 1e-6);
  EXPECT_EQ(plan.details.solver, "ipopt");
}

TEST(Planner, ObstacleAndTerminalEqualityPlansRespectTheirConstraints) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.obstacles = {{{-1.0, 0.75}, 0.1}};
  r.terminal_equality = true;
  const Plan plan = SolveAndCheck(planner, r);
  ASSERT_EQ(plan.status, Status::kOk) << plan.message;
}

TEST(Planner, UnreachableTerminalEqualityIsInfeasibleWithAMessage) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.goal = {20.0, 1.0, 0.0};
  r.terminal_equality = true;
  r.solver = "ipopt";
  const Plan plan = planner.Solve(r);
  EXPECT_EQ(plan.status, Status::kInfeasible);
  EXPECT_FALSE(plan.message.empty());
  EXPECT_TRUE(plan.gains.empty());
}

TEST(Planner, TooShortDeadlineIsTimeout) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.horizon = 400;
  r.dt = 14.0 / 400;
  r.deadline_ms = 0.05;
  const Plan plan = planner.Solve(r);
  EXPECT_EQ(plan.status, Status::kTimeout) << plan.message;
  EXPECT_NE(plan.message.find("deadline_ms"), std::string::npos);
}

TEST(Planner, WarmStartFromAPlanReturnsThatOptimum) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.solver = "ipopt";
  r.initial_guess = "zero";
  const Plan first = planner.Solve(r);
  ASSERT_TRUE(first.ok());
  WarmStart w;
  for (int t = 0; t <= r.horizon; ++t)
    w.states.push_back({first.nominal.states(0, t), first.nominal.states(1, t), first.nominal.states(2, t)});
  for (int t = 0; t < r.horizon; ++t)
    w.controls.push_back({first.nominal.controls(0, t), first.nominal.controls(1, t)});
  r.warm_start = w;
  const Plan again = SolveAndCheck(planner, r);
  ASSERT_TRUE(again.ok()) << again.message;
  EXPECT_NEAR(again.cost, first.cost, 1e-7);
  EXPECT_LE(again.details.iterations, first.details.iterations);
}

TEST(Planner, MoreStartsNeverGiveAWorsePlan) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.solver = "ipopt";
  r.initial_guess = "interpolate";
  const Plan one = planner.Solve(r);
  r.starts = 8;
  const Plan eight = SolveAndCheck(planner, r);
  ASSERT_TRUE(one.ok() && eight.ok());
  EXPECT_LE(eight.cost, one.cost + 1e-12);
  EXPECT_EQ(eight.details.starts_tried, 8);
}

TEST(Planner, NoiseEpsAddsThePredictedCovariance) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.noise_eps = 0.05;
  const Plan plan = planner.Solve(r);
  ASSERT_TRUE(plan.ok());
  ASSERT_TRUE(plan.covariance.has_value());
  ASSERT_EQ(static_cast<int>(plan.covariance->size()), r.horizon + 1);
  EXPECT_EQ(plan.covariance->front().norm(), 0.0);  // x_0 carries no noise
  const double s2 = *plan.noise_sigma * *plan.noise_sigma;
  EXPECT_NEAR((*plan.covariance)[1].trace(), 3 * s2, 1e-15);  // Sigma_1 = Sigma_w
  Request without = testing::PaperRequest();
  EXPECT_FALSE(planner.Solve(without).covariance.has_value());
}

}  // namespace
}  // namespace tlqr
