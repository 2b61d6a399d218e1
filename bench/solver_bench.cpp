// Benchmark of the trajectory-optimizer backends, both in the same run: the car
// from the paper's start and goal with dt = 14 / K (the paper's 14 s), all-zero controls as
// the initial guess. Prints one table: cold solve (median over repeats) and iterations,
// warm re-solve after a one-step shift, TV-LQR gain computation, and the peak RSS.
//
//   solver_bench [--quick]     (--quick: K <= 200, fewer repeats)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tlqr/lqr/tvlqr.hpp"
#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/problem/problem.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/runtime/heap.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace {

using tlqr::Clock;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

tlqr::PlanningProblem CarProblem(int K, const std::vector<double>& start) {
  tlqr::Request r;
  r.model = "car";
  r.start = start;
  r.goal = {-0.5, 1.0, 0.0};
  r.horizon = K;
  r.dt = 14.0 / K;
  return tlqr::BuildProblem(r);
}

// The optimum shifted by one step: x_1 becomes the start, the last control is zero (the
// car stays put), multipliers shifted with the last one repeated.
tlqr::InitialGuess Shifted(const tlqr::PlanningProblem& p, const tlqr::SolveResult& r) {
  const int K = p.K;
  tlqr::InitialGuess g;
  g.traj.controls = Eigen::MatrixXd::Zero(p.nu(), K);
  g.traj.controls.leftCols(K - 1) = r.traj.controls.rightCols(K - 1);
  g.traj.states.resize(p.nx(), K + 1);
  g.traj.states.leftCols(K) = r.traj.states.rightCols(K);
  g.traj.states.col(K) = r.traj.states.col(K);
  Eigen::MatrixXd lam(p.nx(), K);
  lam.leftCols(K - 1) = r.multipliers.rightCols(K - 1);
  lam.col(K - 1) = r.multipliers.col(K - 1);
  g.multipliers = lam;
  return g;
}

struct Row {
  double cold_ms = 0, warm_ms = 0, cost = 0;
  int iterations = 0, warm_iterations = 0;
  bool ok = false, warm_ok = false;
};

Row Measure(tlqr::TrajectoryOptimizer& opt, int K, int repeats) {
  const tlqr::PlanningProblem p = CarProblem(K, {-1.5, 0.5, 0.0});
  const tlqr::InitialGuess zero = tlqr::MakeGuess(p, "zero");
  Row row;
  std::vector<double> cold, warm;
  tlqr::SolveResult r;
  for (int i = 0; i < repeats; ++i) {
    r = opt.Solve(p, zero, {});
    cold.push_back(r.solve_time_ms);
  }
  row.cold_ms = Median(cold), row.iterations = r.iterations, row.cost = r.cost;
  row.ok = r.status == tlqr::Status::kOk;
  const auto x1 = r.traj.states.col(1);
  const tlqr::PlanningProblem next = CarProblem(K, {x1(0), x1(1), x1(2)});
  const tlqr::InitialGuess shifted = Shifted(next, r);
  tlqr::SolveResult w;
  for (int i = 0; i < repeats; ++i) {
    w = opt.Solve(next, shifted, {});
    warm.push_back(w.solve_time_ms);
  }
  row.warm_ms = Median(warm), row.warm_iterations = w.iterations;
  row.warm_ok = w.status == tlqr::Status::kOk;
  return row;
}

double GainsMs(int K, int repeats) {
  const tlqr::PlanningProblem p = CarProblem(K, {-1.5, 0.5, 0.0});
  tlqr::Trajectory nominal;
  nominal.controls = Eigen::MatrixXd::Constant(p.nu(), K, 0.3);
  nominal.states = tlqr::Rollout(p, nominal.controls);
  const tlqr::Linearization lin = tlqr::Linearize(*p.model, p.dt, nominal);
  tlqr::GainSchedule gains;
  tlqr::ComputeGainsInto(lin, p.Wx, p.Wu, p.Wx, gains);
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = Clock::now();
    tlqr::ComputeGainsInto(lin, p.Wx, p.Wu, p.Wx, gains);
    t.push_back(Ms(Clock::now() - t0));
  }
  return Median(t);
}

}  // namespace

int main(int argc, char** argv) {
  tlqr::runtime::KeepFreedMemory();  // the programs' heap policy (runtime/heap.hpp)
  const bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  std::vector<int> horizons = {20, 50, 100, 200, 500, 1000};
  if (quick) horizons = {20, 50, 100, 200};
  auto riccati = tlqr::MakeRiccatiOptimizer();
  auto ipopt = tlqr::MakeIpoptOptimizer();
  std::printf("car, paper start/goal, dt = 14/K, zero-control guess; times are medians (ms)\n");
  std::printf("%5s | %9s %5s %8s %5s | %9s %5s %8s %5s | %12s %12s | %9s\n", "K",
              "riccati", "iter", "warm", "iter", "ipopt", "iter", "warm", "iter", "J riccati",
              "J ipopt", "gains");
  for (int K : horizons) {
    const int rr = std::max(quick ? 5 : 15, (quick ? 200 : 2000) / K);
    const int ri = std::max(3, (quick ? 20 : 100) / K);
    const Row a = Measure(*riccati, K, rr);
    const Row b = Measure(*ipopt, K, ri);
    const double g = GainsMs(K, std::max(5, 20000 / K));
    std::printf("%5d | %9.4f %5d %8.4f %5d | %9.3f %5d %8.3f %5d | %12.8f %12.8f | %9.5f%s\n", K,
                a.cold_ms, a.iterations, a.warm_ms, a.warm_iterations, b.cold_ms, b.iterations,
                b.warm_ms, b.warm_iterations, a.cost, b.cost, g,
                (a.ok && b.ok && a.warm_ok && b.warm_ok) ? "" : "  (a solve did not return ok)");
  }
  // 32 starts of the paper scenario on the riccati backend through the planner:
  // "auto" guesses, the starts spread over the solver threads (the caller included).
  for (int threads : {1, 0}) {
    tlqr::PlannerConfig config;
    config.solver_threads = threads;
    tlqr::Planner planner(config);
    tlqr::Request r = tlqr::testing::PaperRequest();
    r.solver = "riccati";
    r.starts = 32;
    std::vector<double> t;
    tlqr::Plan plan;
    for (int i = 0; i < (quick ? 5 : 21); ++i) {
      plan = planner.Solve(r);
      t.push_back(plan.details.solve_time_ms);
    }
    std::printf("paper scenario, 32 starts (riccati, planner, solver_threads %d = %d threads): "
                "%.3f ms median, best J %.7f from start %d (%s)\n",
                threads, threads > 0 ? threads : tlqr::internal::SolverThreadsFor(0), Median(t),
                plan.cost, plan.details.start_index, plan.ok() ? "ok" : plan.message.c_str());
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak RSS: %.1f MB\n", ru.ru_maxrss / 1024.0);
  return 0;
}
