// The planner end to end (request in, plan out), default settings included.
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/problem/problem.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "plan_checks.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/scenarios/scenarios.hpp"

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

// Against the paper scenario's known numbers, not against another run of the planner: the
// old default of 4 starts (`starts: 4`) stops at the optimum that Ipopt reaches from zero
// controls (1.0393478), and 32 starts find the best known optimum J* = 1.0340543436 (a
// 1,300-start search) with its final state, both to 1e-6.
TEST(Planner, MoreStartsReachTheBestKnownOptimumThatFourStartsMiss) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.starts = 4;
  const Plan four = SolveAndCheck(planner, r);
  ASSERT_TRUE(four.ok()) << four.message;
  EXPECT_NEAR(four.cost, testing::kPaperZeroGuessCost, 1e-6);
  EXPECT_EQ(four.details.stop_reason, "starts");
  r.starts = 32;
  const Plan many = SolveAndCheck(planner, r);
  ASSERT_TRUE(many.ok()) << many.message;
  EXPECT_NEAR(many.cost, testing::kPaperBestCost, 1e-6);
  EXPECT_EQ(many.details.starts_tried, 32);
  const Eigen::Vector3d best_final(-0.49890826, 0.99263850, 0.00443564);
  EXPECT_LT((many.nominal.states.col(r.horizon) - best_final).cwiseAbs().maxCoeff(), 1e-6)
      << many.nominal.states.col(r.horizon).transpose();
}

// 32 starts reach the best known optimum of the paper scenario (a 1,300-start search), with
// the start strategy that every model and scenario gets.
TEST(PlannerStarts, ThirtyTwoStartsReachTheBestKnownOptimumOfThePaperScenario) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.starts = 32;
  for (const char* solver : {"riccati", "auto"}) {
    r.solver = solver;
    const Plan plan = SolveAndCheck(planner, r);
    ASSERT_TRUE(plan.ok()) << plan.message;
    EXPECT_NEAR(plan.cost, testing::kPaperBestCost, 1e-4) << solver;
    EXPECT_GE(plan.cost, testing::kPaperBestCost - 1e-7) << solver;
    EXPECT_EQ(plan.details.starts_tried, 32);
    EXPECT_EQ(plan.details.solver, "riccati");
    EXPECT_NEAR(plan.nominal.states(0, r.horizon), -0.49890826, 1e-4);  // the best known x_K
    EXPECT_NEAR(plan.nominal.states(1, r.horizon), 0.99263850, 1e-4);
    EXPECT_NEAR(plan.nominal.states(2, r.horizon), 0.00443564, 1e-4);
  }
}

// Elsewhere (another model, obstacles, a sideways goal) more starts are never worse than
// 4 (the former default) and the plans stay feasible.
TEST(PlannerStarts, ThirtyTwoStartsAreAtLeastAsGoodAsFourOnOtherCases) {
  Planner planner;
  Request unicycle = testing::PaperRequest();
  unicycle.model = "unicycle";
  unicycle.obstacles = {{{-1.0, 0.75}, 0.1}};
  Request obstacle = testing::PaperRequest();
  obstacle.obstacles = {{{-1.0, 0.75}, 0.1}};
  int strictly_better = 0;
  for (Request r : {testing::SidewaysRequest(), obstacle, unicycle}) {
    r.solver = "riccati";
    r.starts = 4;
    const Plan four = SolveAndCheck(planner, r);
    r.starts = 32;
    const Plan many = SolveAndCheck(planner, r);
    ASSERT_TRUE(four.ok() && many.ok()) << four.message << many.message;
    EXPECT_LE(many.cost, four.cost + 1e-12) << r.model;
    strictly_better += many.cost < four.cost * (1 - 1e-3);
  }
  // On the car cases 4 starts stop 1-3 % above the best of 32 (measured by
  // bench/start_search): the extra starts must find something.
  EXPECT_GE(strictly_better, 2);
}

TEST(Planner, AValidatedRequestGivesThePlanOfTheRequest) {
  const Request r = testing::PaperRequest();
  std::shared_ptr<const ValidRequest> valid;
  ASSERT_TRUE(ValidateRequest(r, valid).ok());
  ASSERT_TRUE(valid);
  const Plan direct = Planner().Solve(r);
  const Plan validated = Planner().Solve(*valid);
  ASSERT_TRUE(direct.ok()) << direct.message;
  EXPECT_EQ(validated.status, direct.status);
  EXPECT_EQ(validated.cost, direct.cost);
  EXPECT_EQ(validated.nominal.controls, direct.nominal.controls);
  Request bad = r;
  bad.horizon = 0;
  EXPECT_EQ(ValidateRequest(bad, valid).message, ValidateRequest(bad).message);
  EXPECT_FALSE(valid) << "no ValidRequest for an invalid request";
}

TEST(Planner, APlannerThatTakesOverContinuesFromTheHandOverToTheSamePlan) {
  Request r = testing::PaperRequest();
  r.max_iterations = 2;  // the Riccati backend does not converge: "auto" needs Ipopt
  r.starts = 3;
  PlannerConfig no_ipopt;
  no_ipopt.ipopt = false;
  no_ipopt.solver_threads = 1;
  Planner in_process(no_ipopt);
  std::shared_ptr<const ValidRequest> valid;
  ASSERT_TRUE(ValidateRequest(r, valid).ok());
  in_process.Solve(*valid);
  ASSERT_TRUE(in_process.NeedsIpopt());
  const auto hand_over = in_process.TakeHandOver();
  ASSERT_TRUE(hand_over);
  ASSERT_FALSE(hand_over->starts.empty());
  for (const auto& s : hand_over->starts) {
    EXPECT_TRUE(s.tried);
    EXPECT_EQ(s.backend, "riccati");
    EXPECT_NE(s.status, Status::kOk);
  }
  PlannerConfig one_thread;
  one_thread.solver_threads = 1;
  Planner scratch(one_thread), resumed(one_thread);
  const Plan expected = scratch.Solve(r);  // Riccati on every start, then Ipopt on each
  const Plan plan = resumed.Solve(*valid, std::nullopt, hand_over.get());
  EXPECT_EQ(plan.status, expected.status) << plan.message;
  EXPECT_EQ(plan.message, expected.message);
  EXPECT_EQ(plan.details.solver, "ipopt");
  EXPECT_EQ(plan.details.iterations, expected.details.iterations);
  EXPECT_EQ(plan.details.start_index, expected.details.start_index);
  EXPECT_EQ(plan.cost, expected.cost);
  EXPECT_EQ(plan.nominal.controls, expected.nominal.controls);
  // The Riccati starts were not solved again: only the Ipopt fallback of each.
  EXPECT_GT(resumed.solves(), 0);
  EXPECT_EQ(scratch.solves(), resumed.solves() + static_cast<long>(hand_over->starts.size()));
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

namespace tlqr {
namespace {

// The starts of a request run on the solver threads; the plan is the best feasible one with
// ties to the lowest start index, the same whatever the number of threads.
TEST(PlannerThreads, PlanDoesNotDependOnTheNumberOfSolverThreads) {
  Request r = testing::PaperRequest();
  r.solver = "riccati";
  r.starts = 12;
  std::vector<Plan> plans;
  for (int threads : {1, 2, 5}) {
    PlannerConfig c;
    c.solver_threads = threads;
    Planner planner(c);
    for (int repeat = 0; repeat < 2; ++repeat) plans.push_back(SolveAndCheck(planner, r));
    EXPECT_EQ(planner.solves(), 2 * r.starts) << threads;
  }
  ASSERT_TRUE(plans[0].ok()) << plans[0].message;
  for (const Plan& p : plans) {
    ASSERT_TRUE(p.ok()) << p.message;
    EXPECT_EQ(p.cost, plans[0].cost);
    EXPECT_EQ(p.details.start_index, plans[0].details.start_index);
    EXPECT_EQ(p.details.starts_tried, r.starts);
    EXPECT_EQ(p.details.solver, "riccati");
    EXPECT_EQ((p.nominal.states - plans[0].nominal.states).cwiseAbs().maxCoeff(), 0.0);
  }
  // The serial loop over the same guesses picks the same start: the best, ties to the lowest
  // (4 starts: all of them initial guesses, no refinement moves).
  r.starts = 4;
  Planner serial_planner;
  plans[0] = serial_planner.Solve(r);
  ASSERT_TRUE(plans[0].ok()) << plans[0].message;
  const PlanningProblem problem = BuildProblem(r);
  auto opt = MakeRiccatiOptimizer();
  double best = INFINITY;
  int best_index = -1;
  const std::vector<InitialGuess> guesses = MakeInitialGuesses(problem, r.initial_guess, r.starts);
  ASSERT_EQ(guesses.size(), 4u);
  for (int i = 0; i < static_cast<int>(guesses.size()); ++i) {
    const SolveResult s = opt->Solve(problem, guesses[i], {});
    if (s.status == Status::kOk && s.cost < best) best = s.cost, best_index = i;
  }
  EXPECT_EQ(plans[0].details.start_index, best_index);
  EXPECT_EQ(plans[0].cost, best);
}

TEST(PlannerThreads, ZeroMeansOnePerCoreAndIpoptStartsStaySerial) {
  PlannerConfig c;
  c.solver_threads = 0;
  Planner planner(c);
  Request r = testing::PaperRequest();
  r.solver = "ipopt";
  r.initial_guess = "interpolate";
  r.starts = 3;
  const Plan plan = SolveAndCheck(planner, r);
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_EQ(plan.details.solver, "ipopt");
  EXPECT_EQ(plan.details.starts_tried, 3);
  EXPECT_EQ(planner.solves(), 3);
}

}  // namespace
}  // namespace tlqr

namespace tlqr {
namespace {

// The search's rule without its time cap, so that the test does not race a clock on a
// loaded machine: the stop is by convergence (or the solve cap), never by time.
PlannerConfig Untimed(int threads = 0) {
  PlannerConfig c;
  c.default_search_ms = kMaxSearchMs;
  c.solver_threads = threads;
  return c;
}

// The reference optimum of the paper scenario from bench/start_search's reference search
// (1,000 random starts, seeds 1000..1999, plus "interpolate" and "zero", riccati backend;
// docs/benchmarks.md "Start search"): 4 of the 1,002 starts reach it. The default search
// must reach it to 1e-6 relative, and stop by convergence.
constexpr double kPaperReferenceCost = 1.0340543;

TEST(PlannerSearch, TheDefaultSearchReachesTheReferenceOptimumOfThePaperScenario) {
  EXPECT_EQ(PlannerConfig{}.default_search_ms, 50.0);  // docs/request.md
  Planner planner(Untimed());
  const Plan plan = SolveAndCheck(planner, testing::PaperRequest());
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_NEAR(plan.cost / kPaperReferenceCost - 1, 0.0, 1e-6) << plan.cost;
  EXPECT_EQ(plan.details.stop_reason, "converged");
  EXPECT_EQ(plan.details.solver, "riccati");
  EXPECT_GT(plan.details.search_ms, 0.0);
  // 12 first guesses, then rounds of 8, with 2 rotations and 7 mirrors more after each gain
  // (the car has 2 controls); it converges 4 quiet rounds after the last gain (the plan may
  // still come from a quiet round: a gain below 1e-9 relative does not count).
  const int fresh_round = 8 + 2 + 7;
  EXPECT_GE(plan.details.starts_tried, 12 + fresh_round + 3 * 8);
  EXPECT_GE(plan.details.start_index, 0);
  EXPECT_LT(plan.details.start_index, plan.details.starts_tried);
  EXPECT_EQ(planner.solves(), plan.details.starts_tried);
}

// The same request gives the same plan whatever the number of solver threads (and the
// machine's speed) when the search stops by convergence: on the paper scenario and with an
// obstacle (which adds the detour guesses).
TEST(PlannerSearch, PlanDoesNotDependOnTheNumberOfSolverThreads) {
  Request obstacle = testing::PaperRequest();
  obstacle.obstacles = {{{-1.0, 0.75}, 0.1}};
  for (const Request& r : {testing::PaperRequest(), obstacle}) {
    std::vector<Plan> plans;
    for (int threads : {1, 2, 5}) {
      Planner planner(Untimed(threads));
      for (int repeat = 0; repeat < 2; ++repeat) plans.push_back(SolveAndCheck(planner, r));
    }
    for (const Plan& p : plans) {
      ASSERT_TRUE(p.ok()) << p.message;
      EXPECT_EQ(p.details.stop_reason, "converged");
      EXPECT_EQ(p.cost, plans[0].cost);
      EXPECT_EQ(p.details.start_index, plans[0].details.start_index);
      EXPECT_EQ(p.details.starts_tried, plans[0].details.starts_tried);
      EXPECT_EQ((p.nominal.states - plans[0].nominal.states).cwiseAbs().maxCoeff(), 0.0);
    }
  }
}

// Two scenarios of bench/start_search where one move of the search is the way to the
// reference optimum (docs/benchmarks.md "Start search": 1,000 random starts, seeds 1000..1999,
// plus "interpolate" and "zero"). Without the mirror moves the U-turn search converges at
// 2.9597013, 4.0e-4 above, reversing for most of the way; the reference plans drive forward
// throughout. Without rotations the K = 40 search converges at 2.0242419, 1.9e-3 above.
Request UTurn() {
  Request r = testing::PaperRequest();
  r.start = {0, 0, 0};
  r.goal = {0, 0.3, M_PI};
  r.horizon = 30;
  r.dt = 0.5;
  r.bounds.x_min = Numbers{-0.5, -0.2, -INFINITY};
  r.bounds.x_max = Numbers{1.0, 0.5, INFINITY};
  return r;
}
constexpr double kUTurnReferenceCost = 2.9585096, kK40ReferenceCost = 2.0204576;

TEST(PlannerSearch, MirrorMovesFindTheForwardUTurn) {
  PlannerConfig with = Untimed(2), without = Untimed(2);
  without.search_mirrors = false;
  Planner planner(with), other(without);
  const Plan plan = SolveAndCheck(planner, UTurn());
  const Plan stuck = SolveAndCheck(other, UTurn());
  ASSERT_TRUE(plan.ok() && stuck.ok()) << plan.message << stuck.message;
  EXPECT_EQ(plan.details.stop_reason, "converged");
  EXPECT_LE(plan.cost, kUTurnReferenceCost * (1 + 1e-6));
  EXPECT_GT(stuck.cost, kUTurnReferenceCost * (1 + 1e-4));
  auto reversing = [](const Plan& p) {
    int n = 0;
    for (int t = 0; t < p.nominal.controls.cols(); ++t) n += p.nominal.controls(0, t) < -0.01;
    return n;
  };
  EXPECT_EQ(reversing(plan), 0) << "forward throughout";
  EXPECT_GT(reversing(stuck), 20) << "reversing for most of its 30 steps";
}

TEST(PlannerSearch, RotationsFindTheK40Optimum) {
  Request r = testing::PaperRequest();
  r.horizon = 40;
  r.dt = 0.35;
  PlannerConfig with = Untimed(2), without = Untimed(2);
  without.search_rotations = 0;
  Planner planner(with), other(without);
  const Plan plan = SolveAndCheck(planner, r);
  const Plan stuck = SolveAndCheck(other, r);
  ASSERT_TRUE(plan.ok() && stuck.ok()) << plan.message << stuck.message;
  EXPECT_EQ(plan.details.stop_reason, "converged");
  EXPECT_NEAR(plan.cost / kK40ReferenceCost - 1, 0.0, 1e-6) << plan.cost;
  EXPECT_GT(stuck.cost, kK40ReferenceCost * (1 + 1e-3));
}

// `starts: N` is exactly N solves (max(N, 4) with "auto"), however long the search would go.
TEST(PlannerSearch, StartsRunsExactlyThatManySolves) {
  Planner planner(Untimed(2));
  Request r = testing::PaperRequest();
  r.solver = "riccati";
  long before = planner.solves();
  for (auto [guess, starts, solves] : {std::tuple{"auto", 2, 4}, std::tuple{"auto", 7, 7},
                                       std::tuple{"auto", 32, 32}, std::tuple{"random", 7, 7},
                                       std::tuple{"zero", 1, 1}}) {
    r.initial_guess = guess;
    r.starts = starts;
    const Plan plan = SolveAndCheck(planner, r);
    ASSERT_TRUE(plan.ok()) << plan.message;
    EXPECT_EQ(plan.details.starts_tried, solves) << guess << " " << starts;
    EXPECT_EQ(planner.solves() - before, solves) << guess << " " << starts;
    EXPECT_EQ(plan.details.stop_reason, "starts");
    before = planner.solves();
  }
  // A warm start is one solve, no search (a replan).
  r.initial_guess = "auto";
  r.starts = 1;
  const Plan first = planner.Solve(r);
  ASSERT_TRUE(first.ok());
  r.warm_start = WarmStart{};
  for (int t = 0; t <= r.horizon; ++t) {
    r.warm_start->states.emplace_back(first.nominal.states.col(t).data(), first.nominal.states.col(t).data() + 3);
  }
  for (int t = 0; t < r.horizon; ++t) {
    r.warm_start->controls.emplace_back(first.nominal.controls.col(t).data(), first.nominal.controls.col(t).data() + 2);
  }
  before = planner.solves();
  const Plan warm = SolveAndCheck(planner, r);
  ASSERT_TRUE(warm.ok()) << warm.message;
  EXPECT_EQ(planner.solves() - before, 1);
  EXPECT_EQ(warm.details.stop_reason, "starts");
}

// A budget shorter than one solve: the first solve runs (always), the rest of the first
// batch is skipped, and the plan says the budget stopped it. A request deadline that short
// stops even the first solve, and the plan says so.
TEST(PlannerSearch, ABudgetOrDeadlineStopIsReported) {
  PlannerConfig one_thread;
  one_thread.solver_threads = 1;  // solve 1 starts after solve 0 ended: > 1 us later
  Planner planner(one_thread);
  Request r = testing::PaperRequest();
  r.search_ms = 1e-3;
  const Plan plan = SolveAndCheck(planner, r);
  ASSERT_TRUE(plan.ok()) << plan.message;
  EXPECT_EQ(plan.details.stop_reason, "budget");
  EXPECT_EQ(plan.details.starts_tried, 1);
  EXPECT_EQ(plan.details.start_index, 0);
  EXPECT_EQ(planner.solves(), 1);
  // With `starts`, search_ms bounds those solves too.
  r.starts = 8;
  const Plan starts = SolveAndCheck(planner, r);
  EXPECT_EQ(starts.details.stop_reason, "budget");
  EXPECT_EQ(starts.details.starts_tried, 1);
  r.starts = 1;
  r.search_ms.reset();
  r.deadline_ms = 1e-3;
  const Plan late = planner.Solve(r);
  EXPECT_EQ(late.status, Status::kTimeout) << late.message;
  EXPECT_EQ(late.details.stop_reason, "deadline");
}

TEST(PlannerSearch, AnOutOfRangeSearchMsIsAnInvalidRequestNamingTheField) {
  Planner planner;
  for (double bad : {0.0, -1.0, 1e6, std::nan("")}) {
    Request r = testing::PaperRequest();
    r.search_ms = bad;
    const Plan plan = planner.Solve(r);
    EXPECT_EQ(plan.status, Status::kInvalidRequest) << bad;
    EXPECT_EQ(plan.message.rfind("search_ms: ", 0), 0u) << plan.message;
  }
  EXPECT_EQ(planner.solves(), 0);
}

}  // namespace
}  // namespace tlqr
