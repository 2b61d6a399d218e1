#pragma once
/// @file initial_guess.hpp
/// Initial guesses for the trajectory optimizer (INTERFACE.md `initial_guess`, `starts`,
/// `warm_start`). Every strategy is deterministic and the same for every model.
///
///  - "zero": the paper's all-zero controls, states from the rollout. Degenerate for the car
///    (at zero speed steering has no effect): a stationary point when the goal is sideways.
///  - "interpolate": states on the straight line from start to goal, controls fitted to
///    them by damped least squares around a non-zero cruise control (so never degenerate).
///  - "random": a rollout of smooth pseudo-random controls within the bounds (seeded).
///  - "auto": max(starts, kAutoStarts) guesses: "interpolate", "zero", then "random" with
///    seeds 1, 2, ... (several starts, so never the degenerate zero guess alone).

#include <string_view>
#include <vector>

#include "optimizer/problem.hpp"
#include "optimizer/trajectory_optimizer.hpp"

namespace tlqr {

/// How many guesses "auto" solves at least.
inline constexpr int kAutoStarts = 4;

/// Whether `name` is one of the strategies above.
bool IsGuessStrategy(std::string_view name);

/// The guesses to solve: for "auto" as above; otherwise `starts` guesses, the strategy's
/// own first, then "random" ones with seeds 1..starts-1.
/// @throws std::invalid_argument for an unknown strategy or starts < 1.
std::vector<InitialGuess> MakeInitialGuesses(const PlanningProblem& problem,
                                             std::string_view strategy, int starts);

/// One guess of a named strategy; `seed` matters only for "random".
InitialGuess MakeGuess(const PlanningProblem& problem, std::string_view strategy,
                       unsigned seed = 0);

/// A guess from the request's explicit warm start (validated dimensions).
InitialGuess GuessFromWarmStart(const PlanningProblem& problem, const WarmStart& warm);

}  // namespace tlqr
