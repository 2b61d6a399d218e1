#include "planner/planner.hpp"

#include <exception>
#include <limits>
#include <stdexcept>

#include "lqr/tracking_tube.hpp"
#include "lqr/tvlqr.hpp"
#include "optimizer/initial_guess.hpp"
#include "optimizer/trajectory_optimizer.hpp"
#include "sim/simulator.hpp"
#include "types/validate.hpp"

namespace tlqr {
namespace {

ModelShape ShapeOf(const ModelInfo& info) {
  ModelShape s;
  s.nx = info.nx;
  s.nu = info.nu;
  s.planar_position = info.planar_position;
  s.u_min.assign(info.u_min.data(), info.u_min.data() + info.nu);
  s.u_max.assign(info.u_max.data(), info.u_max.data() + info.nu);
  return s;
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

StatusMessage ValidateRequest(const Request& request) {
  const ModelInfo* info = FindModelInfo(request.model);
  if (!info) {
    return {Status::kInvalidRequest, "model: unknown model '" + request.model +
                                         "'; use one of " + ModelNames()};
  }
  try {
    MakeModel(request.model, request.model_params);
  } catch (const std::invalid_argument& e) {
    return {Status::kInvalidRequest, e.what()};
  }
  return Validate(request, ShapeOf(*info));
}

struct Planner::Impl {
  PlannerConfig config;
  std::unique_ptr<TrajectoryOptimizer> ipopt = MakeIpoptOptimizer();
  std::unique_ptr<TrajectoryOptimizer> riccati = MakeRiccatiOptimizer();
  long solves = 0;
  bool needs_ipopt = false;  // see Planner::NeedsIpopt()

  // One guess on the requested backend; "auto" falls back to Ipopt when the fast
  // backend does not return a plan (but not on a timeout: the time is gone).
  SolveResult SolveOne(const std::string& solver, const PlanningProblem& problem,
                       const InitialGuess& guess, const SolveOptions& options,
                       std::string* backend) {
    const std::string primary = solver == "auto" ? config.auto_solver : solver;
    TrajectoryOptimizer& first = primary == "ipopt" ? *ipopt : *riccati;
    ++solves;
    SolveResult r = first.Solve(problem, guess, options);
    *backend = std::string(first.name());
    if (solver == "auto" && &first != ipopt.get() && r.status != Status::kOk && r.status != Status::kTimeout) {
      if (!config.ipopt) {
        needs_ipopt = true;
        return r;
      }
      ++solves;
      SolveResult fallback = ipopt->Solve(problem, guess, options);
      fallback.solve_time_ms += r.solve_time_ms;
      *backend = "ipopt";
      return fallback;
    }
    return r;
  }

  Plan SolveValid(const Request& request, Clock::time_point t0,
                  std::optional<Clock::time_point> deadline);
};

Planner::Planner(PlannerConfig config) : impl_(std::make_unique<Impl>()) {
  impl_->config = std::move(config);
}

Planner::~Planner() = default;

long Planner::solves() const { return impl_->solves; }

bool Planner::NeedsIpopt() const { return impl_->needs_ipopt; }

Plan Planner::Solve(const Request& request, std::optional<Clock::time_point> deadline) {
  const auto t0 = Clock::now();
  impl_->needs_ipopt = false;
  try {
    StatusMessage valid = ValidateRequest(request);
    if (!valid.ok()) return Plan::Failure(valid.status, std::move(valid.message));
    const double budget_ms = request.deadline_ms.value_or(impl_->config.default_deadline_ms);
    if (budget_ms > 0) {
      const auto own = t0 + std::chrono::microseconds(static_cast<long long>(budget_ms * 1e3));
      if (!deadline || own < *deadline) deadline = own;
    }
    return impl_->SolveValid(request, t0, deadline);
  } catch (const std::exception& e) {
    return Plan::Failure(Status::kInternalError, std::string("planner: ") + e.what());
  }
}

Plan Planner::Impl::SolveValid(const Request& request, Clock::time_point t0,
                               std::optional<Clock::time_point> deadline) {
  const PlanningProblem problem = BuildProblem(request);
  std::vector<InitialGuess> guesses;
  if (request.warm_start) {
    guesses.push_back(GuessFromWarmStart(problem, *request.warm_start));
    for (int i = 1; i < request.starts; ++i) guesses.push_back(MakeGuess(problem, "random", i));
  } else {
    guesses = MakeInitialGuesses(problem, request.initial_guess, request.starts);
  }
  SolveOptions options;
  options.deadline = deadline;
  options.max_iterations = request.max_iterations.value_or(config.max_iterations);
  options.tolerance = config.tolerance;

  std::optional<SolveResult> best, first_failure;
  std::string best_backend;
  int best_index = 0, tried = 0;
  for (size_t i = 0; i < guesses.size(); ++i) {
    if (i > 0 && deadline && Clock::now() > *deadline) break;
    std::string backend;
    SolveResult r = SolveOne(request.solver, problem, guesses[i], options, &backend);
    if (needs_ipopt) break;  // not the answer: the caller solves it elsewhere
    ++tried;
    if (r.status == Status::kOk) {
      if (!best || r.cost < best->cost) {
        best = std::move(r);
        best_backend = backend;
        best_index = static_cast<int>(i);
      }
    } else if (!first_failure) {
      first_failure = std::move(r);
      if (!best) best_backend = backend;
    }
  }
  if (needs_ipopt) {
    return Plan::Failure(Status::kInternalError,
                         "planner: this solve needs the Ipopt fallback, which this planner may not run");
  }
  const SolveResult& chosen = best ? *best : *first_failure;

  Plan plan;
  plan.status = chosen.status;
  plan.message = chosen.message;
  plan.model = request.model;
  plan.nx = problem.nx();
  plan.nu = problem.nu();
  plan.horizon = problem.K;
  plan.dt = problem.dt;
  plan.nominal = chosen.traj;
  plan.cost = chosen.cost;
  plan.details.solver = best_backend;
  plan.details.iterations = chosen.iterations;
  plan.details.raw_code = chosen.raw_code;
  plan.details.raw_message = chosen.raw_message;
  plan.details.starts_tried = tried;
  plan.details.start_index = best_index;
  if (plan.ok()) {
    const Linearization lin = Linearize(*problem.model, problem.dt, plan.nominal);
    plan.gains = ComputeGains(lin, problem.Wx, problem.Wu, problem.Wx).L;
    if (request.noise_eps) {
      const double sigma = NoiseSigma(plan.nominal, *request.noise_eps);
      const Eigen::MatrixXd Sw = sigma * sigma * Eigen::MatrixXd::Identity(plan.nx, plan.nx);
      plan.covariance = PredictCovariance(lin, plan.gains, Sw);
      plan.noise_sigma = sigma;
      plan.predicted_cost = PredictExpectedCost(problem, plan.nominal, lin, plan.gains,
                                                *plan.covariance, plan.cost).total();
    }
  }
  plan.details.solve_time_ms = Ms(Clock::now() - t0);
  return plan;
}

}  // namespace tlqr
