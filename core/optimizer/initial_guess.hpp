#pragma once
/// @file initial_guess.hpp
/// Initial guesses for the trajectory optimizer (`initial_guess`, `starts`, `warm_start`
/// of docs/request.md; docs/problem.md, initial guesses). Every strategy is deterministic
/// and the same for every model.
///
///  - "zero": the paper's all-zero controls, states from the rollout. Degenerate for the car
///    (at zero speed steering has no effect): a stationary point when the goal is sideways.
///  - "interpolate": states on the straight line from start to goal, controls fitted to
///    them by damped least squares around a non-zero cruise control (so never degenerate).
///  - "random": a rollout of smooth pseudo-random controls within the bounds (seeded).
///  - "auto": max(starts, kAutoStarts) starts: "interpolate", "zero", then "random" with
///    seeds 1, 2, ... (several starts, so never the degenerate zero guess alone).
///
/// Starts beyond kAutoStarts are split (ScheduleStarts): the first ~3/8 are guesses as above,
/// the rest are refinement moves of an iterated local search (the planner runs them): in
/// rounds of kMoveBatch, each move re-solves the best plan found so far with its controls
/// shifted one step in time over part of the horizon (ShiftGuess). Local optima of these
/// problems differ mostly in *when* a manoeuvre happens (a gradient method cannot move a
/// control feature from one step to the next); a time shift does exactly that and the
/// re-solve lands in the neighbouring optimum. Nothing in it depends on the model: it acts on
/// the control sequence and the dynamics roll the states out.
///
/// The anytime search (docs/request.md "The search") adds kicks (KickGuess) and, for each new
/// incumbent, whole-horizon moves: cyclic rotations (RotateGuess), mirrors in time order and
/// reversed (MirrorGuesses), and optionally side flips around obstacles (FlipGuesses).

#include <string_view>
#include <vector>

#include "tlqr/problem/problem.hpp"
#include "tlqr/optimizer/trajectory_optimizer.hpp"

namespace tlqr {

/// How many guesses "auto" solves at least.
inline constexpr int kAutoStarts = 4;

/// Refinement moves are solved in rounds of this many (the same whatever the threads).
inline constexpr int kMoveBatch = 4;

/// Whether `name` is one of the strategies above.
bool IsGuessStrategy(std::string_view name);

/// How many solves a request makes: max(starts, kAutoStarts) for "auto", else starts.
int TotalStarts(std::string_view strategy, int starts);

/// How `total` solves are spent on a horizon of K steps: `first` initial guesses, then
/// `moves` refinement moves. total <= kAutoStarts (or K < 2): all are first guesses; else
/// first = max(kAutoStarts, ceil(3 total / 8)), e.g. 32 = 12 guesses + 20 moves (5 rounds).
struct StartSchedule {
  int first = 0, moves = 0;
};
StartSchedule ScheduleStarts(int total, int K);

/// The first guesses to solve: ScheduleStarts(TotalStarts(strategy, starts), K).first of
/// them; for "auto" as above, otherwise the strategy's own first, then "random" ones with
/// seeds 1, 2, ...
/// @throws std::invalid_argument for an unknown strategy or starts < 1.
std::vector<InitialGuess> MakeInitialGuesses(const PlanningProblem& problem,
                                             std::string_view strategy, int starts);

/// Refinement move `k` (0-based) of round `round` from the controls of the incumbent plan:
/// the controls shifted one step in time over a segment, clamped, states rolled out.
///  - fresh (the incumbent is new since the last round), k = 0: the whole horizon one step
///    earlier (u'_t = u_{t+1}, the last control repeated); k = 1: one step later (u'_t =
///    u_{t-1}, the first repeated);
///  - otherwise: two distinct pseudo-random steps a < b (seeded by round and k); the segment
///    [0, b] or [a, K-1] (one pseudo-random bit) shifted one step earlier or later (another).
/// @pre K >= 2.
InitialGuess ShiftGuess(const PlanningProblem& problem, const Eigen::MatrixXd& controls,
                        int round, int k, bool fresh);

/// A kick of the incumbent (iterated local search): its controls plus kKickScale times the
/// deviation from mid-bounds of the smooth pseudo-random controls of `seed` (a seed family
/// of its own), clamped, states rolled out. It leaves the incumbent's basin while keeping
/// most of its shape.
inline constexpr double kKickScale = 0.3;
InitialGuess KickGuess(const PlanningProblem& problem, const Eigen::MatrixXd& controls, unsigned seed);

/// At most this many obstacles get detour guesses (2^n guesses).
inline constexpr int kMaxDetourObstacles = 3;

/// Homotopy-style starts for obstacle problems: for the obstacles in the way of the straight
/// line from start to goal (their circle, widened by half its radius, meets the segment;
/// the first kMaxDetourObstacles along it), one guess per choice of side: the positions
/// follow the polyline from the start through a waypoint 1.6 radii beside each obstacle, on
/// the chosen side, to the goal (evenly by arc length), the other states the straight line,
/// the controls fitted to them as for "interpolate". Empty when no obstacle is in the way.
/// Model-independent: the planar position is the first two states (docs/models.md).
std::vector<InitialGuess> DetourGuesses(const PlanningProblem& problem);

/// At most this many obstacles get a side flip of one incumbent (FlipGuesses).
inline constexpr int kMaxFlipObstacles = 3;
/// An obstacle is flipped when the incumbent's path comes within this many radii of its
/// centre (its clearance is below twice the radius).
inline constexpr double kFlipReach = 3.0;

/// Side-changing moves: for each obstacle the incumbent passes near (closest approach of its
/// planar position within kFlipReach radii of the centre; the nearest kMaxFlipObstacles by
/// clearance over radius, ties to the lower obstacle index), one guess that passes it on the
/// other side. At the closest approach p* (step t*, at distance d from the centre c) the
/// path moves to q = c - (p* - c)/d * max(d, 1.6 r), the mirror point across the centre; the
/// steps within 1.5 max(d, 1.6 r) of t* along the path's arc length move by q - p*, the next
/// 2 max(d, 1.6 r) of arc length by a raised-cosine fraction of it, the rest (and x_0) stay.
/// The other states are the incumbent's, the controls fitted to the states as for
/// "interpolate". Empty without obstacles. Model-independent (the planar position is the
/// first two states).
std::vector<InitialGuess> FlipGuesses(const PlanningProblem& problem, const Trajectory& incumbent);

/// Reversal moves from the incumbent's controls u, over the whole horizon: for every choice
/// of a set S of controls (a bit mask, the controls in it mirrored about mid-bounds,
/// u_j' = u_min_j + u_max_j - u_j) with the time order kept (S not empty) or reversed
/// (u'_t from u_{K-1-t}; S may be empty), one guess, clamped, states rolled out: 2^(nu+1) - 1
/// guesses for nu <= kMaxMirrorControls, none beyond. For the car, S = {v} reversed drives the
/// incumbent's path backwards in time: for a start and goal related by a half turn (a U-turn)
/// it is the incumbent's twin manoeuvre, forward where it reversed, on the other side of the
/// corridor; S = {v, phi} turns the heading the same way driving the other way; S = {phi}
/// turns the other way.
inline constexpr int kMaxMirrorControls = 2;
InitialGuess MirrorGuess(const PlanningProblem& problem, const Eigen::MatrixXd& controls, unsigned mask, bool reversed);
std::vector<InitialGuess> MirrorGuesses(const PlanningProblem& problem, const Eigen::MatrixXd& controls);

/// A cyclic rotation of the incumbent's controls in time: u'_t = u_{(t + shift) mod K},
/// states rolled out. Where a shift (ShiftGuess) moves the whole manoeuvre one step, a
/// rotation moves the steps that leave one end of the horizon to the other: for the car, a
/// reversing step at the start becomes one at the end.
InitialGuess RotateGuess(const PlanningProblem& problem, const Eigen::MatrixXd& controls, int shift);

/// One guess of a named strategy; `seed` matters only for "random".
InitialGuess MakeGuess(const PlanningProblem& problem, std::string_view strategy,
                       unsigned seed = 0);

/// A guess from the request's explicit warm start (validated dimensions).
InitialGuess GuessFromWarmStart(const PlanningProblem& problem, const WarmStart& warm);

}  // namespace tlqr
