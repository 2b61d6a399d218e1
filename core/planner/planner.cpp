#include "tlqr/planner/planner.hpp"

#include <algorithm>
#include <cmath>
#include <atomic>
#include <exception>
#include <limits>
#include <stdexcept>
#include <thread>
#include <vector>

#include "tlqr/lqr/tracking_tube.hpp"
#include "tlqr/lqr/tvlqr.hpp"
#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"
#include "tlqr/planner/start_pool.hpp"
#include "tlqr/sim/simulator.hpp"
#include "tlqr/types/validate.hpp"

namespace tlqr {
namespace {

ModelShape ShapeOf(const ModelInfo& info) {
  ModelShape s;
  s.nx = info.nx;
  s.nu = info.nu;
  s.planar_position = info.planar_position;
  s.u_min.assign(info.u_min.data(), info.u_min.data() + info.nu);
  s.u_max.assign(info.u_max.data(), info.u_max.data() + info.nu);
  s.angle_states = info.angle_states;
  return s;
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

int internal::SolverThreadsFor(int configured) {
  if (configured > 0) return std::min(configured, kMaxSolverThreads);
  const int hw = static_cast<int>(std::thread::hardware_concurrency());
  return std::clamp(hw, 1, kMaxSolverThreads);
}

namespace {
/// ValidateRequest(); `model` (when given) receives the model made to check the parameters.
StatusMessage CheckRequest(const Request& request, std::shared_ptr<const Model>* model) {
  // Lengths first: every later message may quote a name (bounded by Quote() anyway).
  if (StatusMessage names = CheckNames(request); !names.ok()) return names;
  const ModelInfo* info = FindModelInfo(request.model);
  if (!info) {
    return {Status::kInvalidRequest, "model: unknown model " + Quote(request.model) +
                                         "; use one of " + ModelNames()};
  }
  for (const auto& [key, unused] : request.model_params) {
    if (info->param_defaults.count(key)) continue;
    std::string known;
    for (const auto& [k, v] : info->param_defaults) known += (known.empty() ? "" : ", ") + k;
    return {Status::kInvalidRequest, "model_params." + Shown(key) + ": model '" + info->name +
                                         "' has no such parameter; it accepts: " +
                                         (known.empty() ? "none" : known)};
  }
  try {
    std::shared_ptr<const Model> made = MakeModel(request.model, request.model_params);
    if (model) *model = std::move(made);
  } catch (const std::invalid_argument& e) {
    return {Status::kInvalidRequest, e.what()};
  }
  return Validate(request, ShapeOf(*info));
}
}  // namespace

StatusMessage ValidateRequest(const Request& request) { return CheckRequest(request, nullptr); }

StatusMessage ValidateRequest(const Request& request, std::shared_ptr<const ValidRequest>& valid) {
  valid.reset();
  std::shared_ptr<const Model> model;
  StatusMessage checked = CheckRequest(request, &model);
  if (!checked.ok()) return checked;
  try {
    auto problem = std::make_shared<const PlanningProblem>(BuildProblem(request, std::move(model)));
    valid.reset(new ValidRequest(request, std::move(problem)));
  } catch (const std::exception& e) {
    return {Status::kInternalError, std::string("planner: ") + e.what()};
  }
  return checked;
}

std::shared_ptr<const ValidRequest> TrustValidated(Request request) {
  auto problem = std::make_shared<const PlanningProblem>(BuildProblem(request));
  return std::shared_ptr<const ValidRequest>(new ValidRequest(std::move(request), std::move(problem)));
}


struct Planner::Impl {
  explicit Impl(PlannerConfig c) : config(std::move(c)), pool(internal::SolverThreadsFor(config.solver_threads)) {
    for (int w = 0; w < pool.size(); ++w) riccati.push_back(MakeRiccatiOptimizer());
  }

  PlannerConfig config;
  std::unique_ptr<TrajectoryOptimizer> ipopt = MakeIpoptOptimizer();
  internal::StartPool pool;
  std::vector<std::unique_ptr<TrajectoryOptimizer>> riccati;  // one per pool worker
  std::atomic<long> solves{0};
  bool needs_ipopt = false;  // see Planner::NeedsIpopt()
  std::shared_ptr<HandOver> hand_over;  // set with needs_ipopt
  const HandOver* from = nullptr;       // the current solve continues from it

  struct Outcome {
    std::optional<SolveResult> result;  // unset: not tried (deadline)
    std::string backend;
  };

  // One batch of guesses on `backend` ("ipopt" or "riccati"): riccati ones in parallel,
  // Ipopt ones in order; a guess whose turn comes after the deadline is not tried.
  void SolveBatch(const std::string& backend, const PlanningProblem& problem,
                  const std::vector<InitialGuess>& guesses, const SolveOptions& options,
                  std::optional<Clock::time_point> deadline, int first_index,
                  Outcome* out) {
    const int n = static_cast<int>(guesses.size());
    auto expired = [&](int i) {
      return first_index + i > 0 && deadline && Clock::now() > *deadline;
    };
    if (backend == "ipopt") {
      for (int i = 0; i < n && !expired(i); ++i) {
        ++solves;
        out[i].result = ipopt->Solve(problem, guesses[i], options);
        out[i].backend = "ipopt";
      }
      return;
    }
    pool.Run(n, [&](int worker, int i) {
      if (expired(i)) return;
      ++solves;
      out[i].result = riccati[worker]->Solve(problem, guesses[i], options);
      out[i].backend = std::string(riccati[worker]->name());
    });
  }

  // The first guesses on the primary backend. "auto" then re-solves failed starts (not
  // timeouts: the time is gone) on Ipopt, in order, when no riccati start returned a plan.
  std::vector<Outcome> SolveStarts(const std::string& solver, const PlanningProblem& problem,
                                   const std::vector<InitialGuess>& guesses,
                                   const SolveOptions& options,
                                   std::optional<Clock::time_point> deadline) {
    const std::string primary = solver == "auto" ? config.auto_solver : solver;
    const int n = static_cast<int>(guesses.size());
    std::vector<Outcome> out(n);
    const bool resumed = from && solver == "auto" && primary != "ipopt" && static_cast<int>(from->starts.size()) == n;
    if (resumed) {
      Restore(*from, out);  // the first starts were solved by the planner that handed over
    } else {
      SolveBatch(primary, problem, guesses, options, deadline, 0, out.data());
    }
    if (solver != "auto" || primary == "ipopt") return out;
    auto expired = [&](int i) { return i > 0 && deadline && Clock::now() > *deadline; };
    bool any_ok = false;
    for (const Outcome& o : out) any_ok |= o.result && o.result->status == Status::kOk;
    for (int i = 0; i < n && !any_ok; ++i) {
      Outcome& o = out[i];
      if (!o.result || o.result->status == Status::kTimeout || expired(i)) continue;
      if (!config.ipopt) {
        needs_ipopt = true;  // not the answer: the caller solves it elsewhere, from here
        hand_over = Capture(out);
        return out;
      }
      ++solves;
      SolveResult fallback = ipopt->Solve(problem, guesses[i], options);
      fallback.solve_time_ms += o.result->solve_time_ms;
      o.result = std::move(fallback);
      o.backend = "ipopt";
    }
    return out;
  }

  static std::shared_ptr<HandOver> Capture(const std::vector<Outcome>& out) {
    auto h = std::make_shared<HandOver>();
    for (const Outcome& o : out) {
      HandOver::Start s;
      if (o.result) {
        const SolveResult& r = *o.result;
        s.tried = true;
        s.backend = o.backend;
        s.status = r.status;
        s.message = r.message;
        s.states = r.traj.states;
        s.controls = r.traj.controls;
        s.cost = r.cost;
        s.iterations = r.iterations;
        s.solve_time_ms = r.solve_time_ms;
        s.raw_code = r.raw_code;
        s.raw_message = r.raw_message;
      }
      h->starts.push_back(std::move(s));
    }
    return h;
  }

  static void Restore(const HandOver& h, std::vector<Outcome>& out) {
    for (size_t i = 0; i < out.size(); ++i) {
      const HandOver::Start& s = h.starts[i];
      if (!s.tried) continue;
      SolveResult r;
      r.status = s.status;
      r.message = s.message;
      r.traj.states = s.states;
      r.traj.controls = s.controls;
      r.cost = s.cost;
      r.iterations = s.iterations;
      r.solve_time_ms = s.solve_time_ms;
      r.raw_code = s.raw_code;
      r.raw_message = s.raw_message;
      out[i].result = std::move(r);
      out[i].backend = s.backend;
    }
  }

  // The refinement moves (initial_guess.hpp): rounds of kMoveBatch time-shifted copies of
  // the incumbent (the best plan so far, ties to the lowest index), solved on the primary
  // backend and appended to `out`. Deterministic: a round depends only on the outcomes of
  // the rounds before it, never on which thread solved what.
  void SolveMoves(const std::string& solver, const PlanningProblem& problem, int moves,
                  const SolveOptions& options, std::optional<Clock::time_point> deadline,
                  std::vector<Outcome>& out) {
    const std::string primary = solver == "auto" ? config.auto_solver : solver;
    int best = BestIndex(out, 0, -1);
    if (best < 0) return;  // nothing to refine
    bool fresh = true;
    for (int round = 0, done = 0; done < moves; ++round) {
      if (deadline && Clock::now() > *deadline) return;
      const int n = std::min(kMoveBatch, moves - done);
      std::vector<InitialGuess> guesses;
      for (int k = 0; k < n; ++k)
        guesses.push_back(ShiftGuess(problem, out[best].result->traj.controls, round, k, fresh));
      const int first = static_cast<int>(out.size());
      out.resize(first + n);
      SolveBatch(primary, problem, guesses, options, deadline, first, out.data() + first);
      const double before = out[best].result->cost;
      best = BestIndex(out, first, best);
      fresh = out[best].result->cost < before - 1e-9 * (1 + std::abs(before));
      done += n;
    }
  }

  // The best feasible outcome among `incumbent` and out[from..], ties to the lowest index;
  // -1 when there is none.
  static int BestIndex(const std::vector<Outcome>& out, int from, int incumbent) {
    int best = incumbent;
    for (int i = from; i < static_cast<int>(out.size()); ++i) {
      const auto& r = out[i].result;
      if (!r || r->status != Status::kOk) continue;
      if (best < 0 || r->cost < out[best].result->cost) best = i;
    }
    return best;
  }

  Plan SolveValid(const Request& request, const PlanningProblem& problem, Clock::time_point t0,
                  std::optional<Clock::time_point> deadline);
  /// The deadline, the solve and the finite check of Solve(), for a valid request.
  Plan SolveChecked(const Request& request, const PlanningProblem* problem, Clock::time_point t0,
                    std::optional<Clock::time_point> deadline);
};

Planner::Planner(PlannerConfig config) : impl_(std::make_unique<Impl>(std::move(config))) {}

Planner::~Planner() = default;

long Planner::solves() const { return impl_->solves; }

bool Planner::NeedsIpopt() const { return impl_->needs_ipopt; }

std::shared_ptr<const HandOver> Planner::TakeHandOver() { return std::move(impl_->hand_over); }

Plan Planner::Solve(const Request& request, std::optional<Clock::time_point> deadline) {
  const auto t0 = Clock::now();
  impl_->needs_ipopt = false;
  impl_->hand_over.reset();
  try {
    StatusMessage valid = ValidateRequest(request);
    if (!valid.ok()) return Plan::Failure(valid.status, std::move(valid.message));
    return impl_->SolveChecked(request, nullptr, t0, deadline);
  } catch (const std::exception& e) {
    return Plan::Failure(Status::kInternalError, std::string("planner: ") + e.what());
  }
}

Plan Planner::Solve(const ValidRequest& valid, std::optional<Clock::time_point> deadline, const HandOver* from) {
  const auto t0 = Clock::now();
  impl_->needs_ipopt = false;
  impl_->hand_over.reset();
  struct Reset {
    const HandOver*& from;
    ~Reset() { from = nullptr; }
  } reset{impl_->from};
  impl_->from = from;
  try {
    return impl_->SolveChecked(valid.request(), &valid.problem(), t0, deadline);
  } catch (const std::exception& e) {
    return Plan::Failure(Status::kInternalError, std::string("planner: ") + e.what());
  }
}

Plan Planner::Impl::SolveChecked(const Request& request, const PlanningProblem* given, Clock::time_point t0,
                                 std::optional<Clock::time_point> deadline) {
  {
    const double budget_ms = request.deadline_ms.value_or(config.default_deadline_ms);
    if (budget_ms > 0) {
      const auto own = t0 + std::chrono::microseconds(static_cast<long long>(budget_ms * 1e3));
      if (!deadline || own < *deadline) deadline = own;
    }
    std::optional<PlanningProblem> built;
    if (!given) given = &built.emplace(BuildProblem(request));
    Plan plan = SolveValid(request, *given, t0, deadline);
    // No reply carries a NaN or an infinity: the ranges of limits.hpp keep a valid request
    // finite, and should a solver still produce one, the plan is an internal error.
    if (const std::string field = NonFiniteField(plan); !field.empty()) {
      Plan failure = Plan::Failure(
          Status::kInternalError,
          "planner: the solver returned a non-finite " + field + " (its status was " +
              std::string(ToString(plan.status)) + "); retry with other weights, bounds or initial_guess");
      failure.details = plan.details;
      return failure;
    }
    return plan;
  }
}

Plan Planner::Impl::SolveValid(const Request& request, const PlanningProblem& problem, Clock::time_point t0,
                               std::optional<Clock::time_point> deadline) {
  std::vector<InitialGuess> guesses;
  const StartSchedule schedule =
      request.warm_start ? ScheduleStarts(request.starts, problem.K)
                         : ScheduleStarts(TotalStarts(request.initial_guess, request.starts), problem.K);
  if (request.warm_start) {
    guesses.push_back(GuessFromWarmStart(problem, *request.warm_start));
    for (int i = 1; i < schedule.first; ++i) guesses.push_back(MakeGuess(problem, "random", i));
  } else {
    guesses = MakeInitialGuesses(problem, request.initial_guess, request.starts);
  }
  SolveOptions options;
  options.deadline = deadline;
  options.max_iterations = request.max_iterations.value_or(config.max_iterations);
  options.tolerance = config.tolerance;

  std::vector<Impl::Outcome> outcomes =
      SolveStarts(request.solver, problem, guesses, options, deadline);
  if (needs_ipopt) {
    return Plan::Failure(Status::kInternalError,
                         "planner: this solve needs the Ipopt fallback, which this planner may not run");
  }
  SolveMoves(request.solver, problem, schedule.moves, options, deadline, outcomes);
  // Best feasible plan, ties to the lowest index; else the first failure.
  std::optional<SolveResult> best, first_failure;
  std::string best_backend;
  int best_index = 0, tried = 0;
  for (size_t i = 0; i < outcomes.size(); ++i) {
    if (!outcomes[i].result) continue;
    SolveResult& r = *outcomes[i].result;
    ++tried;
    if (r.status == Status::kOk) {
      if (!best || r.cost < best->cost) {
        best = std::move(r);
        best_backend = outcomes[i].backend;
        best_index = static_cast<int>(i);
      }
    } else if (!first_failure) {
      first_failure = std::move(r);
      if (!best) best_backend = outcomes[i].backend;
    }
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
