#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tlqr/optimizer/initial_guess.hpp"
#include "tlqr/scenarios/scenarios.hpp"

namespace tlqr {
namespace {

TEST(InitialGuess, EveryStrategyHasTheProblemsShapeAndRespectsControlBounds) {
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  for (const char* s : kInitialGuessNames) {
    const InitialGuess g = MakeGuess(p, s, 3);
    ASSERT_EQ(g.traj.states.cols(), p.K + 1) << s;
    ASSERT_EQ(g.traj.controls.cols(), p.K) << s;
    EXPECT_EQ((g.traj.states.col(0) - p.x0).norm(), 0.0) << s;
    for (int t = 0; t < p.K; ++t) {
      EXPECT_TRUE((g.traj.controls.col(t).array() >= p.u_min.array()).all()) << s;
      EXPECT_TRUE((g.traj.controls.col(t).array() <= p.u_max.array()).all()) << s;
    }
  }
}

TEST(InitialGuess, InterpolationEndsAtTheGoalAndIsNotDegenerate) {
  const PlanningProblem p = BuildProblem(testing::SidewaysRequest());
  const InitialGuess g = MakeGuess(p, "interpolate");
  EXPECT_LT((g.traj.states.col(p.K) - p.xg).norm(), 1e-12);
  EXPECT_GT(g.traj.controls.row(0).cwiseAbs().minCoeff(), 1e-3);  // speed never zero
}

TEST(InitialGuess, RandomGuessesAreDeterministicAndDiverse) {
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const InitialGuess a = MakeGuess(p, "random", 5), b = MakeGuess(p, "random", 5);
  const InitialGuess c = MakeGuess(p, "random", 6);
  EXPECT_EQ((a.traj.controls - b.traj.controls).norm(), 0.0);
  EXPECT_GT((a.traj.controls - c.traj.controls).norm(), 0.1);
}

TEST(InitialGuess, AutoSolvesSeveralStartsNeverTheZeroGuessAlone) {
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const auto guesses = MakeInitialGuesses(p, "auto", 1);
  ASSERT_EQ(static_cast<int>(guesses.size()), kAutoStarts);
  EXPECT_EQ(guesses[0].label, "interpolate");
  EXPECT_EQ(MakeInitialGuesses(p, "auto", 4).size(), 4u);
  // Beyond kAutoStarts, ceil(3/8) of the starts are guesses and the rest refinement moves.
  EXPECT_EQ(MakeInitialGuesses(p, "auto", 10).size(), 4u);
  EXPECT_EQ(MakeInitialGuesses(p, "random", 32).size(), 12u);
  EXPECT_EQ(MakeInitialGuesses(p, "zero", 3).size(), 3u);
  EXPECT_EQ(MakeInitialGuesses(p, "zero", 3)[0].label, "zero");
  EXPECT_THROW(MakeInitialGuesses(p, "magic", 1), std::invalid_argument);
}

TEST(InitialGuess, ScheduleSplitsLargeStartCountsIntoGuessesAndMoves) {
  for (int total : {1, 2, 3, 4}) {
    EXPECT_EQ(ScheduleStarts(total, 20).first, total);  // starts: 1 and "auto" unchanged
    EXPECT_EQ(ScheduleStarts(total, 20).moves, 0);
  }
  EXPECT_EQ(ScheduleStarts(5, 20).first, 4);
  EXPECT_EQ(ScheduleStarts(5, 20).moves, 1);
  EXPECT_EQ(ScheduleStarts(32, 20).first, 12);
  EXPECT_EQ(ScheduleStarts(32, 20).moves, 20);
  EXPECT_EQ(ScheduleStarts(256, 20).first, 96);
  EXPECT_EQ(ScheduleStarts(32, 1).first, 32);  // K = 1: nothing to shift in time
  EXPECT_EQ(ScheduleStarts(32, 1).moves, 0);
  EXPECT_EQ(TotalStarts("auto", 1), kAutoStarts);
  EXPECT_EQ(TotalStarts("auto", 9), 9);
  EXPECT_EQ(TotalStarts("zero", 1), 1);
}

TEST(InitialGuess, ShiftMovesTheControlsOneStepInTimeAndKeepsTheBounds) {
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const int K = p.K;
  Eigen::MatrixXd u(p.nu(), K);
  for (int t = 0; t < K; ++t) u.col(t) << 0.01 * t, -0.02 * t;  // distinct, within bounds
  // Fresh incumbent: whole horizon one step earlier, then one step later.
  const InitialGuess earlier = ShiftGuess(p, u, 0, 0, true);
  const InitialGuess later = ShiftGuess(p, u, 0, 1, true);
  for (int t = 0; t + 1 < K; ++t) EXPECT_EQ(earlier.traj.controls(0, t), 0.01 * (t + 1)) << t;
  EXPECT_EQ(earlier.traj.controls(0, K - 1), 0.01 * (K - 1));
  EXPECT_EQ(later.traj.controls(0, 0), 0.0);
  for (int t = 1; t < K; ++t) EXPECT_EQ(later.traj.controls(1, t), -0.02 * (t - 1)) << t;
  EXPECT_LT((later.traj.states - Rollout(p, later.traj.controls)).cwiseAbs().maxCoeff(), 1e-15);
  // Otherwise: a prefix or suffix shifted by one step; every control is one of the
  // incumbent's, neighbours in time, deterministic per (round, k), different across k.
  int changed_total = 0;
  for (int k = 0; k < 8; ++k) {
    const InitialGuess a = ShiftGuess(p, u, 3, k, false), b = ShiftGuess(p, u, 3, k, false);
    EXPECT_EQ((a.traj.controls - b.traj.controls).norm(), 0.0);
    int changed = 0;
    for (int t = 0; t < K; ++t) {
      const double step = a.traj.controls(0, t) / 0.01;
      EXPECT_NEAR(step, std::round(step), 1e-9);
      EXPECT_LE(std::abs(step - t), 1.0 + 1e-9) << t;
      changed += std::abs(step - t) > 0.5;
    }
    EXPECT_GT(changed, 0) << k;
    changed_total += changed;
  }
  EXPECT_GT(changed_total, 8);
  // Clamped into the bounds.
  const Eigen::MatrixXd big = Eigen::MatrixXd::Constant(p.nu(), K, 10.0);
  const InitialGuess c = ShiftGuess(p, big, 0, 0, true);
  for (int t = 0; t < K; ++t) EXPECT_TRUE((c.traj.controls.col(t).array() <= p.u_max.array()).all());
}

// Detour guesses: one per choice of side of each obstacle in the way of the straight line,
// none when nothing is in the way. Checked on the geometry: the path at the obstacle's
// position along the line is on the chosen side, outside the circle.
TEST(InitialGuess, DetourGuessesPassEachObstacleInTheWayOnEachSide) {
  Request r = testing::PaperRequest();  // the line from (-1.5, 0.5) to (-0.5, 1) passes (-1, 0.75)
  EXPECT_TRUE(DetourGuesses(BuildProblem(r)).empty());
  r.obstacles = {{{-1.0, 2.0}, 0.1}};  // far off the line
  EXPECT_TRUE(DetourGuesses(BuildProblem(r)).empty());
  r.obstacles = {{{-1.0, 0.75}, 0.1}};
  const PlanningProblem p = BuildProblem(r);
  const std::vector<InitialGuess> guesses = DetourGuesses(p);
  ASSERT_EQ(guesses.size(), 2u);
  const Eigen::Vector2d normal = Eigen::Vector2d(-0.5, 1.0).normalized();  // left of the line
  double sides[2];
  for (int i = 0; i < 2; ++i) {
    const InitialGuess& g = guesses[i];
    ASSERT_EQ(g.traj.states.cols(), p.K + 1);
    EXPECT_EQ((g.traj.states.col(0) - p.x0).norm(), 0.0);
    EXPECT_LT((g.traj.states.col(p.K) - p.xg).norm(), 1e-12);
    const Eigen::Vector2d mid(g.traj.states(0, p.K / 2), g.traj.states(1, p.K / 2));
    const Eigen::Vector2d off = mid - Eigen::Vector2d(-1.0, 0.75);
    EXPECT_GT(off.norm(), 0.1) << i;
    sides[i] = off.dot(normal);
    for (int t = 0; t < p.K; ++t) {
      EXPECT_TRUE((g.traj.controls.col(t).array() >= p.u_min.array()).all());
      EXPECT_TRUE((g.traj.controls.col(t).array() <= p.u_max.array()).all());
    }
  }
  EXPECT_GT(sides[0], 0.1);
  EXPECT_LT(sides[1], -0.1);
  r.obstacles = {{{-1.25, 0.625}, 0.05}, {{-1.0, 0.75}, 0.05}, {{-0.75, 0.875}, 0.05}, {{-0.6, 0.95}, 0.02}};
  EXPECT_EQ(DetourGuesses(BuildProblem(r)).size(), 8u) << "at most kMaxDetourObstacles = 3 obstacles";
}

// The side on which a path passes an obstacle, computed here from the geometry alone: the
// sign of the cross product of the path's direction at its closest approach with the vector
// from the path to the centre (+1: the centre on the left, the path passes on its right).
struct Passing {
  int side = 0;
  double distance = INFINITY;
  int step = 0;
};
Passing PassingSide(const Eigen::MatrixXd& x, const Eigen::Vector2d& c) {
  Passing pass;
  for (int t = 0; t < x.cols(); ++t) {
    const double d = (Eigen::Vector2d(x(0, t), x(1, t)) - c).norm();
    if (d < pass.distance) pass.distance = d, pass.step = t;
  }
  const int a = std::max(0, pass.step - 1), b = std::min<int>(x.cols() - 1, pass.step + 1);
  const Eigen::Vector2d dir(x(0, b) - x(0, a), x(1, b) - x(1, a));
  const Eigen::Vector2d to(c.x() - x(0, pass.step), c.y() - x(1, pass.step));
  const double cross = dir.x() * to.y() - dir.y() * to.x();
  pass.side = cross > 0 ? 1 : cross < 0 ? -1 : 0;
  return pass;
}

// Side flips: one guess per obstacle the incumbent passes near, passing it on the other side
// (checked on the geometry, PassingSide), outside the circle, from the same start, the rest
// of the path where it was; none when no obstacle is near.
TEST(InitialGuess, FlipGuessesPassTheObstacleOnTheOtherSide) {
  Request r = testing::PaperRequest();
  r.obstacles = {{{-1.0, 0.75}, 0.1}};
  const PlanningProblem p = BuildProblem(r);
  const Eigen::Vector2d c(-1.0, 0.75);
  for (const InitialGuess& incumbent : DetourGuesses(p)) {
    const Passing before = PassingSide(incumbent.traj.states, c);
    ASSERT_NE(before.side, 0);
    const std::vector<InitialGuess> flips = FlipGuesses(p, incumbent.traj);
    ASSERT_EQ(flips.size(), 1u) << incumbent.label;
    const InitialGuess& g = flips[0];
    ASSERT_EQ(g.traj.states.cols(), p.K + 1);
    ASSERT_EQ(g.traj.controls.cols(), p.K);
    const Passing after = PassingSide(g.traj.states, c);
    EXPECT_EQ(after.side, -before.side) << incumbent.label;
    EXPECT_GT(after.distance, 0.1) << "outside the circle";
    EXPECT_EQ((g.traj.states.col(0) - p.x0).norm(), 0.0);
    EXPECT_EQ(g.traj.states.row(2), incumbent.traj.states.row(2)) << "only the position moves";
    for (int t = 0; t < p.K; ++t) {
      EXPECT_TRUE((g.traj.controls.col(t).array() >= p.u_min.array()).all());
      EXPECT_TRUE((g.traj.controls.col(t).array() <= p.u_max.array()).all());
    }
  }
  // No obstacle near the path: no flip.
  r.obstacles = {{{-1.0, 2.0}, 0.1}};
  const PlanningProblem far = BuildProblem(r);
  EXPECT_TRUE(FlipGuesses(far, MakeGuess(far, "interpolate").traj).empty());
  r.obstacles.clear();
  const PlanningProblem none = BuildProblem(r);
  EXPECT_TRUE(FlipGuesses(none, MakeGuess(none, "interpolate").traj).empty());
  // Three obstacles on the line (a slalom): one flip each, each passing its obstacle on the
  // other side; the nearest first.
  Request sl = testing::PaperRequest();
  sl.start = {0, 0, 0};
  sl.goal = {2.4, 0, 0};
  sl.horizon = 30;
  sl.dt = 0.5;
  sl.obstacles = {{{0.6, 0.1}, 0.15}, {{1.2, -0.04}, 0.15}, {{1.8, 0.2}, 0.15}, {{1.2, 1.0}, 0.15}};
  const PlanningProblem slalom = BuildProblem(sl);
  const InitialGuess line = MakeGuess(slalom, "interpolate");
  const std::vector<InitialGuess> flips = FlipGuesses(slalom, line.traj);
  ASSERT_EQ(flips.size(), 3u) << "the fourth obstacle is 1 m off the path";
  const int order[3] = {1, 0, 2};  // the line's steps pass at 0.04, 0.108 and 0.204 m
  for (int i = 0; i < 3; ++i) {
    const CircleObstacle& o = slalom.obstacles[order[i]];
    EXPECT_EQ(flips[i].label, "flip#" + std::to_string(order[i]));
    const Eigen::Vector2d center(o.cx, o.cy);
    EXPECT_EQ(PassingSide(flips[i].traj.states, center).side, -PassingSide(line.traj.states, center).side) << i;
    EXPECT_GT(PassingSide(flips[i].traj.states, center).distance, o.radius) << i;
  }
  // The flip of the obstacle at x = 1.2 moves the steps within 3.5 x 0.24 m of it along the
  // path (0.08 m a step), not those before x = 0.36 or after x = 2.04.
  for (int t : {1, 4, 26, 30})
    EXPECT_EQ((flips[0].traj.states.col(t) - line.traj.states.col(t)).norm(), 0.0) << t;
  for (int t : {5, 15, 25}) EXPECT_GT((flips[0].traj.states.col(t) - line.traj.states.col(t)).norm(), 0.0) << t;
}

// Mirror moves on the car (Euler step, closed forms): (v, phi) -> (-v, -phi) keeps every
// heading increment (v tan phi) and drives each step the other way along the same heading,
// so the headings are the incumbent's and the positions its path reflected through the
// start. Time-reversed with v mirrored: u'_t = (-v_{K-1-t}, phi_{K-1-t}).
TEST(InitialGuess, MirrorGuessesReverseTheManoeuvre) {
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const InitialGuess incumbent = MakeGuess(p, "random", 7);
  const Eigen::MatrixXd& u = incumbent.traj.controls;
  const std::vector<InitialGuess> mirrors = MirrorGuesses(p, u);
  ASSERT_EQ(mirrors.size(), 7u) << "nu = 2: 3 masks in time order, 4 reversed";
  const InitialGuess both = MirrorGuess(p, u, 3u, false);
  EXPECT_EQ(both.traj.controls, mirrors[2].traj.controls);
  const Eigen::MatrixXd& x = incumbent.traj.states;
  for (int t = 0; t <= p.K; ++t) {
    EXPECT_NEAR(both.traj.states(2, t), x(2, t), 1e-12) << t;
    EXPECT_NEAR(both.traj.states(0, t), 2 * p.x0(0) - x(0, t), 1e-12) << t;
    EXPECT_NEAR(both.traj.states(1, t), 2 * p.x0(1) - x(1, t), 1e-12) << t;
  }
  const InitialGuess back = MirrorGuess(p, u, 1u, true);
  EXPECT_EQ(back.traj.controls, mirrors[4].traj.controls);
  for (int t = 0; t < p.K; ++t) {
    EXPECT_EQ(back.traj.controls(0, t), -u(0, p.K - 1 - t)) << t;
    EXPECT_EQ(back.traj.controls(1, t), u(1, p.K - 1 - t)) << t;
  }
  EXPECT_EQ(MirrorGuess(p, u, 0u, true).traj.controls, u.rowwise().reverse());
  for (const InitialGuess& g : mirrors) {
    EXPECT_LT((Rollout(p, g.traj.controls) - g.traj.states).cwiseAbs().maxCoeff(), 1e-12) << g.label;
    EXPECT_GT((g.traj.controls - u).norm(), 0.1) << g.label;
  }
}

// Rotations: u'_t = u_{(t + shift) mod K}; a rotation by K is none, by 1 then -1 neither.
TEST(InitialGuess, RotateGuessesMoveStepsFromOneEndToTheOther) {
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const Eigen::MatrixXd u = MakeGuess(p, "random", 3).traj.controls;
  const InitialGuess one = RotateGuess(p, u, 1), minus = RotateGuess(p, u, -1);
  for (int t = 0; t + 1 < p.K; ++t) EXPECT_EQ(one.traj.controls.col(t), u.col(t + 1)) << t;
  EXPECT_EQ(one.traj.controls.col(p.K - 1), u.col(0));
  EXPECT_EQ(minus.traj.controls.col(0), u.col(p.K - 1));
  EXPECT_EQ(RotateGuess(p, one.traj.controls, -1).traj.controls, u);
  EXPECT_EQ(RotateGuess(p, u, p.K).traj.controls, u);
  EXPECT_LT((Rollout(p, one.traj.controls) - one.traj.states).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(InitialGuess, KicksAreDeterministicBoundedAndNearTheIncumbent) {
  const PlanningProblem p = BuildProblem(testing::PaperRequest());
  const Eigen::MatrixXd u = MakeGuess(p, "interpolate").traj.controls;
  const InitialGuess a = KickGuess(p, u, 3), b = KickGuess(p, u, 3), c = KickGuess(p, u, 4);
  EXPECT_EQ(a.traj.controls, b.traj.controls);
  EXPECT_NE(a.traj.controls, c.traj.controls);
  EXPECT_GT((a.traj.controls - u).norm(), 0.0);
  for (int t = 0; t < p.K; ++t) {
    // Within the bounds, and at most kKickScale of the half-range away from the incumbent.
    EXPECT_TRUE((a.traj.controls.col(t).array() >= p.u_min.array()).all());
    EXPECT_TRUE((a.traj.controls.col(t).array() <= p.u_max.array()).all());
    const Eigen::ArrayXd half = 0.5 * (p.u_max - p.u_min).array();
    EXPECT_TRUE(((a.traj.controls.col(t) - u.col(t)).array().abs() <= kKickScale * half + 1e-12).all());
  }
  EXPECT_LT((Rollout(p, a.traj.controls) - a.traj.states).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace tlqr
