// The Ipopt backend on the paper scenario and its variations: reference numbers of
// docs/problem.md, constraint handling, and the mapping of failures to statuses.
#include <gtest/gtest.h>

#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "plan_checks.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace tlqr {
namespace {

class IpoptBackend : public ::testing::Test {
 protected:
  SolveResult Solve(const Request& r, const std::string& guess = "zero", SolveOptions o = {}) {
    problem_ = BuildProblem(r);
    return ipopt_->Solve(problem_, MakeGuess(problem_, guess), o);
  }
  Plan AsPlan(const SolveResult& s) {
    Plan p;
    p.status = s.status;
    p.nominal = s.traj;
    p.cost = s.cost;
    return p;
  }
  std::unique_ptr<TrajectoryOptimizer> ipopt_ = MakeIpoptOptimizer();
  PlanningProblem problem_;
};

TEST_F(IpoptBackend, PaperScenarioFromZeroControlsReachesTheReferenceCost) {
  const SolveResult r = Solve(testing::PaperRequest(), "zero");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_NEAR(r.cost, testing::kPaperZeroGuessCost, 1e-6);
  testing::ExpectPlanConsistent(problem_, AsPlan(r), 1e-8, false);
  EXPECT_EQ(r.raw_message, "Solve_Succeeded");
  EXPECT_GT(r.iterations, 0);
}

TEST_F(IpoptBackend, ZeroControlsAreStationaryForASidewaysGoal) {
  // docs/models.md (car): at zero speed steering has no effect, so the solver never moves.
  const SolveResult r = Solve(testing::SidewaysRequest(), "zero");
  ASSERT_EQ(r.status, Status::kOk);
  EXPECT_NEAR(r.cost, 100.0, 1e-6);  // Qf * |(0, 1, 0)|^2
  EXPECT_LT(r.traj.controls.cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(IpoptBackend, TerminalEqualityIsMet) {
  Request req = testing::PaperRequest();
  req.terminal_equality = true;
  const SolveResult r = Solve(req, "interpolate");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  testing::ExpectPlanConsistent(problem_, AsPlan(r), 1e-8, false);
  EXPECT_LT((r.traj.states.col(req.horizon) - problem_.xg).norm(), 1e-8);
}

TEST_F(IpoptBackend, ObstaclesAreAvoided) {
  Request req = testing::PaperRequest();
  req.obstacles = {{{-1.0, 0.75}, 0.1}, {{-0.7, 0.95}, 0.08}};
  req.obstacle_margin = 0.02;
  const SolveResult r = Solve(req, "interpolate");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  testing::ExpectPlanConsistent(problem_, AsPlan(r), 1e-8, false);
}

TEST_F(IpoptBackend, StateBoundsHold) {
  Request req = testing::PaperRequest();
  req.bounds.x_max = Numbers{10, 0.8, 10};
  const SolveResult r = Solve(req, "interpolate");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  testing::ExpectPlanConsistent(problem_, AsPlan(r), 1e-8, false);
  EXPECT_LE(r.traj.states.row(1).maxCoeff(), 0.8 + 1e-8);
}

TEST_F(IpoptBackend, UnreachableTerminalEqualityIsInfeasible) {
  Request req = testing::PaperRequest();
  req.goal = {20.0, 1.0, 0.0};  // 21.5 m away; at most 0.6 * 0.7 * 20 = 8.4 m reachable
  req.terminal_equality = true;
  const SolveResult r = Solve(req, "interpolate");
  EXPECT_EQ(r.status, Status::kInfeasible) << r.raw_message;
  EXPECT_NE(r.message.find("terminal_equality"), std::string::npos) << r.message;
}

TEST_F(IpoptBackend, PastDeadlineIsTimeout) {
  SolveOptions o;
  o.deadline = Clock::now();
  const SolveResult r = Solve(testing::PaperRequest(), "zero", o);
  EXPECT_EQ(r.status, Status::kTimeout);
  EXPECT_NE(r.message.find("deadline_ms"), std::string::npos) << r.message;
}

TEST_F(IpoptBackend, IterationLimitIsMaxIterations) {
  SolveOptions o;
  o.max_iterations = 2;
  const SolveResult r = Solve(testing::PaperRequest(), "zero", o);
  EXPECT_EQ(r.status, Status::kMaxIterations);
  EXPECT_NE(r.message.find("max_iterations"), std::string::npos);
}

TEST_F(IpoptBackend, ReusedApplicationGivesIdenticalResults) {
  const SolveResult a = Solve(testing::PaperRequest(), "zero");
  Solve(testing::SidewaysRequest(), "interpolate");  // a different problem in between
  const SolveResult b = Solve(testing::PaperRequest(), "zero");
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ((a.traj.states - b.traj.states).norm(), 0.0);
}

TEST_F(IpoptBackend, WarmStartAfterOneStepShiftConvergesFast) {
  const SolveResult cold = Solve(testing::PaperRequest(), "zero");
  ASSERT_EQ(cold.status, Status::kOk);
  // Shift: start from x_1 with K-1 steps, reusing the tail of the optimum.
  Request shifted = testing::PaperRequest();
  shifted.horizon = 19;
  shifted.start = {cold.traj.states(0, 1), cold.traj.states(1, 1), cold.traj.states(2, 1)};
  problem_ = BuildProblem(shifted);
  InitialGuess g;
  g.traj.states = cold.traj.states.rightCols(20);
  g.traj.controls = cold.traj.controls.rightCols(19);
  g.multipliers = cold.multipliers.rightCols(19);
  const SolveResult warm = ipopt_->Solve(problem_, g, {});
  ASSERT_EQ(warm.status, Status::kOk) << warm.message;
  EXPECT_LT(warm.iterations, cold.iterations);
  testing::ExpectPlanConsistent(problem_, AsPlan(warm), 1e-8, false);
}

TEST_F(IpoptBackend, OtherModelsSolveConsistently) {
  Request uni = testing::PaperRequest();
  uni.model = "unicycle";
  SolveResult r = Solve(uni, "interpolate");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  testing::ExpectPlanConsistent(problem_, AsPlan(r), 1e-8, false);

  Request di;
  di.model = "double_integrator_2d";
  di.start = {0, 0, 0, 0};
  di.goal = {1, 0.5, 0, 0};
  di.horizon = 15;
  r = Solve(di, "zero");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  testing::ExpectPlanConsistent(problem_, AsPlan(r), 1e-8, false);
}

}  // namespace
}  // namespace tlqr
