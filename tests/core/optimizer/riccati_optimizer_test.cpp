// The riccati backend against truths that do not come from it: the reference numbers of
// docs/problem.md, a dense KKT solve of a linear-quadratic problem, re-simulated dynamics and
// bounds, and the Ipopt backend from the same initial guess.
// GCC pairs the replaced operator new / delete below with malloc / free and warns.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/optimizer/riccati_ipm.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "plan_checks.hpp"
#include "tlqr/scenarios/scenarios.hpp"

// Counts heap allocations so that a test can check the solver's iterations allocate nothing.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace tlqr {
namespace {

Plan AsPlan(const SolveResult& s) {
  Plan p;
  p.status = s.status;
  p.nominal = s.traj;
  p.cost = s.cost;
  return p;
}

class RiccatiBackend : public ::testing::Test {
 protected:
  SolveResult Solve(const Request& r, const std::string& guess = "zero", SolveOptions o = {}) {
    problem_ = BuildProblem(r);
    guess_ = MakeGuess(problem_, guess);
    return riccati_->Solve(problem_, guess_, o);
  }
  // Every returned trajectory: re-simulated dynamics to 1e-8, bounds, obstacles, cost.
  void ExpectConsistent(const SolveResult& r) {
    testing::ExpectPlanConsistent(problem_, AsPlan(r), 1e-8, false);
    ASSERT_EQ(r.multipliers.rows(), problem_.nx());
    ASSERT_EQ(r.multipliers.cols(), problem_.K);
    EXPECT_TRUE(r.multipliers.allFinite());
    EXPECT_GE(r.solve_time_ms, 0.0);
  }
  std::unique_ptr<TrajectoryOptimizer> riccati_ = MakeRiccatiOptimizer();
  PlanningProblem problem_;
  InitialGuess guess_;
};

TEST_F(RiccatiBackend, PaperScenarioFromZeroControlsReachesTheReferenceCost) {
  const SolveResult r = Solve(testing::PaperRequest(), "zero");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  EXPECT_NEAR(r.cost, testing::kPaperZeroGuessCost, 1e-6);
  EXPECT_TRUE(r.message.empty());
  EXPECT_EQ(r.raw_message, "Solve_Succeeded");
  EXPECT_GT(r.iterations, 5);
  EXPECT_LT(r.iterations, 60);
  ExpectConsistent(r);
}

// min sum (x-xg)'Q(x-xg) + u'Ru + terminal, x' = A x + B u: the KKT system
// [H C'; C 0] (z, lam) = (-g, b) over z = (u_0..u_{K-1}, x_1..x_K), solved densely.
struct DenseLqr {
  Eigen::MatrixXd states, controls, lam;
};
DenseLqr SolveDenseLqr(const PlanningProblem& p, const Eigen::MatrixXd& A,
                       const Eigen::MatrixXd& B) {
  const int K = p.K, nx = p.nx(), nu = p.nu(), n = K * (nx + nu), m = K * nx;
  auto U = [&](int t) { return t * nu; };
  auto X = [&](int t) { return K * nu + (t - 1) * nx; };  // t = 1..K
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + m, n + m);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + m);
  for (int t = 0; t < K; ++t) {
    kkt.block(U(t), U(t), nu, nu) = 2 * p.R;
    const Eigen::MatrixXd& W = t + 1 == K ? p.Qf : p.Q;
    kkt.block(X(t + 1), X(t + 1), nx, nx) = 2 * W;
    rhs.segment(X(t + 1), nx) = 2 * W * p.xg;
    const int row = n + t * nx;  // x_{t+1} - A x_t - B u_t = 0
    kkt.block(row, X(t + 1), nx, nx) = Eigen::MatrixXd::Identity(nx, nx);
    kkt.block(row, U(t), nx, nu) = -B;
    if (t > 0) kkt.block(row, X(t), nx, nx) = -A;
    else rhs.segment(row, nx) = A * p.x0;
  }
  kkt.bottomLeftCorner(m, n) = kkt.block(n, 0, m, n);
  kkt.topRightCorner(n, m) = kkt.block(n, 0, m, n).transpose();
  kkt.bottomRightCorner(m, m).setZero();
  const Eigen::VectorXd sol = kkt.fullPivLu().solve(rhs);
  DenseLqr d{Eigen::MatrixXd(nx, K + 1), Eigen::MatrixXd(nu, K), Eigen::MatrixXd(nx, K)};
  d.states.col(0) = p.x0;
  for (int t = 0; t < K; ++t) {
    d.controls.col(t) = sol.segment(U(t), nu);
    d.states.col(t + 1) = sol.segment(X(t + 1), nx);
    d.lam.col(t) = sol.segment(n + t * nx, nx);
  }
  return d;
}

TEST_F(RiccatiBackend, LinearDoubleIntegratorEqualsTheDenseKktSolution) {
  Request req;
  req.model = "double_integrator_2d";
  req.start = {0.0, 0.0, 0.2, -0.1};
  req.goal = {1.0, 0.5, 0.0, 0.0};
  req.horizon = 15;
  req.dt = 0.5;
  req.weights.Q = Numbers{0.5, 0.5, 0.1, 0.1};
  req.bounds.u_min = Numbers{-50.0, -50.0};  // never active
  req.bounds.u_max = Numbers{50.0, 50.0};
  const SolveResult r = Solve(req, "zero");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ExpectConsistent(r);
  // docs/models.md (double_integrator_2d): p' = p + dt v, v' = v + dt a.
  const double dt = 0.5;
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(4, 4), B = Eigen::MatrixXd::Zero(4, 2);
  A(0, 2) = A(1, 3) = dt;
  B(2, 0) = B(3, 1) = dt;
  const DenseLqr d = SolveDenseLqr(problem_, A, B);
  EXPECT_LT((r.traj.states - d.states).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((r.traj.controls - d.controls).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_LT((r.multipliers - d.lam).cwiseAbs().maxCoeff(), 1e-6 * (1 + d.lam.cwiseAbs().maxCoeff()));
}

TEST_F(RiccatiBackend, TerminalEqualityIsMet) {
  Request req = testing::PaperRequest();
  req.terminal_equality = true;
  for (const char* guess : {"zero", "interpolate"}) {
    const SolveResult r = Solve(req, guess);
    ASSERT_EQ(r.status, Status::kOk) << guess << ": " << r.message;
    ExpectConsistent(r);
    EXPECT_LT((r.traj.states.col(req.horizon) - problem_.xg).norm(), 1e-8) << guess;
  }
}

TEST_F(RiccatiBackend, ObstaclesAreAvoidedFromAGuessThroughThem) {
  Request req = testing::PaperRequest();
  req.obstacles = {{{-1.0, 0.75}, 0.1}, {{-0.7, 0.95}, 0.08}};
  req.obstacle_margin = 0.02;
  // The interpolated guess runs straight through both obstacles.
  const SolveResult r = Solve(req, "interpolate");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ExpectConsistent(r);
  EXPECT_GT(Violation(problem_, guess_.traj).obstacles, 0.05);
}

TEST_F(RiccatiBackend, StateBoundsHold) {
  Request req = testing::PaperRequest();
  req.bounds.x_max = Numbers{10, 0.8, 10};
  const SolveResult r = Solve(req, "interpolate");
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ExpectConsistent(r);
  EXPECT_LE(r.traj.states.row(1).maxCoeff(), 0.8 + 1e-8);
}

TEST_F(RiccatiBackend, UnreachableTerminalEqualityIsInfeasible) {
  Request req = testing::PaperRequest();
  req.goal = {98.5, 0.5, 0.0};  // 100 m away; at most 0.6 * 0.7 * 5 = 2.1 m reachable
  req.horizon = 5;
  req.terminal_equality = true;
  for (const char* guess : {"zero", "interpolate"}) {
    const SolveResult r = Solve(req, guess);
    EXPECT_EQ(r.status, Status::kInfeasible) << guess << ": " << r.raw_message;
    EXPECT_EQ(r.raw_message, "Infeasible_Problem_Detected");
    EXPECT_NE(r.message.find("terminal_equality"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("horizon"), std::string::npos) << r.message;
  }
}

TEST_F(RiccatiBackend, DeadlineInThePastTimesOut) {
  SolveOptions o;
  o.deadline = Clock::now() - std::chrono::milliseconds(1);
  const SolveResult r = Solve(testing::PaperRequest(), "interpolate", o);
  EXPECT_EQ(r.status, Status::kTimeout);
  EXPECT_NE(r.message.find("deadline_ms"), std::string::npos) << r.message;
  EXPECT_EQ(r.traj.states.cols(), 21);
}

TEST_F(RiccatiBackend, MaxIterationsIsReported) {
  SolveOptions o;
  o.max_iterations = 3;
  const SolveResult r = Solve(testing::PaperRequest(), "zero", o);
  EXPECT_EQ(r.status, Status::kMaxIterations);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_NE(r.message.find("max_iterations"), std::string::npos) << r.message;
}

TEST_F(RiccatiBackend, NonFiniteGuessIsAnInternalErrorWithAMessage) {
  problem_ = BuildProblem(testing::PaperRequest());
  InitialGuess g = MakeGuess(problem_, "zero");
  g.traj.states(0, 5) = std::nan("");
  const SolveResult r = riccati_->Solve(problem_, g, {});
  EXPECT_EQ(r.status, Status::kInternalError);
  EXPECT_NE(r.message.find("non-finite"), std::string::npos) << r.message;
}

// One receding-horizon step: start from x_1, guess = the optimum shifted by one step (last
// control zero, last state re-simulated), multipliers shifted, the last one repeated.
InitialGuess Shifted(const PlanningProblem& p, const SolveResult& r) {
  const int K = p.K;
  InitialGuess g;
  g.traj.controls.resize(p.nu(), K);
  g.traj.controls.leftCols(K - 1) = r.traj.controls.rightCols(K - 1);
  g.traj.controls.col(K - 1).setZero();  // stop: the car and unicycle stay put
  g.traj.states.resize(p.nx(), K + 1);
  g.traj.states.leftCols(K) = r.traj.states.rightCols(K);
  Eigen::VectorXd next(p.nx());
  p.model->Step(p.dt, g.traj.states.col(K - 1), g.traj.controls.col(K - 1), next);
  g.traj.states.col(K) = next;
  Eigen::MatrixXd lam(p.nx(), K);
  lam.leftCols(K - 1) = r.multipliers.rightCols(K - 1);
  lam.col(K - 1) = r.multipliers.col(K - 1);
  g.multipliers = lam;
  return g;
}

TEST_F(RiccatiBackend, WarmStartAfterAOneStepShiftConvergesInAFewIterations) {
  const SolveResult first = Solve(testing::PaperRequest(), "zero");
  ASSERT_EQ(first.status, Status::kOk);
  Request next = testing::PaperRequest();
  next.start = {first.traj.states(0, 1), first.traj.states(1, 1), first.traj.states(2, 1)};
  problem_ = BuildProblem(next);
  const InitialGuess warm = Shifted(problem_, first);
  const SolveResult r = riccati_->Solve(problem_, warm, {});
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  ExpectConsistent(r);
  EXPECT_LE(r.iterations, 8);
  // The same local optimum as a cold solve from the shifted primal guess alone.
  InitialGuess cold = warm;
  cold.multipliers.reset();
  const SolveResult c = riccati_->Solve(problem_, cold, {});
  ASSERT_EQ(c.status, Status::kOk);
  EXPECT_NEAR(r.cost, c.cost, 1e-7 * c.cost);
  EXPECT_LT(r.iterations, c.iterations);
}

TEST_F(RiccatiBackend, IterationsDoNotAllocate) {
  // Once the workspaces are sized, a solve allocates only its result, however many
  // iterations it takes.
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const InitialGuess zero = MakeGuess(p, "zero"), line = MakeGuess(p, "interpolate");
  riccati_->Solve(p, zero, {});
  long before = g_allocations.load();
  const SolveResult a = riccati_->Solve(p, zero, {});
  const long allocs_a = g_allocations.load() - before;
  before = g_allocations.load();
  const SolveResult b = riccati_->Solve(p, line, {});
  const long allocs_b = g_allocations.load() - before;
  ASSERT_EQ(a.status, Status::kOk);
  ASSERT_EQ(b.status, Status::kOk);
  ASSERT_NE(a.iterations, b.iterations);
  EXPECT_EQ(allocs_a, allocs_b);
  EXPECT_LE(allocs_a, 8);
}

TEST_F(RiccatiBackend, DynamicSizeStagesMatchTheFixedSizeOnes) {
  // Models of other shapes run on dynamic-size stages; same arithmetic, same result.
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const InitialGuess g = MakeGuess(p, "zero");
  internal::RiccatiIpm<Eigen::Dynamic, Eigen::Dynamic> dynamic;
  const SolveResult d = dynamic.Solve(p, g, {});
  const SolveResult f = riccati_->Solve(p, g, {});
  ASSERT_EQ(d.status, Status::kOk) << d.message;
  EXPECT_EQ(d.iterations, f.iterations);
  EXPECT_NEAR(d.cost, f.cost, 1e-12);
  EXPECT_LT((d.traj.states - f.traj.states).cwiseAbs().maxCoeff(), 1e-10);
}

// Both backends from the same initial guess reach the same local optimum.
struct CrossCase {
  const char* name;
  Request request;
  const char* guess;
};

Request WithHorizon(int K) {
  Request r = testing::PaperRequest();
  r.horizon = K;
  r.dt = 14.0 / K;  // the paper's 14 s
  return r;
}

std::vector<CrossCase> CrossCases() {
  std::vector<CrossCase> cases;
  cases.push_back({"paper_zero", testing::PaperRequest(), "zero"});
  cases.push_back({"paper_interpolate", testing::PaperRequest(), "interpolate"});
  Request obs = testing::PaperRequest();
  obs.obstacles = {{{-1.0, 0.75}, 0.1}, {{-0.7, 0.95}, 0.08}};
  obs.obstacle_margin = 0.02;
  cases.push_back({"obstacles", obs, "interpolate"});
  Request xb = testing::PaperRequest();
  xb.bounds.x_max = Numbers{10, 0.8, 10};
  cases.push_back({"state_bounds", xb, "interpolate"});
  Request uni = testing::PaperRequest();
  uni.model = "unicycle";
  cases.push_back({"unicycle", uni, "zero"});
  Request di;
  di.model = "double_integrator_2d";
  di.start = {0.0, 0.0, 0.0, 0.0};
  di.goal = {1.0, 0.5, 0.0, 0.0};
  di.horizon = 20;
  cases.push_back({"double_integrator", di, "zero"});
  cases.push_back({"paper_K50", WithHorizon(50), "interpolate"});
  cases.push_back({"paper_K100", WithHorizon(100), "interpolate"});
  // Terminal equality: x_K is fixed (Ipopt makes it a parameter), the Riccati backend keeps
  // it with a multiplier in a Schur complement whose inertia counts with the Quu_t.
  Request term = testing::PaperRequest();
  term.terminal_equality = true;
  cases.push_back({"terminal", term, "interpolate"});
  // From zero controls the car cannot move sideways: the Jacobian is rank deficient at the
  // start and Ipopt regularizes every constraint row (delta_c), as the backend does.
  cases.push_back({"terminal_zero", term, "zero"});
  Request term_k50_zero = WithHorizon(50);
  term_k50_zero.terminal_equality = true;
  cases.push_back({"terminal_K50_zero", term_k50_zero, "zero"});
  Request term_obs = obs;
  term_obs.terminal_equality = true;
  cases.push_back({"terminal_obstacles", term_obs, "interpolate"});
  Request term_uni = uni;
  term_uni.terminal_equality = true;
  cases.push_back({"terminal_unicycle", term_uni, "interpolate"});
  Request term_di = di;
  term_di.terminal_equality = true;
  cases.push_back({"terminal_double_integrator", term_di, "zero"});
  Request term_k50 = WithHorizon(50);
  term_k50.terminal_equality = true;
  cases.push_back({"terminal_K50", term_k50, "interpolate"});
  // A heading goal far from the start with a running weight on it: the circular term's
  // gradient and (beyond a quarter turn negative) curvature in both backends
  // (docs/problem.md "Angle states"), and the plain one.
  Request heading = testing::PaperRequest();
  heading.goal[2] = 2.8;
  heading.weights.Q = Numbers{0.0, 0.0, 1.0};
  heading.angle_error = "circular";
  cases.push_back({"heading_circular", heading, "interpolate"});
  cases.push_back({"heading_circular_zero", heading, "zero"});
  Request heading_plain = heading;
  heading_plain.angle_error = "plain";
  cases.push_back({"heading_plain", heading_plain, "interpolate"});
  Request heading_term = heading;
  heading_term.goal[2] = 0.5 + 2 * M_PI;  // reached as 0.5, the representative nearest 0
  heading_term.horizon = 30;
  heading_term.terminal_equality = true;
  cases.push_back({"heading_circular_terminal", heading_term, "interpolate"});
  return cases;
}

class BackendsAgree : public ::testing::TestWithParam<CrossCase> {};

TEST_P(BackendsAgree, SameCostAndTrajectoryFromTheSameGuess) {
  const CrossCase& c = GetParam();
  const PlanningProblem p = BuildProblem(c.request);
  const InitialGuess g = MakeGuess(p, c.guess);
  const SolveResult ip = MakeIpoptOptimizer()->Solve(p, g, {});
  const SolveResult rc = MakeRiccatiOptimizer()->Solve(p, g, {});
  ASSERT_EQ(ip.status, Status::kOk) << ip.message;
  ASSERT_EQ(rc.status, Status::kOk) << rc.message;
  EXPECT_NEAR(rc.cost, ip.cost, 1e-6 * std::abs(ip.cost));
  EXPECT_LT((rc.traj.states - ip.traj.states).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_LT((rc.traj.controls - ip.traj.controls).cwiseAbs().maxCoeff(), 1e-5);
  testing::ExpectPlanConsistent(p, AsPlan(rc), 1e-8, false);
  if (p.terminal_equality) {
    EXPECT_LT((rc.traj.states.col(p.K) - p.xg).cwiseAbs().maxCoeff(), 1e-8);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BackendsAgree, ::testing::ValuesIn(CrossCases()),
                         [](const auto& test) { return std::string(test.param.name); });

}  // namespace
}  // namespace tlqr
