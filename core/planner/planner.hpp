#pragma once
/// @file planner.hpp
/// The T-LQR planner: request in, plan out. Validates the request, optimizes the nominal
/// trajectory from one or more initial guesses, computes the TV-LQR gain schedule
/// (docs/problem.md: the trajectory planning problem, the tracking LQR) and, when asked,
/// the predicted tracking covariance (Lemma 1).
///
/// A Planner owns one Ipopt optimizer and one riccati optimizer per solver thread and reuses
/// them; it is not thread-safe (one per thread). The starts of a request run on the
/// planner's solver threads when the backend is riccati; Ipopt solves are serialized
/// process-wide (Debian's sequential MUMPS), so parallel Ipopt solves need one Planner per
/// process. The chosen plan is the best feasible one, ties broken by the lowest start index,
/// whatever the number of threads. Without `starts` and `warm_start` the request gets the
/// anytime search (docs/request.md "The search"): batches of solves, each batch decided by
/// the outcomes of the ones before it, until it converges, reaches kMaxSearchSolves or runs
/// out of time; the plan's stop_reason says which.

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "tlqr/types/plan.hpp"
#include "tlqr/types/request.hpp"

namespace tlqr {

struct PlanningProblem;

/// A request that passed ValidateRequest(), with the planning problem it states built once
/// (its model made once): what a server's intake hands on to its solvers, so that no later
/// step checks or builds it again. Immutable; shared by the threads that solve it.
class ValidRequest {
 public:
  const Request& request() const { return request_; }
  const PlanningProblem& problem() const { return *problem_; }

 private:
  friend StatusMessage ValidateRequest(const Request&, std::shared_ptr<const ValidRequest>&);
  friend std::shared_ptr<const ValidRequest> TrustValidated(Request);
  ValidRequest(Request request, std::shared_ptr<const PlanningProblem> problem)
      : request_(std::move(request)), problem_(std::move(problem)) {}
  Request request_;
  std::shared_ptr<const PlanningProblem> problem_;
};

/// What a planner that may not run Ipopt (PlannerConfig::ipopt false) learned before it
/// stopped for the Ipopt fallback (Planner::NeedsIpopt()): the outcome of each first start
/// on the Riccati backend. A planner that may run Ipopt continues from it (Solve() with
/// `from`): it solves only the fallback and what follows, and gives the plan that solving
/// the request from the start gives (the Riccati backend is deterministic), sooner.
struct HandOver {
  struct Start {
    bool tried = false;  ///< false: not tried (its turn came after the deadline)
    std::string backend;
    Status status = Status::kInternalError;
    std::string message;
    Eigen::MatrixXd states, controls;
    double cost = 0;
    int iterations = 0;
    double solve_time_ms = 0;
    int raw_code = 0;
    std::string raw_message;

    template <class Self, class V>
    static void VisitFields(Self& s, V&& v) {
      v("tried"_field, s.tried);
      v("backend"_field, s.backend);
      v("status"_field, s.status);
      v("message"_field, s.message);
      v("states"_field, s.states);
      v("controls"_field, s.controls);
      v("cost"_field, s.cost);
      v("iterations"_field, s.iterations);
      v("solve_time_ms"_field, s.solve_time_ms);
      v("raw_code"_field, s.raw_code);
      v("raw_message"_field, s.raw_message);
    }
  };
  std::vector<Start> starts;

  template <class Self, class V>
  static void VisitFields(Self& s, V&& v) {
    v("starts"_field, s.starts);
  }
};

struct PlannerConfig {
  /// Backend used when the request says "auto": "riccati" (falls back to Ipopt when it
  /// fails) or "ipopt".
  std::string auto_solver = "riccati";
  int max_iterations = 500;           ///< when the request gives none
  double tolerance = 1e-9;
  double default_deadline_ms = 0;     ///< 0 = no deadline unless the request gives one
  /// false: this planner never runs Ipopt (a server's in-process Riccati threads); an "auto"
  /// solve that would fall back to Ipopt stops there and NeedsIpopt() says so.
  bool ipopt = true;
  /// Threads that solve the starts of one request on the riccati backend, the caller
  /// included: 0 = one per hardware core (at most kMaxSolverThreads), 1 = no extra thread.
  /// Ipopt solves stay serialized. The plan does not depend on this number.
  int solver_threads = 0;
  /// The search (docs/request.md "The search"): its time budget when the request gives no
  /// search_ms, ms; the first guesses it solves in one batch (plus the detour guesses of
  /// obstacle problems); the kicks of the incumbent (KickGuess) and the new random starts of
  /// each round, beside kMoveBatch refinement moves; the rounds in a row without a better
  /// plan after which it has converged. Chosen by bench/start_search (docs/benchmarks.md).
  double default_search_ms = 50;
  int search_first = 12;
  int search_kicks = 4;
  int search_randoms = 0;
  int search_patience = 4;
  /// The detour guesses (DetourGuesses) in the first batch of an obstacle problem.
  bool search_detours = true;
  /// Side flips (FlipGuesses) of each new incumbent, in the round after it was found. Off:
  /// they changed no result of that table (docs/benchmarks.md), only added solves.
  bool search_flips = false;
  /// Reversal moves (MirrorGuesses) of each new incumbent, in the round after it was found
  /// (the U-turn of docs/benchmarks.md "Start search" needs them).
  bool search_mirrors = true;
  /// Cyclic rotations (RotateGuess) by +-1 .. +-search_rotations steps of each new incumbent
  /// (the car at K = 40 of the same table needs them).
  int search_rotations = 1;
};

inline constexpr int kMaxSolverThreads = 16;
/// The most solves one search runs (then it stops with stop_reason "starts").
inline constexpr int kMaxSearchSolves = 256;

namespace internal {
/// The number of solver threads that PlannerConfig::solver_threads = n gives.
int SolverThreadsFor(int n);
}  // namespace internal

class Planner {
 public:
  explicit Planner(PlannerConfig config = {});
  ~Planner();
  Planner(const Planner&) = delete;
  Planner& operator=(const Planner&) = delete;

  /// Plans. Never throws: every failure is a plan with a status and a message.
  /// `deadline` (e.g. set by a server when the request arrived) overrides the one that
  /// the request's deadline_ms implies from now, when it is earlier.
  Plan Solve(const Request& request,
             std::optional<std::chrono::steady_clock::time_point> deadline = std::nullopt);
  /// The same for a request validated already (ValidateRequest() with a ValidRequest): no
  /// check, no second build of its problem. The plan is the one Solve(valid.request()) gives.
  /// `from`: what another planner learned of this request before it handed it over
  /// (TakeHandOver()); its Riccati starts are not solved again.
  Plan Solve(const ValidRequest& valid,
             std::optional<std::chrono::steady_clock::time_point> deadline = std::nullopt,
             const HandOver* from = nullptr);

  /// Solves started so far (each initial guess on each backend counts once).
  long solves() const;

  /// After Solve() with config.ipopt false: an "auto" solve needed the Ipopt fallback, so
  /// the plan returned is not the answer (solve the request where Ipopt may run).
  bool NeedsIpopt() const;
  /// After Solve() with NeedsIpopt(): what it learned, for the planner that takes over.
  std::shared_ptr<const HandOver> TakeHandOver();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Validation only (the model name and every rule of validate.hpp).
StatusMessage ValidateRequest(const Request& request);

/// Validation, then the planning problem built from the request: `valid` is set when the
/// result is ok. A valid request whose problem cannot be built (which the rules above rule
/// out) gives internal_error with the message Planner::Solve() would give.
StatusMessage ValidateRequest(const Request& request, std::shared_ptr<const ValidRequest>& valid);

/// A request validated by another process of the same program (a server's front validated it
/// before sending it to its solver worker): its problem is built, nothing is checked.
/// @throws std::invalid_argument when the problem cannot be built.
std::shared_ptr<const ValidRequest> TrustValidated(Request request);

}  // namespace tlqr
