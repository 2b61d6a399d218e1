// Execution of the gain schedule on the noisy car and the paper's evaluation measures.
#include <gtest/gtest.h>

#include "tlqr/problem/problem.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/sim/simulator.hpp"

namespace tlqr {
namespace {

class Evaluation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Planner planner;
    plan_ = new Plan(planner.Solve(testing::PaperRequest()));
    problem_ = new PlanningProblem(BuildProblem(testing::PaperRequest()));
  }
  static void TearDownTestSuite() {
    delete plan_;
    delete problem_;
  }
  static Plan* plan_;
  static PlanningProblem* problem_;
};
Plan* Evaluation::plan_ = nullptr;
PlanningProblem* Evaluation::problem_ = nullptr;

TEST_F(Evaluation, WithoutNoiseBothLoopsReproduceTheNominal) {
  ASSERT_TRUE(plan_->ok());
  const TrackingPolicy policy(plan_->nominal, plan_->gains, problem_->u_min, problem_->u_max);
  const Eigen::MatrixXd draws = StandardNormalDraws(3, 20, 1);
  for (bool closed : {true, false}) {
    const ExecutedRun run = Execute(*problem_, policy, 0.0, draws, closed);
    EXPECT_LT((run.states - plan_->nominal.states).cwiseAbs().maxCoeff(), 1e-8);
    EXPECT_NEAR(run.cost, plan_->cost, 1e-7);
    EXPECT_LT(run.nmse, 1e-12);
    EXPECT_NEAR(run.first_order_cost_error, 0.0, 1e-7);
  }
}

TEST_F(Evaluation, AppliedControlsAreSaturatedAtTheBounds) {
  const TrackingPolicy policy(plan_->nominal, plan_->gains, problem_->u_min, problem_->u_max);
  const ExecutedRun run = Execute(*problem_, policy, 0.3, StandardNormalDraws(3, 20, 9), true);
  int saturated = 0;
  for (int t = 0; t < 20; ++t) {
    EXPECT_TRUE((run.controls.col(t).array() <= problem_->u_max.array()).all());
    EXPECT_TRUE((run.controls.col(t).array() >= problem_->u_min.array()).all());
    saturated += (run.controls.col(t).array() == problem_->u_max.array()).count() +
                 (run.controls.col(t).array() == problem_->u_min.array()).count();
  }
  EXPECT_GT(saturated, 0);  // at this noise level the feedback does hit the bounds
  // The executed cost is recomputed from what was applied.
  EXPECT_NEAR(run.cost, Cost(*problem_, Trajectory{run.states, run.controls}), 1e-12);
}

TEST_F(Evaluation, NoiseScalesWithTheLargestNominalControl) {
  double max_norm = 0;
  for (int t = 0; t < 20; ++t) max_norm = std::max(max_norm, plan_->nominal.controls.col(t).norm());
  EXPECT_DOUBLE_EQ(NoiseSigma(plan_->nominal, 0.1), 0.1 * max_norm);
}

TEST_F(Evaluation, SameSeedSameDraws) {
  EXPECT_EQ((StandardNormalDraws(3, 20, 77) - StandardNormalDraws(3, 20, 77)).norm(), 0.0);
  EXPECT_GT((StandardNormalDraws(3, 20, 77) - StandardNormalDraws(3, 20, 78)).norm(), 1.0);
}

TEST_F(Evaluation, ClosedLoopNmseIsBelowOpenLoopAtEps005) {
  const MonteCarloResult mc = MonteCarlo(*problem_, *plan_, 0.05, 200, 1000);
  EXPECT_LT(mc.nmse_closed.mean, mc.nmse_open.mean);
  // The difference is significant, not noise (paired draws; loose 3-sigma bound).
  EXPECT_LT(mc.nmse_closed.mean + 3 * mc.nmse_closed.std_error,
            mc.nmse_open.mean + 3 * mc.nmse_open.std_error);
  EXPECT_GT(mc.nmse_closed.mean, 0.0);
}

TEST_F(Evaluation, TheoremOneFirstOrderCostErrorHasZeroMean) {
  const MonteCarloResult mc = MonteCarlo(*problem_, *plan_, 0.005, 2000, 5000);
  ASSERT_GT(mc.first_order_error.std_error, 0.0);
  EXPECT_LT(std::abs(mc.first_order_error.mean), 2.576 * mc.first_order_error.std_error)
      << "mean " << mc.first_order_error.mean << " stderr " << mc.first_order_error.std_error;
}

TEST_F(Evaluation, NmseVanishesAsNoiseVanishes) {
  const MonteCarloResult small = MonteCarlo(*problem_, *plan_, 0.001, 100, 1);
  const MonteCarloResult large = MonteCarlo(*problem_, *plan_, 0.05, 100, 1);
  EXPECT_LT(small.nmse_closed.mean, 0.01 * large.nmse_closed.mean);
  EXPECT_LT(small.nmse_open.mean, 0.01 * large.nmse_open.mean);
}

}  // namespace
}  // namespace tlqr
