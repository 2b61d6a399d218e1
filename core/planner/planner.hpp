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

  /// Solves started so far (each initial guess on each backend counts once).
  long solves() const;

  /// After Solve() with config.ipopt false: an "auto" solve needed the Ipopt fallback, so
  /// the plan returned is not the answer (solve the request where Ipopt may run).
  bool NeedsIpopt() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Validation only (the model name and every rule of validate.hpp).
StatusMessage ValidateRequest(const Request& request);

}  // namespace tlqr
