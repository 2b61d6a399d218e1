// Evidence for the multi-start strategy: on several scenarios and models, a
// reference search (R pure random starts of the riccati backend, seeds 1000.., independent
// of the planner's schedule, plus "interpolate" and "zero") against the planner's best plan
// with "auto" (4 starts), `starts: 8` and `starts: 32`. Prints one row per scenario: the
// best reference cost and how many reference starts reach it (within 1e-4 relative), and
// the planner's costs with their gap to it.
//
//   start_search [R]      (R: reference starts per scenario, default 300)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/problem/problem.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/runtime/heap.hpp"
#include "tlqr/scenarios/scenarios.hpp"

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
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  tlqr::runtime::KeepFreedMemory();  // the programs' heap policy (runtime/heap.hpp)
  const int R = argc > 1 ? std::max(1, std::atoi(argv[1])) : 300;
  auto opt = tlqr::MakeRiccatiOptimizer();
  tlqr::PlannerConfig config;
  config.solver_threads = 1;
  tlqr::Planner planner(config);
  std::printf("reference: %d random starts (seeds 1000..) + interpolate + zero, riccati backend;\n"
              "planner: riccati, initial_guess auto; gap = J / J_ref - 1\n", R);
  std::printf("%-30s | %12s %6s | %12s %9s | %12s %9s | %12s %9s\n", "scenario", "J_ref",
              "hits", "auto (4)", "gap", "starts 8", "gap", "starts 32", "gap");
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
    std::printf("%-30s | %12.7f %6d |", name.c_str(), ref, hits);
    for (int starts : {1, 8, 32}) {
      tlqr::Request r = request;
      r.starts = starts;
      const tlqr::Plan plan = planner.Solve(r);
      if (plan.ok()) std::printf(" %12.7f %+9.2e |", plan.cost, plan.cost / ref - 1);
      else std::printf(" %12s %9s |", "failed", "");
    }
    std::printf("\n");
  }
  return 0;
}
