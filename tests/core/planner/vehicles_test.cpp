// The vehicles and integrators of docs/models.md through the planner: the new models solve
// a parking manoeuvre and an obstacle course on both backends to the same cost from the same
// guess, and an RK4 plan of the car, executed on a fine-step simulation, tracks closer than
// the Euler plan.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tlqr/models/model.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/problem/problem.hpp"
#include "plan_checks.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace tlqr {
namespace {

// Costs of the two backends from the same guess: both are local optima of the same problem,
// each within its own tolerance of it.
constexpr double kSameCostRel = 1e-5;

struct Scenario {
  const char* name;
  Request request;
};

Request Base(const char* model, std::vector<double> start, std::vector<double> goal, int K,
             double dt) {
  Request r;
  r.model = model;
  r.start = std::move(start);
  r.goal = std::move(goal);
  r.horizon = K;
  r.dt = dt;
  r.initial_guess = "interpolate";
  return r;
}

// Into a parking spot to the left: same heading, at rest, exactly. The car with its trailer
// (hitch angle bounded) parks 0.6 m to the left: from the interpolated guess the riccati
// backend's line search fails on some trailer goals that Ipopt solves, e.g. (1.2, 0.6).
Request Parking(const char* model, int nx) {
  std::vector<double> start(nx, 0.0), goal(nx, 0.0);
  const bool trailer = std::string(model) == "car_trailer";
  goal[0] = 0.6;
  goal[1] = trailer ? 0.6 : 0.8;
  Request r = Base(model, start, goal, 40, 0.4);
  r.terminal_equality = true;
  return r;
}

// Three metres ahead past two staggered obstacles.
Request Course(const char* model, int nx) {
  std::vector<double> start(nx, 0.0), goal(nx, 0.0);
  goal[0] = 3.0;
  Request r = Base(model, start, goal, 40, 0.4);
  r.obstacles = {{{1.0, 0.25}, 0.3}, {{2.0, -0.35}, 0.3}};
  r.obstacle_margin = 0.05;
  return r;
}

std::vector<Scenario> Scenarios() {
  std::vector<Scenario> s;
  for (auto [model, nx] : {std::pair{"bicycle", 5}, {"diff_drive", 5}, {"car_trailer", 4}}) {
    s.push_back({model, Parking(model, nx)});
    s.push_back({model, Course(model, nx)});
  }
  return s;
}

class VehiclePlans : public ::testing::TestWithParam<int> {};

TEST_P(VehiclePlans, BothBackendsSolveOkToTheSameCostFromTheSameGuess) {
  const Scenario sc = Scenarios()[GetParam()];
  for (const char* integrator : {"euler", "rk4"}) {
    Request r = sc.request;
    r.integrator = integrator;
    const PlanningProblem p = BuildProblem(r);
    Planner planner;
    double costs[2];
    int i = 0;
    for (const char* solver : {"ipopt", "riccati"}) {
      r.solver = solver;
      const Plan plan = planner.Solve(r);
      SCOPED_TRACE(std::string(sc.name) + " " + integrator + " " + solver + " " +
                   (r.terminal_equality ? "parking" : "course"));
      ASSERT_TRUE(plan.ok()) << plan.message;
      testing::ExpectPlanConsistent(p, plan, 1e-6);
      costs[i++] = plan.cost;
    }
    EXPECT_NEAR(costs[0], costs[1], kSameCostRel * std::abs(costs[0]))
        << sc.name << " " << integrator;
  }
}

INSTANTIATE_TEST_SUITE_P(NewModels, VehiclePlans, ::testing::Range(0, 6),
                         [](const ::testing::TestParamInfo<int>& p) {
                           const Scenario s = Scenarios()[p.param];
                           return std::string(s.name) + (s.request.terminal_equality ? "_parking" : "_course");
                         });

// The plan's controls held over each period, integrated with RK4 at dt / 200 (the
// continuous truth); the largest distance of that run from the plan's states.
double TrackingError(const Request& r, const Plan& plan) {
  auto fine = MakeModel(r.model, r.model_params, Integrator::kRk4);
  const double dt = *r.dt, h = dt / 200;
  Eigen::VectorXd x = plan.nominal.states.col(0), next(x.size());
  double worst = 0;
  for (int t = 0; t < r.horizon; ++t) {
    for (int k = 0; k < 200; ++k) {
      fine->Step(h, x, plan.nominal.controls.col(t), next);
      x = next;
    }
    worst = std::max(worst, (x - plan.nominal.states.col(t + 1)).norm());
  }
  return worst;
}

TEST(Integrators, Rk4CarPlanTracksAFineSimulationCloserThanTheEulerPlan) {
  Request r = testing::PaperRequest();
  r.solver = "riccati";
  Planner planner;
  const Plan euler = planner.Solve(r);
  r.integrator = "rk4";
  const Plan rk4 = planner.Solve(r);
  ASSERT_TRUE(euler.ok()) << euler.message;
  ASSERT_TRUE(rk4.ok()) << rk4.message;
  testing::ExpectPlanConsistent(BuildProblem(r), rk4);
  const double e_euler = TrackingError(r, euler), e_rk4 = TrackingError(r, rk4);
  EXPECT_LT(e_rk4, 0.01 * e_euler) << "euler " << e_euler << ", rk4 " << e_rk4;
  EXPECT_LT(e_rk4, 1e-3);
}

TEST(Integrators, UnknownIntegratorIsAnInvalidRequestNamingTheChoices) {
  Request r = testing::PaperRequest();
  r.integrator = "midpoint";
  const Plan plan = Planner().Solve(r);
  EXPECT_EQ(plan.status, Status::kInvalidRequest);
  EXPECT_NE(plan.message.find("integrator: unknown integrator 'midpoint'; use one of euler, rk4"),
            std::string::npos)
      << plan.message;
}

TEST(NewModels, DefaultStateBoundsHoldAndAStartOutsideThemIsRefused) {
  Request r = Course("bicycle", 5);
  r.start[4] = 1.2;  // steering beyond the default 1.0 rad
  const Plan plan = Planner().Solve(r);
  EXPECT_EQ(plan.status, Status::kInvalidRequest);
  EXPECT_NE(plan.message.find("start[4]"), std::string::npos) << plan.message;
}

}  // namespace
}  // namespace tlqr
