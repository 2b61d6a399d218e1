// One case per validation rule: the request is the paper scenario with one field broken; the
// message must name the field and say what to change.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "tlqr/planner/planner.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "tlqr/types/limits.hpp"
#include "tlqr/types/validate.hpp"

namespace tlqr {
namespace {

struct Rule {
  const char* name;
  std::function<void(Request&)> breaks;
  const char* field;  // the message starts with "<field>: "
  const char* fix;    // and contains this advice
};

const double kNaN = std::nan("");
const double kInf = INFINITY;

const Rule kRules[] = {
    {"UnknownModel", [](Request& r) { r.model = "boat"; }, "model", "use one of car"},
    {"UnknownModelParam", [](Request& r) { r.model_params["mass"] = 1; }, "model_params.mass", "wheelbase"},
    {"NonPositiveWheelbase", [](Request& r) { r.model_params["wheelbase"] = 0; }, "model_params.wheelbase", "from 0.001 to 1000"},
    {"StartWrongSize", [](Request& r) { r.start = {1, 2}; }, "start", "exactly 3"},
    {"StartNaN", [](Request& r) { r.start[1] = kNaN; }, "start[1]", "finite"},
    {"GoalInf", [](Request& r) { r.goal[0] = kInf; }, "goal[0]", "finite"},
    {"GoalWrongSize", [](Request& r) { r.goal = {1, 2, 3, 4}; }, "goal", "exactly 3"},
    {"HorizonZero", [](Request& r) { r.horizon = 0; }, "horizon", "from 1 to 5000"},
    {"HorizonNegative", [](Request& r) { r.horizon = -3; }, "horizon", "from 1 to 5000"},
    {"HorizonHuge", [](Request& r) { r.horizon = 1000000; }, "horizon", "from 1 to 5000"},
    {"DtZero", [](Request& r) { r.dt = 0.0; }, "dt", "positive period"},
    {"DtNegative", [](Request& r) { r.dt = -0.1; }, "dt", "positive period"},
    {"DtNaN", [](Request& r) { r.dt = kNaN; }, "dt", "positive period"},
    {"UMinWrongSize", [](Request& r) { r.bounds.u_min = Numbers{-1}; }, "bounds.u_min", "exactly 2"},
    {"UMaxInfinite", [](Request& r) { r.bounds.u_max = Numbers{kInf, 1}; }, "bounds.u_max[0]", "finite"},
    {"UBoundsInverted", [](Request& r) { r.bounds.u_min = Numbers{1, -1}; r.bounds.u_max = Numbers{-1, 1}; }, "bounds.u_min[0]", "min <= max"},
    {"XBoundsInverted", [](Request& r) { r.bounds.x_min = Numbers{-5, 5, -5}; r.bounds.x_max = Numbers{5, -5, 5}; }, "bounds.x_min[1]", "min <= max"},
    {"XBoundNaN", [](Request& r) { r.bounds.x_min = Numbers{kNaN, -5, -5}; }, "bounds.x_min[0]", "finite"},
    {"StartOutsideStateBounds", [](Request& r) { r.bounds.x_min = Numbers{-1, -5, -5}; }, "start[0]", "inside bounds"},
    // The fuzzer's finding (tests/fuzz/corpus/goal_short_bounds.json): a goal shorter than
    // nx beside state bounds and terminal_equality was read past its end. An empty goal has
    // no storage at all (move-assigned, so no old capacity), so reading it crashes without a
    // sanitizer too.
    {"GoalEmptyWithStateBoundsAndTerminalEquality", [](Request& r) { r.goal = Numbers(); r.bounds.x_min = Numbers{-7, -1, -3.2}; r.bounds.x_max = Numbers{2, 1, 3.2}; r.terminal_equality = true; }, "goal", "exactly 3"},
    {"StartEmptyWithStateBounds", [](Request& r) { r.start = Numbers(); r.bounds.x_min = Numbers{-7, -1, -3.2}; }, "start", "exactly 3"},
    {"GoalOutsideBoundsWithTerminalEquality", [](Request& r) { r.bounds.x_max = Numbers{-0.8, 5, 5}; r.terminal_equality = true; }, "goal[0]", "terminal_equality"},
    {"QWrongSize", [](Request& r) { r.weights.Q = Numbers{1, 2}; }, "weights.Q", "3 (a diagonal) or 9"},
    {"QNotSymmetric", [](Request& r) { r.weights.Q = Numbers{1, 0.5, 0, 0, 1, 0, 0, 0, 1}; }, "weights.Q", "symmetric"},
    {"QNotPsd", [](Request& r) { r.weights.Q = Numbers{1, -1, 1}; }, "weights.Q", "eigenvalue >= 0"},
    {"QfNaN", [](Request& r) { r.weights.Qf = Numbers{1, kNaN, 1}; }, "weights.Qf[1]", "finite"},
    {"RNotPositiveDefinite", [](Request& r) { r.weights.R = Numbers{1, 0}; }, "weights.R", "eigenvalue > 0"},
    {"RFullIndefinite", [](Request& r) { r.weights.R = Numbers{1, 2, 2, 1}; }, "weights.R", "eigenvalue > 0"},
    {"WxNotPsd", [](Request& r) { r.weights.Wx = Numbers{1, 1, -2}; }, "weights.Wx", "eigenvalue >= 0"},
    {"WuNotPositiveDefinite", [](Request& r) { r.weights.Wu = Numbers{0, 0}; }, "weights.Wu", "eigenvalue > 0"},
    {"ObstacleCenterWrongSize", [](Request& r) { r.obstacles = {{{1, 2, 3}, 0.1}}; }, "obstacles[0].center", "exactly 2"},
    {"ObstacleRadiusNotPositive", [](Request& r) { r.obstacles = {{{1, 2}, 0.0}}; }, "obstacles[0].radius", "positive radius"},
    {"ObstacleRadiusNaN", [](Request& r) { r.obstacles = {{{1, 2}, kNaN}}; }, "obstacles[0].radius", "positive radius"},
    {"StartInsideObstacle", [](Request& r) { r.obstacles = {{{-1.5, 0.55}, 0.1}}; }, "start", "move the start"},
    {"StartInsideObstacleMargin", [](Request& r) { r.obstacles = {{{-1.5, 0.7}, 0.1}}; r.obstacle_margin = 0.15; }, "start", "move the start"},
    {"TooManyObstacles", [](Request& r) { r.obstacles.assign(kMaxObstacles + 1, Obstacle{{5, 5}, 0.1}); }, "obstacles", "at most"},
    {"NegativeMargin", [](Request& r) { r.obstacle_margin = -0.1; }, "obstacle_margin", "non-negative"},
    {"ReplanThresholdZero", [](Request& r) { r.replan_threshold = 0.0; }, "replan_threshold", "positive"},
    {"UnknownReplanMetric", [](Request& r) { r.replan_metric = "manhattan"; }, "replan_metric", "euclidean, mahalanobis"},
    {"MahalanobisWithoutNoiseEps", [](Request& r) { r.replan_metric = "mahalanobis"; }, "replan_metric", "give noise_eps"},
    {"MahalanobisLevelNotBelowOne", [](Request& r) { r.replan_metric = "mahalanobis"; r.noise_eps = 0.05; r.replan_threshold = 1.5; }, "replan_threshold", "level in (0, 1)"},
    {"DeadlineNegative", [](Request& r) { r.deadline_ms = -5.0; }, "deadline_ms", "positive number"},
    {"UnknownSolver", [](Request& r) { r.solver = "snopt"; }, "solver", "auto, ipopt, riccati"},
    {"UnknownInitialGuess", [](Request& r) { r.initial_guess = "magic"; }, "initial_guess", "auto, zero, interpolate, random"},
    {"StartsZero", [](Request& r) { r.starts = 0; }, "starts", "from 1 to 256"},
    {"StartsHuge", [](Request& r) { r.starts = 100000; }, "starts", "from 1 to 256"},
    {"SearchMsZero", [](Request& r) { r.search_ms = 0.0; }, "search_ms", "positive number of milliseconds"},
    {"SearchMsNaN", [](Request& r) { r.search_ms = kNaN; }, "search_ms", "positive number of milliseconds"},
    {"SearchMsHuge", [](Request& r) { r.search_ms = 1e6; }, "search_ms", "at most 60000 milliseconds"},
    {"NoiseEpsNegative", [](Request& r) { r.noise_eps = -0.1; }, "noise_eps", "noise model in docs/problem.md"},
    {"MaxIterationsZero", [](Request& r) { r.max_iterations = 0; }, "max_iterations", "from 1"},
    {"WarmStartStateRows", [](Request& r) { r.warm_start = WarmStart{NumberRows(3, Numbers(3, 0.0)), NumberRows(20, Numbers(2, 0.0)), {}}; }, "warm_start.states", "one row per step (21)"},
    {"WarmStartControlWidth", [](Request& r) { r.warm_start = WarmStart{NumberRows(21, Numbers(3, 0.0)), NumberRows(20, Numbers(3, 0.0)), {}}; }, "warm_start.controls[0]", "exactly 2"},
    {"WarmStartNaN", [](Request& r) { r.warm_start = WarmStart{NumberRows(21, Numbers(3, 0.0)), NumberRows(20, Numbers(2, 0.0)), {}}; r.warm_start->states[4][1] = kNaN; }, "warm_start.states[4][1]", "finite"},
    {"WarmStartMultiplierRows", [](Request& r) { r.warm_start = WarmStart{NumberRows(21, Numbers(3, 0.0)), NumberRows(20, Numbers(2, 0.0)), NumberRows(2, Numbers(3, 0.0))}; }, "warm_start.multipliers", "one row per step (20)"},
    // Extreme but finite numbers (limits.hpp): each of these passed validation once and came
    // back from the solver as internal_error, some with a NaN cost.
    {"DtHuge", [](Request& r) { r.dt = 1e300; }, "dt", "from 1e-06 to 100 seconds"},
    {"DtTiny", [](Request& r) { r.dt = 1e-300; }, "dt", "from 1e-06 to 100 seconds"},
    {"DtJustAboveLimit", [](Request& r) { r.dt = 100.000001; }, "dt", "from 1e-06 to 100 seconds"},
    {"WheelbaseTiny", [](Request& r) { r.model_params["wheelbase"] = 1e-300; }, "model_params.wheelbase", "from 0.001 to 1000"},
    {"WheelbaseHuge", [](Request& r) { r.model_params["wheelbase"] = 1e300; }, "model_params.wheelbase", "from 0.001 to 1000"},
    {"WheelbaseNaN", [](Request& r) { r.model_params["wheelbase"] = kNaN; }, "model_params.wheelbase", "from 0.001 to 1000"},
    {"QfHuge", [](Request& r) { r.weights.Qf = Numbers{1e308, 1e308, 1e308}; }, "weights.Qf[0]", "from -1e+08 to 1e+08"},
    {"RFullHugeOffDiagonal", [](Request& r) { r.weights.R = Numbers{1, -1e9, -1e9, 1}; }, "weights.R[1]", "from -1e+08 to 1e+08"},
    {"WuHuge", [](Request& r) { r.weights.Wu = Numbers{1, 2e8}; }, "weights.Wu[1]", "from -1e+08 to 1e+08"},
    {"StartHuge", [](Request& r) { r.start[0] = 1e300; }, "start[0]", "from -1e+06 to 1e+06"},
    {"GoalHugeNegative", [](Request& r) { r.goal[2] = -2e6; }, "goal[2]", "from -1e+06 to 1e+06"},
    {"UMaxHuge", [](Request& r) { r.bounds.u_min = Numbers{-1e300, -1}; r.bounds.u_max = Numbers{1e300, 1}; }, "bounds.u_min[0]", "from -1e+06 to 1e+06"},
    {"XMinHugeButFinite", [](Request& r) { r.bounds.x_min = Numbers{-1e300, -5, -5}; }, "bounds.x_min[0]", "from -1e+06 to 1e+06"},
    {"ObstacleCenterHuge", [](Request& r) { r.obstacles = {{{1e300, 2}, 0.1}}; }, "obstacles[0].center[0]", "from -1e+06 to 1e+06"},
    {"ObstacleRadiusHuge", [](Request& r) { r.obstacles = {{{5, 5}, 1e300}}; }, "obstacles[0].radius", "radius from 0 to 1e+06"},
    {"ObstacleRadiusAboveLimit", [](Request& r) { r.obstacles = {{{5, 5}, 2e6}}; }, "obstacles[0].radius", "radius from 0 to 1e+06"},
    {"MarginHuge", [](Request& r) { r.obstacle_margin = 1e300; }, "obstacle_margin", "distance from 0 to 1e+06"},
    {"ReplanThresholdHuge", [](Request& r) { r.replan_threshold = 1e300; }, "replan_threshold", "up to 1e+06"},
    {"DeadlineHuge", [](Request& r) { r.deadline_ms = 1e300; }, "deadline_ms", "at most 3600000 milliseconds"},
    {"WarmStartStateHuge", [](Request& r) { r.warm_start = WarmStart{NumberRows(21, Numbers(3, 0.0)), NumberRows(20, Numbers(2, 0.0)), {}}; r.warm_start->states[3][0] = 1e300; }, "warm_start.states[3][0]", "from -1e+06 to 1e+06"},
    {"WarmStartControlHuge", [](Request& r) { r.warm_start = WarmStart{NumberRows(21, Numbers(3, 0.0)), NumberRows(20, Numbers(2, 0.0)), {}}; r.warm_start->controls[0][1] = -1e300; }, "warm_start.controls[0][1]", "from -1e+06 to 1e+06"},
    {"WarmStartMultiplierHuge", [](Request& r) { r.warm_start = WarmStart{NumberRows(21, Numbers(3, 0.0)), NumberRows(20, Numbers(2, 0.0)), NumberRows(20, Numbers(3, 0.0))}; (*r.warm_start->multipliers)[5][2] = 1e300; }, "warm_start.multipliers[5][2]", "from -1e+15 to 1e+15"},
    // String lengths (limits.hpp).
    {"ModelNameTooLong", [](Request& r) { r.model = std::string(65, 'c'); }, "model", "is 65 characters long; give at most 64 characters"},
    {"SolverNameTooLong", [](Request& r) { r.solver = std::string(1000, 's'); }, "solver", "is 1000 characters long; give at most 64"},
    {"InitialGuessTooLong", [](Request& r) { r.initial_guess = std::string(65, 'g'); }, "initial_guess", "give at most 64"},
    {"ReplanMetricTooLong", [](Request& r) { r.replan_metric = std::string(65, 'm'); }, "replan_metric", "give at most 64"},
    {"AngleErrorTooLong", [](Request& r) { r.angle_error = std::string(1 << 20, 'a'); }, "angle_error", "is 1048576 characters long; give at most 64"},
    {"ModelParamNameTooLong", [](Request& r) { r.model_params[std::string(200, 'p')] = 1; }, "model_params.pppp", "is 200 characters long; give at most 64"},
    {"TooManyModelParams", [](Request& r) { for (int i = 0; i < 17; ++i) r.model_params["p" + std::to_string(i)] = 1; }, "model_params", "give at most 16"},
};

class ValidationRule : public ::testing::TestWithParam<Rule> {};

TEST_P(ValidationRule, NamesTheFieldAndTheFix) {
  const Rule& rule = GetParam();
  Request r = testing::PaperRequest();
  ASSERT_TRUE(ValidateRequest(r).ok()) << ValidateRequest(r).message;
  rule.breaks(r);
  const StatusMessage v = ValidateRequest(r);
  EXPECT_EQ(v.status, Status::kInvalidRequest);
  const bool prefix_is_key = std::string(rule.field) == "model_params.pppp";  // the key is cut
  EXPECT_EQ(v.message.rfind(std::string(rule.field) + (prefix_is_key ? "" : ": "), 0), 0u) << v.message;
  EXPECT_NE(v.message.find(rule.fix), std::string::npos) << v.message;
}

INSTANTIATE_TEST_SUITE_P(EveryRule, ValidationRule, ::testing::ValuesIn(kRules),
                         [](const auto& rule_info) { return std::string(rule_info.param.name); });

TEST(Validation, ValidRequestsPass) {
  Request r = testing::PaperRequest();
  r.weights.Q = Numbers{1, 0.2, 0, 0.2, 1, 0, 0, 0, 1};
  r.bounds.x_min = Numbers{-5, -5, -INFINITY};
  r.obstacles = {{{-1.0, 0.75}, 0.1}};
  r.warm_start = WarmStart{NumberRows(21, Numbers(3, 0.0)), NumberRows(20, Numbers(2, 0.0)), {}};
  EXPECT_TRUE(ValidateRequest(r).ok()) << ValidateRequest(r).message;
  Request di;
  di.model = "double_integrator_2d";
  di.start = {0, 0, 0, 0};
  di.goal = {1, 1, 0, 0};
  di.horizon = 10;
  EXPECT_TRUE(ValidateRequest(di).ok()) << ValidateRequest(di).message;
}

// The limits themselves are valid: a request at every edge at once is solved, with finite
// numbers (the planner's own final check would turn anything else into internal_error).
TEST(Validation, RequestsAtTheLimitsAreValidAndSolvedFinitely) {
  Planner planner;
  std::vector<std::pair<std::string, Request>> edges;
  auto edge = [&](const std::string& name, const std::function<void(Request&)>& set) {
    Request r = testing::PaperRequest();
    set(r);
    edges.emplace_back(name, r);
  };
  edge("dt max", [](Request& r) { r.dt = kDtRange.max; });
  edge("dt min", [](Request& r) { r.dt = kDtRange.min; });
  edge("wheelbase min", [](Request& r) { r.model_params["wheelbase"] = 1e-3; });
  edge("wheelbase max", [](Request& r) { r.model_params["wheelbase"] = 1e3; });
  edge("weights max", [](Request& r) {
    r.weights.Q = Numbers(3, kMaxAbsWeight);
    r.weights.Qf = Numbers(3, kMaxAbsWeight);
    r.weights.R = Numbers(2, kMaxAbsWeight);
  });
  edge("states at the limit", [](Request& r) {
    r.start = {kMaxAbsState, -kMaxAbsState, kMaxAbsState};
    r.goal = {-kMaxAbsState, kMaxAbsState, -kMaxAbsState};
  });
  edge("controls at the limit", [](Request& r) {
    r.bounds.u_min = Numbers{-kMaxAbsControl, -1.5};
    r.bounds.u_max = Numbers{kMaxAbsControl, 1.5};
    r.deadline_ms = kMaxDeadlineMs;
    r.replan_threshold = kMaxReplanThreshold;
  });
  for (const auto& [name, r] : edges) {
    ASSERT_TRUE(ValidateRequest(r).ok()) << name << ": " << ValidateRequest(r).message;
    const Plan p = planner.Solve(r);
    EXPECT_NE(p.status, Status::kInternalError) << name << ": " << p.message;
    EXPECT_NE(p.status, Status::kInvalidRequest) << name << ": " << p.message;
    EXPECT_TRUE(std::isfinite(p.cost)) << name;
    EXPECT_EQ(NonFiniteField(p), "") << name;
  }
}

// Messages quote the request's own text bounded: an 8 MB name gives a short message.
TEST(Validation, MessagesQuoteAtMostAPrefixOfTheRequestsText) {
  Request r = testing::PaperRequest();
  r.solver = std::string(60, 'x') + "\xff\n";
  const StatusMessage v = ValidateRequest(r);
  EXPECT_EQ(v.message.find("solver: unknown solver '" + std::string(60, 'x') + "\\xff\\x0a'; use one of"), 0u)
      << v.message;
  r = testing::PaperRequest();
  r.model = std::string(8 << 20, 'm');
  const StatusMessage big = ValidateRequest(r);
  EXPECT_EQ(big.message, "model: is 8388608 characters long; give at most 64 characters");
  r = testing::PaperRequest();
  r.model = "b\xc3\xa4t";  // a name no model has, not even in ASCII
  EXPECT_EQ(ValidateRequest(r).message.rfind("model: unknown model 'b\\xc3\\xa4t'; use one of car", 0), 0u)
      << ValidateRequest(r).message;
  r = testing::PaperRequest();
  r.model_params[std::string(64, 'k')] = 1;
  const std::string unknown = ValidateRequest(r).message;
  EXPECT_EQ(unknown.rfind("model_params." + std::string(64, 'k') + ": model 'car' has no such parameter", 0), 0u)
      << unknown;
}

TEST(Limits, QuoteAndBoundMessage) {
  EXPECT_EQ(Quote("boat"), "'boat'");
  EXPECT_EQ(Quote(""), "''");
  EXPECT_EQ(Quote(std::string(64, 'a')), "'" + std::string(64, 'a') + "'");
  EXPECT_EQ(Quote(std::string(100000, 'a')), "'" + std::string(64, 'a') + "...' (100000 characters)");
  EXPECT_EQ(Quote(std::string("a\0b\x7f\\", 5)), "'a\\x00b\\x7f\\x5c'");
  EXPECT_EQ(Shown(std::string(65, 'k')), std::string(64, 'k') + "... (65 characters)");
  EXPECT_EQ(BoundMessage("short"), "short");
  const std::string cut = BoundMessage(std::string(5000, 'z'));
  EXPECT_EQ(cut.size(), kMaxMessageLength);
  EXPECT_EQ(cut.substr(cut.size() - 6), "zzz...");
  // A cut never splits a UTF-8 sequence: "\xc3\xa4" (a-umlaut) at the cut goes whole.
  const std::string umlauts = BoundMessage(std::string(kMaxMessageLength - 4, 'z') + "\xc3\xa4\xc3\xa4\xc3\xa4\xc3\xa4");
  EXPECT_EQ(umlauts, std::string(kMaxMessageLength - 4, 'z') + "...");
  EXPECT_EQ(LengthError("model", 64, 64), "");
  EXPECT_EQ(LengthError("model", 65, 64), "model: is 65 characters long; give at most 64 characters");
}

TEST(Limits, NonFiniteFieldNamesTheFirstOne) {
  Plan p;
  p.status = Status::kOk;
  p.nominal.states = Eigen::MatrixXd::Zero(3, 3);
  p.nominal.controls = Eigen::MatrixXd::Zero(2, 2);
  p.gains = MatrixSequence(std::vector<Eigen::MatrixXd>(2, Eigen::MatrixXd::Zero(2, 3)));
  EXPECT_EQ(NonFiniteField(p), "");
  Plan q = p;
  q.cost = kNaN;
  EXPECT_EQ(NonFiniteField(q), "cost");
  q = p;
  q.nominal.states(2, 1) = kInf;
  EXPECT_EQ(NonFiniteField(q), "states");
  q = p;
  q.nominal.controls(1, 1) = -kInf;
  EXPECT_EQ(NonFiniteField(q), "controls");
  q = p;
  q.gains.data()[5] = kNaN;
  EXPECT_EQ(NonFiniteField(q), "gains");
  q = p;
  q.covariance = std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Identity(3, 3), Eigen::MatrixXd::Constant(3, 3, kNaN)};
  EXPECT_EQ(NonFiniteField(q), "covariance");
  q = p;
  q.predicted_cost = kInf;
  EXPECT_EQ(NonFiniteField(q), "predicted_cost");
}

TEST(Validation, PlannerAnswersInvalidRequestsWithTheValidatorsMessage) {
  Planner planner;
  Request r = testing::PaperRequest();
  r.horizon = 0;
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, Status::kInvalidRequest);
  EXPECT_EQ(p.message, ValidateRequest(r).message);
  EXPECT_EQ(planner.solves(), 0);
}

}  // namespace
}  // namespace tlqr
