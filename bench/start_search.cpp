// Evidence for the multi-start search (docs/benchmarks.md, "Start search"): on several
// scenarios and models, a reference search (R pure random starts of the riccati backend,
// seeds 1000.., independent of the planner's schedule, plus "interpolate" and "zero")
// against the planner's best plan with `starts: 4` and `starts: 32`, the default search
// (no `starts`, no `search_ms`: it stops when converged), and the search with a time budget
// and no convergence stop (search_ms 1, 2, 5, 10, 20, 50: what time alone buys). Prints one
// row per scenario: the best reference cost and how many reference starts reach it (within
// 1e-4 relative), the best cost of all runs, and the gaps J / J_ref - 1.
//
//   start_search [R] [threads=N] [first=N] [randoms=N] [kicks=N] [patience=N] [budget=MS]
//                [detours=0|1] [flips=0|1] [mirrors=0|1] [rotations=N] [only=TEXT] [quick=1] [show=1]
//     R: reference starts per scenario (default 300); the rest set the search
//     (PlannerConfig; defaults: its defaults, 1 solver thread). only: the scenarios whose
//     name contains TEXT; quick: the default search and the 256 solves only (the other
//     columns "-"); show: also the controls ('+'/'-'/'.' per step) and path of the
//     reference starts that reach J_ref and of the default search's plan.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/problem/problem.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/runtime/heap.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/types/limits.hpp"

namespace {

tlqr::Request Paper() {
  tlqr::Request r = tlqr::testing::PaperRequest();
  r.solver = "riccati";
  return r;
}

std::vector<std::pair<std::string, tlqr::Request>> Scenarios() {
  std::vector<std::pair<std::string, tlqr::Request>> v;
  v.emplace_back("paper (car K=20)", Paper());
  tlqr::Request s = Paper();
  s.start = {0, 0, 0};
  s.goal = {0, 1, 0};
  v.emplace_back("car sideways", s);
  tlqr::Request o = Paper();
  o.obstacles = {{{-1.0, 0.75}, 0.1}};
  v.emplace_back("car + obstacle", o);
  tlqr::Request k = Paper();
  k.horizon = 40;
  k.dt = 0.35;
  v.emplace_back("car K=40 dt=0.35", k);
  tlqr::Request t = Paper();
  t.goal = {-0.5, 1.0, 3.0};
  v.emplace_back("car, goal heading 3", t);
  tlqr::Request u = Paper();
  u.model = "unicycle";
  u.obstacles = {{{-1.0, 0.75}, 0.1}};
  v.emplace_back("unicycle + obstacle", u);
  tlqr::Request d = Paper();
  d.model = "double_integrator_2d";
  d.start = {-1.5, 0.5, 0, 0};
  d.goal = {-0.5, 1.0, 0, 0};
  d.obstacles = {{{-1.0, 0.75}, 0.1}};
  v.emplace_back("double integrator + obstacle", d);
  // A U-turn in a corridor: turn back to heading pi, 0.3 m over, between walls.
  tlqr::Request ut = Paper();
  ut.start = {0, 0, 0};
  ut.goal = {0, 0.3, M_PI};
  ut.horizon = 30;
  ut.dt = 0.5;
  ut.bounds.x_min = tlqr::Numbers{-0.5, -0.2, -std::numeric_limits<double>::infinity()};
  ut.bounds.x_max = tlqr::Numbers{1.0, 0.5, std::numeric_limits<double>::infinity()};
  v.emplace_back("car U-turn in a corridor", ut);
  // A slalom: three obstacles alternately just off the straight line.
  tlqr::Request sl = Paper();
  sl.start = {0, 0, 0};
  sl.goal = {2.4, 0, 0};
  sl.horizon = 30;
  sl.dt = 0.5;
  sl.obstacles = {{{0.6, 0.04}, 0.15}, {{1.2, -0.04}, 0.15}, {{1.8, 0.04}, 0.15}};
  v.emplace_back("car slalom, 3 obstacles", sl);
  // Parallel parking: 0.35 m sideways into a slot between two parked cars, exactly.
  tlqr::Request pp = Paper();
  pp.start = {0, 0, 0};
  pp.goal = {0, -0.35, 0};
  pp.horizon = 30;
  pp.dt = 0.5;
  pp.terminal_equality = true;
  pp.obstacles = {{{-0.6, -0.35}, 0.25}, {{0.6, -0.35}, 0.25}};
  v.emplace_back("car parallel parking", pp);
  return v;
}

const char* StrArg(int argc, char** argv, const char* key, const char* fallback) {
  const size_t n = std::strlen(key);
  for (int i = 2; i < argc; ++i)
    if (std::strncmp(argv[i], key, n) == 0 && argv[i][n] == '=') return argv[i] + n + 1;
  return fallback;
}

int Arg(int argc, char** argv, const char* key, int fallback) {
  const char* v = StrArg(argc, argv, key, nullptr);
  return v ? std::atoi(v) : fallback;
}

// One control sequence as a line per control: '+' above mid-bounds by more than 2 % of the
// half-range, '-' below, '.' near it (for show=1).
void ShowControls(const tlqr::PlanningProblem& p, const Eigen::MatrixXd& u, const char* what) {
  std::printf("  %s\n", what);
  for (int j = 0; j < u.rows(); ++j) {
    const double mid = 0.5 * (p.u_min(j) + p.u_max(j)), half = 0.5 * (p.u_max(j) - p.u_min(j));
    std::printf("    u%d ", j);
    for (int t = 0; t < u.cols(); ++t)
      std::putchar(u(j, t) > mid + 0.02 * half ? '+' : u(j, t) < mid - 0.02 * half ? '-' : '.');
    std::printf("\n");
  }
}

void ShowPath(const Eigen::MatrixXd& x) {
  std::printf("    path");
  for (int t = 0; t < x.cols(); t += std::max<int>(1, x.cols() / 10))
    std::printf(" (%.2f,%.2f,%.2f)", x(0, t), x(1, t), x.rows() > 2 ? x(2, t) : 0.0);
  std::printf(" end (%.2f,%.2f,%.2f)\n", x(0, x.cols() - 1), x(1, x.cols() - 1),
              x.rows() > 2 ? x(2, x.cols() - 1) : 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  tlqr::runtime::KeepFreedMemory();  // the programs' heap policy (runtime/heap.hpp)
  const int R = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
  auto opt = tlqr::MakeRiccatiOptimizer();
  tlqr::PlannerConfig config;
  config.solver_threads = Arg(argc, argv, "threads", 1);
  config.search_first = Arg(argc, argv, "first", config.search_first);
  config.search_randoms = Arg(argc, argv, "randoms", config.search_randoms);
  config.search_patience = Arg(argc, argv, "patience", config.search_patience);
  config.search_kicks = Arg(argc, argv, "kicks", config.search_kicks);
  config.default_search_ms = Arg(argc, argv, "budget", static_cast<int>(config.default_search_ms));
  config.search_detours = Arg(argc, argv, "detours", config.search_detours) != 0;
  config.search_flips = Arg(argc, argv, "flips", config.search_flips) != 0;
  config.search_mirrors = Arg(argc, argv, "mirrors", config.search_mirrors) != 0;
  config.search_rotations = Arg(argc, argv, "rotations", config.search_rotations);
  const std::string only = StrArg(argc, argv, "only", "");
  const bool quick = Arg(argc, argv, "quick", 0) != 0, show = Arg(argc, argv, "show", 0) != 0;
  tlqr::Planner planner(config);
  tlqr::PlannerConfig timed_config = config;
  timed_config.search_patience = tlqr::kMaxSearchSolves;  // stops by time (or the solve cap)
  tlqr::Planner timed(timed_config);
  std::printf("reference: %d random starts (seeds 1000..) + interpolate + zero, riccati backend;\n"
              "planner: riccati, %d solver thread(s), search first=%d kicks=%d randoms=%d patience=%d\n"
              "detours=%d flips=%d mirrors=%d rotations=%d\n"
              "budget=%.0f ms;\n"
              "gap = J / J_ref - 1; default: solves, solve of the incumbent, ms, stop reason;\n"
              "budget columns: search_ms with no convergence stop (gap / solves)\n",
              R, tlqr::internal::SolverThreadsFor(config.solver_threads), config.search_first,
              config.search_kicks, config.search_randoms, config.search_patience,
              static_cast<int>(config.search_detours), static_cast<int>(config.search_flips),
              static_cast<int>(config.search_mirrors), config.search_rotations,
              config.default_search_ms);
  const double budgets[] = {1, 2, 5, 10, 20, 50};
  std::printf("%-28s | %11s %5s | %11s | %9s %9s | %9s %4s %4s %6s %-9s |", "scenario", "J_ref",
              "hits", "J_best", "starts 4", "starts 32", "default", "n", "at", "ms", "stop");
  std::printf(" %9s %4s %-9s |", "untimed", "at", "stop");
  for (double b : budgets) std::printf(" %5.0f ms       |", b);
  std::printf("\n");
  for (const auto& [name, request] : Scenarios()) {
    if (name.find(only) == std::string::npos) continue;
    const tlqr::PlanningProblem p = tlqr::BuildProblem(request);
    std::vector<double> costs;
    std::vector<tlqr::SolveResult> solved;  // with show=1
    auto add = [&](const tlqr::InitialGuess& g) {
      tlqr::SolveResult r = opt->Solve(p, g, {});
      if (r.status == tlqr::Status::kOk) costs.push_back(r.cost);
      if (show && r.status == tlqr::Status::kOk) solved.push_back(std::move(r));
    };
    add(tlqr::MakeGuess(p, "interpolate"));
    add(tlqr::MakeGuess(p, "zero"));
    for (int i = 0; i < R; ++i) add(tlqr::MakeGuess(p, "random", 1000 + i));
    const double ref = costs.empty() ? NAN : *std::min_element(costs.begin(), costs.end());
    int hits = 0;
    for (double c : costs) hits += c <= ref * (1 + 1e-4);
    double best = ref;
    std::string row;
    char cell[128];
    auto gap = [&](const tlqr::Plan& plan) {
      if (!plan.ok()) return std::string("   failed");
      best = std::min(best, plan.cost);
      std::snprintf(cell, sizeof cell, "%+9.1e", plan.cost / ref - 1);
      return std::string(cell);
    };
    for (int starts : {4, 32}) {
      tlqr::Request r = request;
      r.starts = starts;
      row += " " + (quick ? std::string("        -") : gap(planner.Solve(r))) + (starts == 4 ? "" : " |");
    }
    char stats[128];
    const tlqr::Plan d = planner.Solve(request);
    std::snprintf(stats, sizeof stats, " %4d %4d %6.2f %-9s |", d.details.starts_tried,
                  d.details.start_index, d.details.search_ms, d.details.stop_reason.c_str());
    row += " " + gap(d) + stats;
    {
      // The search without a convergence stop or a time limit: kMaxSearchSolves solves; the
      // solve at which it found its plan says how long a search this scenario needs.
      tlqr::Request r = request;
      r.search_ms = tlqr::kMaxSearchMs;
      const tlqr::Plan plan = timed.Solve(r);
      std::snprintf(stats, sizeof stats, " %4d %-9s |", plan.details.start_index, plan.details.stop_reason.c_str());
      row += " " + gap(plan) + stats;
    }
    for (double b : budgets) {
      if (quick) {
        row += "         -    - |";
        continue;
      }
      tlqr::Request r = request;
      r.search_ms = b;
      const tlqr::Plan plan = timed.Solve(r);
      std::snprintf(stats, sizeof stats, " %4d |", plan.details.starts_tried);
      row += " " + gap(plan) + stats;
    }
    std::printf("%-28s | %11.7f %5d | %11.7f |%s\n", name.c_str(), ref, hits, best, row.c_str());
    if (show && d.ok()) {
      for (const tlqr::SolveResult& r : solved) {
        if (r.cost > ref * (1 + 1e-4)) continue;
        char what[64];
        std::snprintf(what, sizeof what, "reference start reaching J_ref: J = %.7f", r.cost);
        ShowControls(p, r.traj.controls, what);
        ShowPath(r.traj.states);
      }
      char what[64];
      std::snprintf(what, sizeof what, "default search: J = %.7f", d.cost);
      ShowControls(p, d.nominal.controls, what);
      ShowPath(d.nominal.states);
      // The moves of its plan, each solved once.
      std::vector<tlqr::InitialGuess> moves = tlqr::FlipGuesses(p, d.nominal);
      for (tlqr::InitialGuess& g : tlqr::MirrorGuesses(p, d.nominal.controls)) moves.push_back(std::move(g));
      for (int shift : {1, -1, 2, -2, 3, -3}) moves.push_back(tlqr::RotateGuess(p, d.nominal.controls, shift));
      for (const tlqr::InitialGuess& g : moves) {
        const tlqr::SolveResult r = opt->Solve(p, g, {});
        std::printf("  move %-10s -> %s gap %+9.1e\n", g.label.c_str(), tlqr::ToString(r.status).data(),
                    r.cost / ref - 1);
      }
    }
  }
  return 0;
}
