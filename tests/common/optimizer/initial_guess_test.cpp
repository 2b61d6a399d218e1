#include <gtest/gtest.h>

#include "optimizer/initial_guess.hpp"
#include "scenarios.hpp"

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
  EXPECT_EQ(MakeInitialGuesses(p, "auto", 10).size(), 10u);
  EXPECT_EQ(MakeInitialGuesses(p, "zero", 3).size(), 3u);
  EXPECT_EQ(MakeInitialGuesses(p, "zero", 3)[0].label, "zero");
  EXPECT_THROW(MakeInitialGuesses(p, "magic", 1), std::invalid_argument);
}

}  // namespace
}  // namespace tlqr
