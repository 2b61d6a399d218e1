#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "tlqr/io/json_io.hpp"
#include "rng.hpp"

namespace tlqr {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string ErrorOf(const std::string& json) {
  try {
    ParseRequest(json);
  } catch (const JsonError& e) {
    return e.what();
  }
  return "";
}

TEST(RequestJson, ReadsThePaperExample) {
  const Request r = ParseRequest(ReadFile(TLQR_EXAMPLES_DIR "/paper.json"));
  EXPECT_EQ(r.model, "car");
  EXPECT_EQ(r.start, (Numbers{-1.5, 0.5, 0.0}));
  EXPECT_EQ(r.goal, (Numbers{-0.5, 1.0, 0.0}));
  EXPECT_EQ(r.horizon, 20);
  ASSERT_TRUE(r.dt.has_value());
  EXPECT_DOUBLE_EQ(*r.dt, 0.7);
  EXPECT_EQ(r.solver, "auto");
  EXPECT_EQ(r.starts, 1);
  EXPECT_FALSE(r.noise_eps.has_value());
}

TEST(RequestJson, ReadsEveryFieldOfTheInterfaceExample) {
  const Request r = ParseRequest(R"({
    "model": "car", "model_params": {"wheelbase": 0.5},
    "start": [-1.5, 0.5, 0.0], "goal": [-0.5, 1.0, 0.0], "horizon": 20, "dt": 0.7,
    "bounds": {"u_min": [-0.6, -1.5], "u_max": [0.6, 1.5], "x_min": null, "x_max": null},
    "weights": {"Q": [0, 0, 0], "R": [1, 1], "Qf": [100, 100, 100], "Wx": [1, 1, 1], "Wu": [1, 1]},
    "obstacles": [{"center": [-1.0, 0.75], "radius": 0.1}], "obstacle_margin": 0.0,
    "terminal_equality": false, "replan_threshold": 0.25, "deadline_ms": 1000,
    "solver": "auto", "initial_guess": "auto", "starts": 1,
    "warm_start": {"states": [[0,0,0]], "controls": [[0,0]]}, "noise_eps": 0.1})");
  EXPECT_EQ(r.model_params.at("wheelbase"), 0.5);
  EXPECT_EQ(*r.bounds.u_max, (Numbers{0.6, 1.5}));
  EXPECT_FALSE(r.bounds.x_min.has_value());
  EXPECT_EQ(*r.weights.Qf, (Numbers{100, 100, 100}));
  ASSERT_EQ(r.obstacles.size(), 1u);
  EXPECT_EQ(r.obstacles[0].radius, 0.1);
  EXPECT_EQ(*r.replan_threshold, 0.25);
  EXPECT_EQ(*r.deadline_ms, 1000);
  ASSERT_TRUE(r.warm_start.has_value());
  EXPECT_EQ(r.warm_start->controls.size(), 1u);
  EXPECT_EQ(*r.noise_eps, 0.1);
}

TEST(RequestJson, AngleErrorIsReadWrittenAndLeftOutWhenAbsent) {
  const char* base = R"({"model":"car","start":[0,0,0],"goal":[1,1,3.1],"horizon":5)";
  EXPECT_FALSE(ParseRequest(std::string(base) + "}").angle_error.has_value());
  const Request r = ParseRequest(std::string(base) + R"(,"angle_error":"plain"})");
  ASSERT_TRUE(r.angle_error.has_value());
  EXPECT_EQ(*r.angle_error, "plain");
  EXPECT_EQ(ParseRequest(RequestToJson(r)).angle_error, r.angle_error);
  EXPECT_NE(ErrorOf(std::string(base) + R"(,"angle_error":true})").find("angle_error: must be a string"),
            std::string::npos);
}

TEST(RequestJson, IntegratorIsReadWrittenAndLeftOutWhenAbsent) {
  const char* base = R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":5)";
  EXPECT_FALSE(ParseRequest(std::string(base) + "}").integrator.has_value());
  const Request r = ParseRequest(std::string(base) + R"(,"integrator":"rk4"})");
  ASSERT_TRUE(r.integrator.has_value());
  EXPECT_EQ(*r.integrator, "rk4");
  EXPECT_EQ(ParseRequest(RequestToJson(r)).integrator, r.integrator);
  EXPECT_NE(ErrorOf(std::string(base) + R"(,"integrator":4})").find("integrator: must be a string"),
            std::string::npos);
}

TEST(RequestJson, UnknownFieldsAreErrorsNamingThePath) {
  EXPECT_NE(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":5,"hoizon":5})")
                .find("hoizon: unknown field"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":5,
                        "weights":{"Rr":[1,1]}})")
                .find("weights.Rr: unknown field"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":5,
                        "obstacles":[{"center":[0,1],"radius":0.1,"height":2}]})")
                .find("obstacles[0].height: unknown field"),
            std::string::npos);
}

TEST(RequestJson, MissingRequiredFieldsAreNamed) {
  EXPECT_EQ(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0]})"), "horizon: is required");
  EXPECT_EQ(ErrorOf(R"({"start":[0,0,0],"goal":[1,1,0],"horizon":3})"), "model: is required");
}

TEST(RequestJson, WrongTypesAreNamed) {
  EXPECT_NE(ErrorOf(R"({"model":"car","start":[0,"a",0],"goal":[1,1,0],"horizon":5})")
                .find("start[1]: must be a number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":2.5})")
                .find("horizon: must be a whole number"),
            std::string::npos);
  EXPECT_NE(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":5,
                        "terminal_equality":"yes"})")
                .find("terminal_equality: must be true or false"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[1,2]").find("must be a JSON object"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"model\": ").find("malformed JSON"), std::string::npos);
}

TEST(RequestJson, WriteThenReadIsTheSameRequest) {
  Request r;
  r.model = "unicycle";
  r.start = {1, 2, 3};
  r.goal = {4, 5, 6};
  r.horizon = 7;
  r.weights.Q = Numbers{1, 2, 3};
  r.obstacles = {{{0.5, 0.25}, 0.125}};
  r.noise_eps = 0.01;
  r.starts = 3;
  const Request back = ParseRequest(RequestToJson(r));
  EXPECT_EQ(RequestToJson(back), RequestToJson(r));
  EXPECT_EQ(back.obstacles[0].center, (Numbers{0.5, 0.25}));
  EXPECT_EQ(*back.weights.Q, (Numbers{1, 2, 3}));
  EXPECT_FALSE(back.dt.has_value());
}

TEST(PlanJson, WriteThenReadKeepsEveryNumberExactly) {
  testing::Rng rng(1);
  Plan p;
  p.status = Status::kOk;
  p.model = "car";
  p.nx = 3;
  p.nu = 2;
  p.horizon = 2;
  p.dt = 0.7;
  p.cost = 1.0 / 3.0;
  p.nominal.states = rng.Matrix(3, 3);
  p.nominal.controls = rng.Matrix(2, 2);
  p.gains = {rng.Matrix(2, 3), rng.Matrix(2, 3)};
  p.covariance = std::vector<Eigen::MatrixXd>{rng.Matrix(3, 3), rng.Matrix(3, 3),
                                              rng.Matrix(3, 3)};
  p.details.solver = "ipopt";
  p.details.iterations = 14;
  p.plan_id = "abc";
  p.revision = 2;
  const Plan q = ParsePlan(PlanToJson(p));
  EXPECT_EQ(q.status, Status::kOk);
  EXPECT_EQ(q.cost, p.cost);
  EXPECT_EQ((q.nominal.states - p.nominal.states).norm(), 0.0);
  EXPECT_EQ((q.nominal.controls - p.nominal.controls).norm(), 0.0);
  ASSERT_EQ(q.gains.size(), 2u);
  EXPECT_EQ((q.gains[1] - p.gains[1]).norm(), 0.0);
  ASSERT_TRUE(q.covariance.has_value());
  EXPECT_EQ(((*q.covariance)[2] - (*p.covariance)[2]).norm(), 0.0);
  EXPECT_EQ(q.details.solver, "ipopt");
  EXPECT_EQ(q.revision, 2);
}

}  // namespace
}  // namespace tlqr

namespace tlqr {
namespace {

TEST(RequestJson, OverflowingNumbersAreAnErrorOrInfiniteNeverACrash) {
  const std::string text = R"({"model":"car","start":[1e400,0,0],"goal":[1,1,0],"horizon":5})";
  try {
    const Request r = ParseRequest(text);
    EXPECT_FALSE(std::isfinite(r.start[0]));  // then Validate() names start[0]
  } catch (const JsonError& e) {
    EXPECT_NE(std::string(e.what()).find("JSON"), std::string::npos);
  }
  EXPECT_NE(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":99999999999})")
                .find("horizon"),
            std::string::npos);
}

}  // namespace
}  // namespace tlqr

namespace tlqr {
namespace {

const std::string kHead = R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":5)";

// nlohmann's parser keeps the last of two equal keys; a request with one twice is refused,
// naming the key with its path, wherever it is.
TEST(RequestJson, KeysGivenTwiceAreErrorsNamingThePath) {
  EXPECT_EQ(ErrorOf(kHead + R"(,"horizon":6})"), "horizon: is given twice; give each key once");
  EXPECT_EQ(ErrorOf(kHead + R"(,"model_params":{"wheelbase":0.5,"wheelbase":0.6}})"),
            "model_params.wheelbase: is given twice; give each key once");
  EXPECT_EQ(ErrorOf(kHead + R"(,"obstacles":[{"center":[1,2],"radius":1},)"
                            R"({"center":[3,4],"radius":1,"radius":2}]})"),
            "obstacles[1].radius: is given twice; give each key once");
  EXPECT_EQ(ErrorOf(kHead + R"(,"warm_start":{"states":[[0,0,0],[1,1,1]],"controls":[],)"
                            R"("multipliers":[[[{"a":1,"a":2}]]]}})"),
            "warm_start.multipliers[0][0][0].a: is given twice; give each key once");
  // The same key in two different objects is no duplicate.
  const Request r = ParseRequest(kHead + R"(,"obstacles":[{"center":[1,2],"radius":1},{"center":[3,4],"radius":2}]})");
  EXPECT_EQ(r.obstacles.size(), 2u);
}

TEST(RequestJson, StringsLongerThanTheirLimitAreRefused) {
  EXPECT_EQ(ErrorOf(R"({"model":")" + std::string(100000, 'c') + R"(","start":[0,0,0],"goal":[1,1,0],"horizon":5})"),
            "model: is 100000 characters long; give at most 64 characters");
  EXPECT_EQ(ErrorOf(kHead + R"(,"solver":")" + std::string(65, 's') + R"("})"),
            "solver: is 65 characters long; give at most 64 characters");
  EXPECT_EQ(ErrorOf(kHead + R"(,"initial_guess":")" + std::string(65, 'g') + R"("})"),
            "initial_guess: is 65 characters long; give at most 64 characters");
  EXPECT_EQ(ErrorOf(kHead + R"(,"replan_metric":")" + std::string(65, 'm') + R"("})"),
            "replan_metric: is 65 characters long; give at most 64 characters");
  EXPECT_EQ(ErrorOf(kHead + R"(,"model_params":{")" + std::string(65, 'p') + R"(":1}})"),
            "model_params." + std::string(64, 'p') + "... (65 characters): is 65 characters long; give at most 64 characters");
  // At the limit: read (the validator then says whether the name means anything).
  EXPECT_EQ(ParseRequest(kHead + R"(,"solver":")" + std::string(64, 's') + R"("})").solver, std::string(64, 's'));
}

// Whatever a request holds, an error message stays short: the request's own text is quoted
// by a prefix of at most 64 characters.
TEST(RequestJson, MessagesAreBoundedWhateverTheRequestHolds) {
  const std::string key(1 << 20, 'k');
  const std::string unknown = ErrorOf(kHead + ",\"" + key + "\":1}");
  EXPECT_EQ(unknown.rfind(std::string(64, 'k') + "... (1048576 characters): unknown field; known fields are", 0), 0u)
      << unknown.substr(0, 200);
  EXPECT_LE(unknown.size(), kMaxMessageLength);
  const std::string nested = ErrorOf(kHead + R"(,"weights":{")" + key + "\":1}}");
  EXPECT_EQ(nested.rfind("weights." + std::string(64, 'k') + "...", 0), 0u) << nested.substr(0, 200);
  EXPECT_LE(nested.size(), kMaxMessageLength);
  const std::string param = ErrorOf(kHead + R"(,"model_params":{")" + key + "\":\"x\"}}");
  EXPECT_LE(param.size(), kMaxMessageLength) << param.substr(0, 200);
  const std::string whole = ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":")" +
                                    std::string(1 << 20, '9') + "\"}");
  EXPECT_EQ(whole, "horizon: must be a whole number, got '" + std::string(64, '9') + "...' (1048576 characters)");
  std::string array = "[";
  for (int i = 0; i < 100000; ++i) array += "1,";
  array += "1]";
  EXPECT_EQ(ErrorOf(R"({"model":"car","start":[0,0,0],"goal":[1,1,0],"horizon":)" + array + "}"),
            "horizon: must be a whole number, got an array");
  EXPECT_EQ(ErrorOf(kHead + R"(,"terminal_equality":{"a":[)" + array + "]}}"),
            "terminal_equality: must be true or false, got an object");
  const std::string malformed = ErrorOf(kHead + R"(,"solver":")" + std::string(1 << 20, 's'));
  EXPECT_EQ(malformed.rfind("malformed JSON", 0), 0u);
  EXPECT_LE(malformed.size(), kMaxMessageLength);
}

}  // namespace
}  // namespace tlqr
