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
//     R: reference starts per scenario (default 300); the rest set the search
//     (PlannerConfig; defaults: its defaults, 1 solver thread).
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

int Arg(int argc, char** argv, const char* key, int fallback) {
  const size_t n = std::strlen(key);
  for (int i = 2; i < argc; ++i)
    if (std::strncmp(argv[i], key, n) == 0 && argv[i][n] == '=') return std::atoi(argv[i] + n + 1);
  return fallback;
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
  tlqr::Planner planner(config);
  tlqr::PlannerConfig timed_config = config;
  timed_config.search_patience = tlqr::kMaxSearchSolves;  // stops by time (or the solve cap)
  tlqr::Planner timed(timed_config);
  std::printf("reference: %d random starts (seeds 1000..) + interpolate + zero, riccati backend;\n"
              "planner: riccati, %d solver thread(s), search first=%d kicks=%d randoms=%d patience=%d\n"
              "budget=%.0f ms;\n"
              "gap = J / J_ref - 1; default: solves, solve of the incumbent, ms, stop reason;\n"
              "budget columns: search_ms with no convergence stop (gap / solves)\n",
              R, tlqr::internal::SolverThreadsFor(config.solver_threads), config.search_first,
              config.search_kicks, config.search_randoms, config.search_patience, config.default_search_ms);
  const double budgets[] = {1, 2, 5, 10, 20, 50};
  std::printf("%-28s | %11s %5s | %11s | %9s %9s | %9s %4s %4s %6s %-9s |", "scenario", "J_ref",
              "hits", "J_best", "starts 4", "starts 32", "default", "n", "at", "ms", "stop");
  std::printf(" %9s %4s %-9s |", "untimed", "at", "stop");
  for (double b : budgets) std::printf(" %5.0f ms       |", b);
  std::printf("\n");
  for (const auto& [name, request] : Scenarios()) {
    const tlqr::PlanningProblem p = tlqr::BuildProblem(request);
    std::vector<double> costs;
    auto add = [&](const tlqr::InitialGuess& g) {
      const tlqr::SolveResult r = opt->Solve(p, g, {});
      if (r.status == tlqr::Status::kOk) costs.push_back(r.cost);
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
      row += " " + gap(planner.Solve(r)) + (starts == 4 ? "" : " |");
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
      tlqr::Request r = request;
      r.search_ms = b;
      const tlqr::Plan plan = timed.Solve(r);
      std::snprintf(stats, sizeof stats, " %4d |", plan.details.starts_tried);
      row += " " + gap(plan) + stats;
    }
    std::printf("%-28s | %11.7f %5d | %11.7f |%s\n", name.c_str(), ref, hits, best, row.c_str());
  }
  return 0;
}
