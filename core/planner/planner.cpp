#include "tlqr/expr/expression_model.hpp"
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
  s.x_min.assign(info.x_min.data(), info.x_min.data() + info.x_min.size());
  s.x_max.assign(info.x_max.data(), info.x_max.data() + info.x_max.size());
  return s;
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

int internal::SolverThreadsFor(int configured) {
  if (configured > 0) return std::min(configured, kMaxSolverThreads);
  const int hw = static_cast<int>(std::thread::hardware_concurrency());
  return std::clamp(hw, 1, kMaxSolverThreads);
}

// A request with model_definition (docs/models.md "Models defined in the request").
// `made` (when given) receives the model compiled to check it.
static StatusMessage ValidateDefinedModel(const Request& request, std::shared_ptr<const Model>* made) {
  if (StatusMessage names = CheckNames(request); !names.ok()) return names;
  if (!request.model.empty())
    return {Status::kInvalidRequest, "model: give either model or model_definition, not both; "
                                     "leave model out"};
  if (!request.model_params.empty())
    return {Status::kInvalidRequest, "model_params: a defined model takes its values from "
                                     "model_definition.parameters; leave model_params out"};
  const std::string integrator = request.integrator.value_or(kIntegratorNames[0]);
  if (integrator != "euler" && integrator != "rk4")
    return {Status::kInvalidRequest, "integrator: must be euler or rk4"};
  std::shared_ptr<const Model> model;
  try {
    model = MakeExpressionModel(*request.model_definition,
                                integrator == "rk4" ? Integrator::kRk4 : Integrator::kEuler);
  } catch (const std::invalid_argument& e) {
    return {Status::kInvalidRequest, e.what()};
  }
  const ModelInfo& info = model->info();
  if (!request.dt && !request.model_definition->dt)
    return {Status::kInvalidRequest, "dt: a defined model has no default period; give dt or "
                                     "model_definition.dt"};
  if (StatusMessage shape = Validate(request, ShapeOf(info)); !shape.ok()) return shape;
  // Finite at the start: the start state, each control at 0 or its bound nearest to 0.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(info.nu);
  for (int i = 0; i < info.nu; ++i) u(i) = std::clamp(0.0, info.u_min(i), info.u_max(i));
  const double dt = request.dt.value_or(info.default_dt);
  const std::string bad = NonFiniteAt(*model, *request.model_definition, dt,
                                      request.start.data(), u.data());
  if (!bad.empty()) return {Status::kInvalidRequest, bad};
  if (made) *made = std::move(model);
  return {};
}

namespace {
/// ValidateRequest(); `model` (when given) receives the model made to check the parameters,
/// with the request's integrator, so that the problem is built on it and not made again.
StatusMessage CheckRequest(const Request& request, std::shared_ptr<const Model>* model) {
  // Lengths first: every later message may quote a name (bounded by Quote() anyway).
  if (StatusMessage names = CheckNames(request); !names.ok()) return names;
  if (request.model_definition) return ValidateDefinedModel(request, model);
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
    // An unknown integrator is refused by Validate() below; the model made here is then unused.
    const Integrator kind = request.integrator.value_or("") == "rk4" ? Integrator::kRk4 : Integrator::kEuler;
    std::shared_ptr<const Model> made = MakeModel(request.model, request.model_params, kind);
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

  // The times that end a search: the request's deadline and the search's budget.
  struct Clocks {
    std::optional<Clock::time_point> deadline, budget_end;
    std::optional<Clock::time_point> Limit() const {
      if (!deadline) return budget_end;
      if (!budget_end) return deadline;
      return std::min(*deadline, *budget_end);
    }
    bool Expired() const {
      const auto limit = Limit();
      return limit && Clock::now() > *limit;
    }
    // The stop reason once a limit has passed.
    const char* Reason() const {
      return deadline && Clock::now() > *deadline ? "deadline" : "budget";
    }
  };

  // One batch of guesses on `backend` ("ipopt" or "riccati"): riccati ones in parallel,
  // Ipopt ones in order; a guess whose turn comes after the limit is not tried (its
  // outcome stays unset), except the request's very first.
  void SolveBatch(const std::string& backend, const PlanningProblem& problem,
                  const std::vector<InitialGuess>& guesses, const SolveOptions& options,
                  const Clocks& clocks, int first_index, Outcome* out) {
    const int n = static_cast<int>(guesses.size());
    auto expired = [&](int i) { return first_index + i > 0 && clocks.Expired(); };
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

  // The first guesses on the primary backend, appended to `out`. "auto" then re-solves
  // failed starts (not timeouts: the time is gone) on Ipopt, in order, when no riccati start
  // returned a plan.
  void SolveStarts(const std::string& solver, const PlanningProblem& problem,
                   const std::vector<InitialGuess>& guesses, const SolveOptions& options,
                   const Clocks& clocks, std::vector<Outcome>& all) {
    const std::string primary = solver == "auto" ? config.auto_solver : solver;
    const int n = static_cast<int>(guesses.size());
    const int first = static_cast<int>(all.size());
    all.resize(first + n);
    Outcome* out = all.data() + first;
    const bool resumed = from && first == 0 && solver == "auto" && primary != "ipopt" &&
                         static_cast<int>(from->starts.size()) == n;
    if (resumed) {
      Restore(*from, out, n);  // the first starts were solved by the planner that handed over
    } else {
      SolveBatch(primary, problem, guesses, options, clocks, first, out);
    }
    if (solver != "auto" || primary == "ipopt") return;
    bool any_ok = false;
    for (const Outcome& o : all) any_ok |= o.result && o.result->status == Status::kOk;
    for (int i = 0; i < n && !any_ok; ++i) {
      Outcome& o = out[i];
      if (!o.result || o.result->status == Status::kTimeout || (first + i > 0 && clocks.Expired())) continue;
      if (!config.ipopt) {
        needs_ipopt = true;  // not the answer: the caller solves it elsewhere, from here
        hand_over = Capture(out, n);
        return;
      }
      ++solves;
      SolveResult fallback = ipopt->Solve(problem, guesses[i], options);
      fallback.solve_time_ms += o.result->solve_time_ms;
      o.result = std::move(fallback);
      o.backend = "ipopt";
    }
  }

  static std::shared_ptr<HandOver> Capture(const Outcome* out, int n) {
    auto h = std::make_shared<HandOver>();
    for (int i = 0; i < n; ++i) {
      const Outcome& o = out[i];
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

  static void Restore(const HandOver& h, Outcome* out, int n) {
    for (int i = 0; i < n; ++i) {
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

  // How the rounds after the first guesses go.
  struct RoundRule {
    int moves = 0;       // fixed schedule: the refinement moves in all; search: unused
    bool search = false;  // the anytime search: rounds until converged, capped or out of time
    int randoms = 0;     // search: new random starts per round
    int kicks = 0;       // search: kicks of the incumbent per round
    unsigned next_kick = 0;
    bool flips = false;  // search: side flips (FlipGuesses) of each new incumbent
    bool mirrors = false;  // search: reversal moves (MirrorGuesses) of each new incumbent
    int rotations = 0;     // search: rotations by +-1..rotations (RotateGuess) of each new incumbent
    int patience = 0;    // search: rounds in a row without a better plan that end it
    unsigned next_seed = 1;  // search: the seed of the next random start
  };

  // The rounds (initial_guess.hpp): kMoveBatch time-shifted copies of the incumbent (the
  // best plan so far, ties to the lowest index) and, in the search, its kicks, `randoms` new
  // random starts and, when the incumbent is new, its whole-horizon moves (rotations,
  // mirrors, side flips, as configured), solved on the primary backend and appended to
  // `out`. Deterministic: a round depends only on the outcomes of the rounds before it, never
  // on which thread solved what or how fast. Returns the stop reason (docs/plan.md).
  const char* SolveRounds(const std::string& solver, const PlanningProblem& problem,
                          RoundRule rule, const SolveOptions& options, const Clocks& clocks,
                          std::vector<Outcome>& out) {
    const std::string primary = solver == "auto" ? config.auto_solver : solver;
    auto cut = [&](int first) {
      for (int i = first; i < static_cast<int>(out.size()); ++i)
        if (!out[i].result) return true;
      return false;
    };
    if (cut(0)) return clocks.Reason();
    int best = BestIndex(out, 0, -1);
    if (best < 0 && !rule.search) return "starts";  // nothing to refine
    bool fresh = true;
    int quiet = 0;  // rounds in a row without a better plan
    for (int round = 0, done = 0;; ++round) {
      int moves = 0, kicks = 0, randoms = 0;
      std::vector<InitialGuess> whole;  // the whole-horizon moves of a new incumbent
      if (rule.search) {
        if (quiet >= rule.patience) return "converged";
        const int room = kMaxSearchSolves - static_cast<int>(out.size());
        if (room <= 0) return "starts";
        moves = best < 0 || problem.K < 2 ? 0 : std::min(kMoveBatch, room);
        kicks = best < 0 ? 0 : std::min(rule.kicks, room - moves);
        randoms = std::min(best < 0 ? kMoveBatch + rule.kicks + rule.randoms : rule.randoms, room - moves - kicks);
        if (fresh && best >= 0) {
          if (rule.flips) whole = FlipGuesses(problem, out[best].result->traj);
          if (problem.K >= 2)
            for (int r = 1; r <= rule.rotations; ++r)
              for (int sign : {1, -1}) whole.push_back(RotateGuess(problem, out[best].result->traj.controls, sign * r));
          if (rule.mirrors)
            for (InitialGuess& g : MirrorGuesses(problem, out[best].result->traj.controls)) whole.push_back(std::move(g));
          whole.resize(std::min<size_t>(whole.size(), std::max(0, room - moves - kicks - randoms)));
        }
        if (moves + kicks + randoms + static_cast<int>(whole.size()) == 0) return "converged";
      } else {
        if (done >= rule.moves) return "starts";
        moves = std::min(kMoveBatch, rule.moves - done);
      }
      if (clocks.Expired()) return clocks.Reason();
      std::vector<InitialGuess> guesses;
      for (int k = 0; k < moves; ++k)
        guesses.push_back(ShiftGuess(problem, out[best].result->traj.controls, round, k, fresh));
      for (int k = 0; k < kicks; ++k)
        guesses.push_back(KickGuess(problem, out[best].result->traj.controls, rule.next_kick++));
      for (int k = 0; k < randoms; ++k) guesses.push_back(MakeGuess(problem, "random", rule.next_seed++));
      for (InitialGuess& g : whole) guesses.push_back(std::move(g));
      const int first = static_cast<int>(out.size());
      const int n = static_cast<int>(guesses.size());
      out.resize(first + n);
      SolveBatch(primary, problem, guesses, options, clocks, first, out.data() + first);
      const int before_index = best;
      best = BestIndex(out, first, best);
      if (before_index < 0) {
        fresh = best >= 0;
      } else {
        const double before = out[before_index].result->cost;
        fresh = out[best].result->cost < before - 1e-9 * (1 + std::abs(before));
      }
      quiet = fresh ? 0 : quiet + 1;
      done += n;
      if (cut(first)) return clocks.Reason();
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
  // The anytime search, or a fixed number of solves (docs/request.md "The search"): by
  // default only on the riccati backend (an Ipopt solve costs about a hundred riccati ones,
  // so a search there would end by its budget, and its plan depend on the machine's speed).
  const std::string primary = request.solver == "auto" ? config.auto_solver : request.solver;
  const bool search = !request.warm_start && request.starts == 1 &&
                      (request.search_ms.has_value() ||
                       (request.initial_guess == "auto" && primary == "riccati"));
  std::vector<InitialGuess> guesses;
  RoundRule rule;
  if (search) {
    rule.search = true;
    rule.randoms = config.search_randoms;
    rule.kicks = config.search_kicks;
    rule.patience = config.search_patience;
    rule.flips = config.search_flips;
    rule.mirrors = config.search_mirrors;
    rule.rotations = config.search_rotations;
    const int first = std::max(1, config.search_first);
    unsigned seed = 1;
    if (request.initial_guess == "auto") {
      guesses.push_back(MakeGuess(problem, "interpolate"));
      if (first > 1) guesses.push_back(MakeGuess(problem, "zero"));
    } else {
      guesses.push_back(MakeGuess(problem, request.initial_guess, 0));
    }
    while (static_cast<int>(guesses.size()) < first) guesses.push_back(MakeGuess(problem, "random", seed++));
    if (config.search_detours)
      for (InitialGuess& g : DetourGuesses(problem)) guesses.push_back(std::move(g));
    rule.next_seed = seed;
  } else {
    const StartSchedule schedule =
        request.warm_start ? ScheduleStarts(request.starts, problem.K)
                           : ScheduleStarts(TotalStarts(request.initial_guess, request.starts), problem.K);
    rule.moves = schedule.moves;
    if (request.warm_start) {
      guesses.push_back(GuessFromWarmStart(problem, *request.warm_start));
      for (int i = 1; i < schedule.first; ++i) guesses.push_back(MakeGuess(problem, "random", i));
    } else {
      guesses = MakeInitialGuesses(problem, request.initial_guess, request.starts);
    }
  }
  SolveOptions options;
  options.deadline = deadline;
  options.max_iterations = request.max_iterations.value_or(config.max_iterations);
  options.tolerance = config.tolerance;

  const auto search_start = Clock::now();
  Clocks clocks;
  clocks.deadline = deadline;
  if (search || request.search_ms) {
    const double budget = request.search_ms.value_or(config.default_search_ms);
    clocks.budget_end = search_start + std::chrono::microseconds(static_cast<long long>(budget * 1e3));
  }
  std::vector<Impl::Outcome> outcomes;
  SolveStarts(request.solver, problem, guesses, options, clocks, outcomes);
  if (needs_ipopt) {
    return Plan::Failure(Status::kInternalError,
                         "planner: this solve needs the Ipopt fallback, which this planner may not run");
  }
  const char* stop = SolveRounds(request.solver, problem, rule, options, clocks, outcomes);
  const double search_ms = Ms(Clock::now() - search_start);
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
  plan.model = request.model_definition ? std::string("model_definition") : request.model;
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
  plan.details.search_ms = search_ms;
  plan.details.stop_reason = stop;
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
