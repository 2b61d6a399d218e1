// Angle states (docs/problem.md "Angle states"): the circular heading error, its derivatives
// against central differences of the cost, goals a full turn apart, the short way round, and
// the paper scenario unchanged by the setting.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "plan_checks.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/problem/problem.hpp"

namespace tlqr {
namespace {

constexpr double kTwoPi = 2.0 * M_PI;

Request WithAngleError(Request r, const char* setting) {
  r.angle_error = setting;
  return r;
}

// A car trajectory whose headings are far from the goal's (beyond a half turn at some steps)
// and non-trivial weights on every state.
struct Fixture {
  PlanningProblem p;
  Trajectory traj;
};

Fixture Winding(const char* setting) {
  Request r = testing::PaperRequest();
  r.goal = {-0.5, 1.0, 0.4};
  r.horizon = 6;
  r.weights.Q = Numbers{1.0, 2.0, 3.0};
  r.weights.Qf = Numbers{10.0, 20.0, 30.0};
  Fixture f{BuildProblem(WithAngleError(r, setting)), {}};
  f.traj.states.resize(3, 7);
  f.traj.controls.resize(2, 6);
  for (int t = 0; t <= 6; ++t) {
    f.traj.states.col(t) << -1.5 + 0.2 * t, 0.5 + 0.1 * std::sin(t), -4.0 + 1.7 * t;
  }
  for (int t = 0; t < 6; ++t) f.traj.controls.col(t) << 0.3 - 0.05 * t, 0.2 * std::cos(t);
  return f;
}

TEST(AngleCost, CarAndUnicycleHaveAHeadingTheDoubleIntegratorNone) {
  EXPECT_EQ(FindModelInfo("car")->angle_states, std::vector<int>{2});
  EXPECT_EQ(FindModelInfo("unicycle")->angle_states, std::vector<int>{2});
  EXPECT_TRUE(FindModelInfo("double_integrator_2d")->angle_states.empty());
}

TEST(AngleCost, CircularTermIsTwoOneMinusCosineWeightedByTheDiagonal) {
  const Fixture c = Winding("circular"), pl = Winding("plain");
  EXPECT_EQ(c.p.circular_angles, std::vector<int>{2});
  EXPECT_TRUE(pl.p.circular_angles.empty());
  // By hand: plain position and control terms, 2 (1 - cos d) on the heading.
  double J = 0;
  for (int t = 0; t <= 6; ++t) {
    const double w = t < 6 ? 1.0 : 10.0;
    const auto x = c.traj.states.col(t);
    const double dx = x(0) + 0.5, dy = x(1) - 1.0, dth = x(2) - 0.4;
    J += w * (dx * dx + 2 * dy * dy + 3 * 2 * (1 - std::cos(dth)));
    if (t < 6) J += c.traj.controls.col(t).squaredNorm();
  }
  EXPECT_NEAR(Cost(c.p, c.traj), J, 1e-12 * J);
  // Plain: the squared difference, a very different number for these headings.
  double Jp = 0;
  for (int t = 0; t <= 6; ++t) {
    const double w = t < 6 ? 1.0 : 10.0;
    const auto x = pl.traj.states.col(t);
    const double dx = x(0) + 0.5, dy = x(1) - 1.0, dth = x(2) - 0.4;
    Jp += w * (dx * dx + 2 * dy * dy + 3 * dth * dth);
    if (t < 6) Jp += pl.traj.controls.col(t).squaredNorm();
  }
  EXPECT_NEAR(Cost(pl.p, pl.traj), Jp, 1e-12 * Jp);
  EXPECT_GT(Jp, 2 * J);
}

TEST(AngleCost, GradientAndHessianMatchCentralDifferencesOfTheCost) {
  for (const char* setting : {"circular", "plain"}) {
    SCOPED_TRACE(setting);
    Fixture f = Winding(setting);
    const double h = 1e-5;
    for (int t = 1; t <= 6; ++t) {
      const Eigen::MatrixXd& W = t < 6 ? f.p.Q : f.p.Qf;
      const Eigen::VectorXd x = f.traj.states.col(t);
      const Eigen::VectorXd g = StateTermGradient(f.p, W, x);
      const Eigen::MatrixXd H = 2.0 * StateTermHalfHessian(f.p, W, x);
      for (int i = 0; i < 3; ++i) {
        Trajectory up = f.traj, down = f.traj;
        up.states(i, t) += h;
        down.states(i, t) -= h;
        const double fd = (Cost(f.p, up) - Cost(f.p, down)) / (2 * h);
        EXPECT_NEAR(g(i), fd, 1e-6 * std::max(1.0, std::abs(fd))) << "t " << t << " i " << i;
        const Eigen::VectorXd gd = (StateTermGradient(f.p, W, up.states.col(t)) -
                                    StateTermGradient(f.p, W, down.states.col(t))) / (2 * h);
        for (int j = 0; j < 3; ++j)
          EXPECT_NEAR(H(j, i), gd(j), 1e-6 * std::max(1.0, std::abs(gd(j))))
              << "t " << t << " (" << j << "," << i << ")";
      }
    }
  }
}

TEST(AngleCost, CircularCostIsTheSameForHeadingsAFullTurnApart) {
  Fixture f = Winding("circular");
  const double J = Cost(f.p, f.traj);
  for (int t = 2; t <= 4; ++t) f.traj.states(2, t) += (t % 2 ? 1 : -1) * kTwoPi;
  EXPECT_NEAR(Cost(f.p, f.traj), J, 1e-12 * J);
}

TEST(AngleGoal, TheGoalsRepresentativeNearestTheStartAndInsideTheBounds) {
  constexpr double kInf = INFINITY;
  EXPECT_DOUBLE_EQ(NearestGoalAngle(3.18, 0.0, -kInf, kInf), 3.18 - kTwoPi);
  EXPECT_DOUBLE_EQ(NearestGoalAngle(-3.1, 0.0, -kInf, kInf), -3.1);
  EXPECT_DOUBLE_EQ(NearestGoalAngle(1.0 + 2 * kTwoPi, 0.5, -kInf, kInf), 1.0);
  // The nearest (-2.9) is below the bound: the next one inside it.
  EXPECT_DOUBLE_EQ(NearestGoalAngle(-2.9, 0.0, -1.0, 4.0), -2.9 + kTwoPi);
  // None inside: the goal as given (validation reports it when it must be reached).
  EXPECT_DOUBLE_EQ(NearestGoalAngle(0.5, 0.0, 1.0, 2.0), 0.5);
  // Narrow bounds two turns away: the one representative inside them.
  EXPECT_NEAR(NearestGoalAngle(0.5, 0.0, 12.0, 13.5), 0.5 + 2 * kTwoPi, 1e-12);
  const PlanningProblem p = BuildProblem(WithAngleError([] {
    Request r = testing::PaperRequest();
    r.goal[2] = 3.18;
    return r;
  }(), "circular"));
  EXPECT_DOUBLE_EQ(p.xg(2), 3.18 - kTwoPi);
  EXPECT_DOUBLE_EQ(p.xg(0), -0.5);
}

TEST(AngleGoal, FullMatrixCouplingTheHeadingIsRefusedWithCircular) {
  Request r = testing::PaperRequest();
  r.weights.Qf = Numbers{100, 0, 1, 0, 100, 0, 1, 0, 100};
  EXPECT_THROW(BuildProblem(WithAngleError(r, "circular")), std::invalid_argument);
  EXPECT_NO_THROW(BuildProblem(WithAngleError(r, "plain")));
  const StatusMessage v = ValidateRequest(r);  // the default is circular
  EXPECT_EQ(v.status, Status::kInvalidRequest);
  EXPECT_EQ(v.message.rfind("weights.Qf[6]: ", 0), 0u) << v.message;
  EXPECT_NE(v.message.find("angle_error"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("\"plain\""), std::string::npos) << v.message;
  EXPECT_TRUE(ValidateRequest(WithAngleError(r, "plain")).ok());
  // Coupling two positions stays allowed.
  r.weights.Qf = Numbers{100, 1, 0, 1, 100, 0, 0, 0, 100};
  EXPECT_TRUE(ValidateRequest(r).ok()) << ValidateRequest(r).message;
}

TEST(AngleGoal, UnknownSettingNamesTheFieldAndTheAcceptedValues) {
  const StatusMessage v = ValidateRequest(WithAngleError(testing::PaperRequest(), "wrapped"));
  EXPECT_EQ(v.status, Status::kInvalidRequest);
  EXPECT_EQ(v.message.rfind("angle_error: ", 0), 0u) << v.message;
  EXPECT_NE(v.message.find("'wrapped'"), std::string::npos) << v.message;
  EXPECT_NE(v.message.find("circular, plain"), std::string::npos) << v.message;
}

// --- Plans ---

Plan SolveChecked(const Request& r) {
  Planner planner;
  const Plan plan = planner.Solve(r);
  EXPECT_EQ(plan.status, Status::kOk) << plan.message;
  if (plan.ok()) testing::ExpectPlanConsistent(BuildProblem(r), plan);
  return plan;
}

class AngleBackend : public ::testing::TestWithParam<const char*> {};

TEST_P(AngleBackend, GoalsAFullTurnApartGiveTheSamePlanWithCircular) {
  Request r = testing::PaperRequest();
  r.solver = GetParam();
  r.goal[2] = 1.2;
  const Plan a = SolveChecked(WithAngleError(r, "circular"));
  r.goal[2] = 1.2 + kTwoPi;
  const Plan b = SolveChecked(WithAngleError(r, "circular"));
  r.goal[2] = 1.2 - 2 * kTwoPi;
  const Plan c = SolveChecked(WithAngleError(r, "circular"));
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_NEAR(a.cost, b.cost, 1e-9);
  EXPECT_NEAR(a.cost, c.cost, 1e-9);
  EXPECT_LT((a.nominal.states - b.nominal.states).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((a.nominal.states - c.nominal.states).cwiseAbs().maxCoeff(), 1e-6);
  // Plain: two full turns less is a different goal: the car turns much further (its final
  // heading ends more than half a turn below the circular plan's, toward 1.2 - 4 pi), at a
  // cost well above the circular plan's.
  const Plan d = SolveChecked(WithAngleError(r, "plain"));
  ASSERT_TRUE(d.ok());
  const int K = r.horizon;
  EXPECT_LT(d.nominal.states(2, K), a.nominal.states(2, K) - kTwoPi / 2)
      << "plain final heading " << d.nominal.states(2, K) << ", circular " << a.nominal.states(2, K);
  EXPECT_GT(d.cost, 1.5 * a.cost);
}

TEST_P(AngleBackend, TerminalEqualityReachesTheNearestRepresentative) {
  Request r = testing::PaperRequest();
  r.solver = GetParam();
  r.horizon = 30;
  r.terminal_equality = true;
  r.goal[2] = 0.5 + kTwoPi;
  const Plan plan = SolveChecked(WithAngleError(r, "circular"));
  ASSERT_TRUE(plan.ok());
  EXPECT_NEAR(plan.nominal.states(2, r.horizon), 0.5, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Backends, AngleBackend, ::testing::Values("ipopt", "riccati"));

TEST(AnglePlans, AHalfTurnGoalCostsAboutTheSameEitherSideWithCircular) {
  // The car at the origin facing heading pi, asked to stay there and face -3.1 or 3.18 rad:
  // on the circle both are a turn of about 0.04 rad. Default starts.
  Request r = testing::PaperRequest();
  r.start = {0.0, 0.0, M_PI};
  r.goal = {0.0, 0.0, -3.1};
  const Plan minus_c = SolveChecked(WithAngleError(r, "circular"));
  const Plan minus_p = SolveChecked(WithAngleError(r, "plain"));
  r.goal[2] = 3.18;
  const Plan plus_c = SolveChecked(WithAngleError(r, "circular"));
  const Plan plus_p = SolveChecked(WithAngleError(r, "plain"));
  ASSERT_TRUE(minus_c.ok() && minus_p.ok() && plus_c.ok() && plus_p.ok());
  EXPECT_LT(std::max(minus_c.cost, plus_c.cost) / std::min(minus_c.cost, plus_c.cost), 1.5)
      << minus_c.cost << " " << plus_c.cost;
  EXPECT_NEAR(minus_c.nominal.states(2, r.horizon), -3.1 + kTwoPi, 0.3);  // the short way
  // The paper's plain difference: -3.1 is almost a full turn away, a far dearer goal, and
  // the plan spins the car round to reach it.
  EXPECT_GT(minus_p.cost / plus_p.cost, 10.0) << minus_p.cost << " " << plus_p.cost;
  EXPECT_LT(minus_p.nominal.states(2, r.horizon), -2.5);
}

TEST(AnglePlans, PaperScenarioIsTheSameUnderBothSettings) {
  // The paper's reference number from all-zero controls, on both backends, with either
  // setting and with the default.
  for (const char* solver : {"ipopt", "riccati"}) {
    for (const char* setting : {"plain", "circular", ""}) {
      SCOPED_TRACE(std::string(solver) + " " + setting);
      Request r = testing::PaperRequest();
      r.solver = solver;
      r.initial_guess = "zero";
      if (*setting) r.angle_error = setting;
      const Plan plan = SolveChecked(r);
      EXPECT_NEAR(plan.cost, testing::kPaperZeroGuessCost, 1e-6);
    }
  }
  // The default starts: the same plan either way.
  const Plan plain = SolveChecked(WithAngleError(testing::PaperRequest(), "plain"));
  const Plan circular = SolveChecked(WithAngleError(testing::PaperRequest(), "circular"));
  ASSERT_TRUE(plain.ok() && circular.ok());
  EXPECT_NEAR(plain.cost, circular.cost, 1e-6);
  EXPECT_LT((plain.nominal.states - circular.nominal.states).cwiseAbs().maxCoeff(), 1e-4);
}

}  // namespace
}  // namespace tlqr
