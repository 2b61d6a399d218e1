// Benchmark of the trajectory-optimizer backends, both in the same run: the car
// from the paper's start and goal with dt = 14 / K (the paper's 14 s), all-zero controls as
// the initial guess. Prints one table: cold solve (median over repeats) and iterations,
// warm re-solve after a one-step shift, TV-LQR gain computation, and the peak RSS.
//
// Then the models (docs/models.md): the library's car (automatic derivatives) against the car
// with hand-written derivatives (bench/reference_car_models.hpp), solve by solve interleaved,
// and the vehicles on an obstacle course, at K = 20 and 1000.
//
//   solver_bench [--quick]     (--quick: K <= 200, fewer repeats)
//   solver_bench --models      (only the models' rows)
//   solver_bench --derivatives (only the models' derivatives per call)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "tlqr/expr/expression_model.hpp"
#include "tlqr/lqr/tvlqr.hpp"
#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/problem/problem.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/runtime/heap.hpp"
#include "reference_car_models.hpp"
#include "tlqr/scenarios/rng.hpp"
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

// Nanoseconds per DerivativesRaw call (A, B and the weighted second derivatives of one
// stage, what the riccati backend evaluates per stage and iteration), median of runs.
double DerivativeNs(const tlqr::Model& m) {
  tlqr::testing::Rng rng(3);
  constexpr int kPoints = 64, kCalls = 20000;
  std::vector<Eigen::VectorXd> x, u, lam;
  for (int i = 0; i < kPoints; ++i) {
    x.push_back(rng.Vector(m.nx())), u.push_back(0.5 * rng.Vector(m.nu())), lam.push_back(rng.Vector(m.nx()));
  }
  const int n = m.nx() + m.nu();
  std::vector<double> A(m.nx() * m.nx()), B(m.nx() * m.nu()), H(n * n), t;
  double sink = 0;
  for (int rep = 0; rep < 7; ++rep) {
    const auto t0 = Clock::now();
    for (int c = 0; c < kCalls; ++c) {
      const int i = c % kPoints;
      m.DerivativesRaw(0.7, x[i].data(), u[i].data(), lam[i].data(), A.data(), B.data(), H.data());
      sink += H[0];
    }
    t.push_back(Ms(Clock::now() - t0) * 1e6 / kCalls);
  }
  if (sink == 12345.678) std::printf(" ");
  return Median(t);
}

// The car from the paper's start and goal (dt = 14 / K) with the hand-written and the
// automatically differentiated derivatives, solve by solve interleaved (same moments of
// load), on one backend: median solve times, iterations, costs.
void CarRows(tlqr::TrajectoryOptimizer& opt, int K, int repeats) {
  tlqr::PlanningProblem hand = CarProblem(K, {-1.5, 0.5, 0.0});
  hand.model = std::make_shared<tlqr::bench::HandCarModel>(0.5);
  tlqr::PlanningProblem ad = CarProblem(K, {-1.5, 0.5, 0.0});  // the library's car
  const tlqr::InitialGuess zero = tlqr::MakeGuess(ad, "zero");
  std::vector<double> th, ta;
  tlqr::SolveResult rh, ra;
  for (int i = 0; i < repeats; ++i) {
    rh = opt.Solve(hand, zero, {});
    th.push_back(rh.solve_time_ms);
    ra = opt.Solve(ad, zero, {});
    ta.push_back(ra.solve_time_ms);
  }
  std::printf("%-8s %5d | hand %10.4f ms %4d it | AD %10.4f ms %4d it | AD/hand %5.2f | J %.10f %.10f%s\n",
              std::string(opt.name()).c_str(), K, Median(th), rh.iterations, Median(ta), ra.iterations,
              Median(ta) / Median(th), rh.cost, ra.cost,
              rh.status == tlqr::Status::kOk && ra.status == tlqr::Status::kOk ? "" : "  (not ok)");
}

// A model on the obstacle course of the vehicle tests (3 m ahead, two staggered obstacles,
// 16 s, dt = 16 / K), from the "interpolate" guess.
void VehicleRow(tlqr::TrajectoryOptimizer& opt, const char* model, int nx, const char* integrator,
                int K, int repeats) {
  tlqr::Request r;
  r.model = model;
  r.start.assign(nx, 0.0);
  r.goal.assign(nx, 0.0);
  r.goal[0] = 3.0;
  r.horizon = K;
  r.dt = 16.0 / K;
  r.obstacles = {{{1.0, 0.25}, 0.3}, {{2.0, -0.35}, 0.3}};
  r.obstacle_margin = 0.05;
  r.integrator = integrator;
  const tlqr::PlanningProblem p = tlqr::BuildProblem(r);
  const tlqr::InitialGuess guess = tlqr::MakeGuess(p, "interpolate");
  std::vector<double> t;
  tlqr::SolveResult res;
  for (int i = 0; i < repeats; ++i) {
    res = opt.Solve(p, guess, {});
    t.push_back(res.solve_time_ms);
  }
  std::printf("%-8s %-12s %-5s %5d | %10.4f ms %4d it | J %.8f%s\n", std::string(opt.name()).c_str(),
              model, integrator, K, Median(t), res.iterations, res.cost,
              res.status == tlqr::Status::kOk ? "" : "  (not ok)");
}

// DerivativesRaw per call: the car hand-written, automatic (dual.hpp) and with nested Eigen
// AutoDiffScalar (the former template), interleaved; then every model with both integrators.
void DerivativeRows() {
  const tlqr::bench::HandCarModel hand(0.5);
  const auto ad = tlqr::MakeModel("car");  // the library's car
  const tlqr::bench::EigenAdCarModel eigen_ad(0.5);
  const auto ad_rk4 = tlqr::MakeModel("car", {}, tlqr::Integrator::kRk4);
  for (int rep = 0; rep < 3; ++rep) {  // interleaved
    const double h = DerivativeNs(hand), a = DerivativeNs(*ad), e = DerivativeNs(eigen_ad);
    const double a4 = DerivativeNs(*ad_rk4);
    std::printf("car DerivativesRaw per call: hand %.1f ns, AD %.1f ns (%.2fx), Eigen AutoDiffScalar %.1f ns "
                "(%.2fx), AD rk4 %.1f ns\n", h, a, a / h, e, e / h, a4);
  }
  for (const char* name : {"unicycle", "double_integrator_2d", "bicycle", "diff_drive", "car_trailer"}) {
    std::printf("%s DerivativesRaw per call: euler %.1f ns, rk4 %.1f ns\n", name,
                DerivativeNs(*tlqr::MakeModel(name)),
                DerivativeNs(*tlqr::MakeModel(name, {}, tlqr::Integrator::kRk4)));
  }
}

void ModelRows(bool quick) {
  auto riccati = tlqr::MakeRiccatiOptimizer();
  auto ipopt = tlqr::MakeIpoptOptimizer();
  DerivativeRows();
  std::printf("car, paper start/goal, dt = 14/K, zero guess; hand-written vs automatic derivatives\n");
  for (int K : {20, 100, 1000}) {
    CarRows(*riccati, K, std::max(quick ? 5 : 11, (quick ? 200 : 4000) / K));
    CarRows(*ipopt, K, K >= 1000 ? 3 : (quick ? 3 : 7));
  }
  std::printf("obstacle course, 16 s, dt = 16/K, interpolate guess\n");
  for (int K : {20, 1000}) {
    for (auto [model, nx] : {std::pair{"car", 3}, {"bicycle", 5}, {"diff_drive", 5}, {"car_trailer", 4}}) {
      for (const char* integrator : {"euler", "rk4"}) {
        VehicleRow(*riccati, model, nx, integrator, K, K >= 1000 ? 3 : (quick ? 5 : 21));
        // Ipopt at K = 1000 takes from seconds to a minute per solve here: K = 20 only.
        if (K < 1000) VehicleRow(*ipopt, model, nx, integrator, K, quick ? 3 : 5);
      }
    }
  }
}

// The paper car defined in the request (docs/models.md "Models defined in the request")
// against the built-in car: compile and cache times, derivatives per call, and solves of the
// paper start/goal (dt = 14 / K, zero guess) interleaved solve by solve on both backends.
void DefinedRows() {
  tlqr::ModelDefinition d;
  d.states = {"px", "py", "theta"};
  d.controls = {"v", "phi"};
  d.parameters = {{"L", 0.5}};
  d.dynamics = {"v*cos(theta)", "v*sin(theta)", "v*tan(phi)/L"};
  d.time = "continuous";
  d.dt = 0.7;
  d.u_min = {-0.6, -1.5};
  d.u_max = {0.6, 1.5};
  d.angles = {"theta"};
  for (const auto integrator : {tlqr::Integrator::kEuler, tlqr::Integrator::kRk4}) {
    const auto t0 = Clock::now();
    const auto first = tlqr::MakeExpressionModel(d, integrator);
    const auto t1 = Clock::now();
    const auto again = tlqr::MakeExpressionModel(d, integrator);
    const auto t2 = Clock::now();
    std::printf("defined car %s: compile %.3f ms, from the cache %.4f ms\n",
                tlqr::IntegratorName(integrator), Ms(t1 - t0), Ms(t2 - t1));
  }
  const auto builtin = tlqr::MakeModel("car");
  const auto defined = tlqr::MakeExpressionModel(d, tlqr::Integrator::kEuler);
  for (int rep = 0; rep < 3; ++rep) {
    const double h = DerivativeNs(*builtin), e = DerivativeNs(*defined);
    std::printf("car DerivativesRaw per call: built-in %.1f ns, defined %.1f ns (%.2fx)\n", h, e, e / h);
  }
  auto riccati = tlqr::MakeRiccatiOptimizer();
  auto ipopt = tlqr::MakeIpoptOptimizer();
  for (int K : {20, 100, 1000}) {
    for (tlqr::TrajectoryOptimizer* opt : {riccati.get(), ipopt.get()}) {
      const int repeats = opt == riccati.get() ? std::max(5, 2000 / K) : (K >= 1000 ? 3 : 7);
      tlqr::PlanningProblem a = CarProblem(K, {-1.5, 0.5, 0.0});
      tlqr::PlanningProblem b = CarProblem(K, {-1.5, 0.5, 0.0});
      b.model = defined;
      const tlqr::InitialGuess zero = tlqr::MakeGuess(a, "zero");
      std::vector<double> ta, tb;
      tlqr::SolveResult ra, rb;
      for (int i = 0; i < repeats; ++i) {
        ra = opt->Solve(a, zero, {});
        ta.push_back(ra.solve_time_ms);
        rb = opt->Solve(b, zero, {});
        tb.push_back(rb.solve_time_ms);
      }
      std::printf("%-8s %5d | built-in %10.4f ms %4d it | defined %10.4f ms %4d it | defined/built-in %5.2f | "
                  "|dJ| %.1e%s\n",
                  std::string(opt->name()).c_str(), K, Median(ta), ra.iterations, Median(tb), rb.iterations,
                  Median(tb) / Median(ta), std::abs(ra.cost - rb.cost),
                  ra.status == tlqr::Status::kOk && rb.status == tlqr::Status::kOk ? "" : "  (not ok)");
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  tlqr::runtime::KeepFreedMemory();  // the programs' heap policy (runtime/heap.hpp)
  if (argc > 1 && std::strcmp(argv[1], "--defined") == 0) {
    DefinedRows();
    return 0;
  }
  if (argc > 1 && std::strcmp(argv[1], "--derivatives") == 0) {
    DerivativeRows();
    return 0;
  }
  if (argc > 1 && std::strcmp(argv[1], "--models") == 0) {
    ModelRows(false);
    return 0;
  }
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
  ModelRows(quick);
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  std::printf("peak RSS: %.1f MB\n", ru.ru_maxrss / 1024.0);
  return 0;
}
