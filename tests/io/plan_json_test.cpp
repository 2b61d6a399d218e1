// The plan JSON (io/json_io.hpp) against texts written by hand here: what a plan reads to,
// what a plan writes, what a failure leaves out, and every field of Plan::VisitFields
// through a write and a read.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <iterator>
#include <set>
#include <string>

#include "field_texts.hpp"
#include "tlqr/io/json_io.hpp"

namespace tlqr {
namespace {

std::string ErrorOfPlan(const std::string& text) {
  try {
    ParsePlan(text);
  } catch (const JsonError& e) {
    return e.what();
  }
  return "";
}

// A small plan whose JSON the next test spells out: nx 2, nu 1, K 1.
Plan SmallPlan() {
  Plan p;
  p.status = Status::kOk;
  p.model = "car";
  p.nx = 2;
  p.nu = 1;
  p.horizon = 1;
  p.dt = 0.5;
  p.cost = 1.25;
  p.nominal.states.resize(2, 2);
  p.nominal.states << 0, 2,  // column t is x_t: x_0 = (0, 1), x_1 = (2, 3)
      1, 3;
  p.nominal.controls.resize(1, 1);
  p.nominal.controls << -0.5;
  Eigen::MatrixXd L(1, 2);
  L << 0.25, 0.75;
  p.gains.push_back(L);
  p.details = {"riccati", 3, 1.5, 0, "Solve_Succeeded", 1, 0, 1.25, "converged"};
  Eigen::MatrixXd S1(2, 2);
  S1 << 1, 2, 3, 4;
  p.covariance = std::vector<Eigen::MatrixXd>{Eigen::MatrixXd::Zero(2, 2), S1};
  p.noise_sigma = 0.125;
  p.predicted_cost = 2.5;
  p.plan_id = "srv-1";
  p.revision = 1;
  p.start_step = 2;
  p.replan_reason = "tracking_error";
  p.trigger_error = 0.375;
  return p;
}

TEST(PlanJson, WritesTheTextSpelledOutHereStatusAndMessageFirst) {
  const std::string expected =
      R"({"status":"ok","message":"","model":"car","nx":2,"nu":1,"horizon":1,"dt":0.5,"cost":1.25,)"
      R"("states":[[0.0,1.0],[2.0,3.0]],"controls":[[-0.5]],"gains":[[[0.25,0.75]]],)"
      R"("iterations":3,"solve_time_ms":1.5,"solver":"riccati",)"
      R"("details":{"raw_code":0,"raw_message":"Solve_Succeeded","starts_tried":1,"start_index":0,)"
      R"("search_ms":1.25,"stop_reason":"converged"},)"
      R"("covariance":[[0.0,0.0,0.0,0.0],[1.0,2.0,3.0,4.0]],"noise_sigma":0.125,"predicted_cost":2.5,)"
      R"("plan_id":"srv-1","revision":1,"start_step":2,"replan_reason":"tracking_error","trigger_error":0.375})";
  EXPECT_EQ(PlanToJson(SmallPlan(), -1), expected);
}

TEST(PlanJson, AnOkPlanWithoutTheOptionalPartsWritesEveryOtherKey) {
  Plan p = SmallPlan();
  p.covariance.reset();
  p.noise_sigma.reset();
  p.predicted_cost.reset();
  p.plan_id.clear();
  p.revision = 0;
  p.start_step = 0;
  p.replan_reason.clear();
  p.trigger_error = 0;
  p.details = {"", 0, 0, 0, "", 0, 0, 0, ""};
  const std::string expected =
      R"({"status":"ok","message":"","model":"car","nx":2,"nu":1,"horizon":1,"dt":0.5,"cost":1.25,)"
      R"("states":[[0.0,1.0],[2.0,3.0]],"controls":[[-0.5]],"gains":[[[0.25,0.75]]],)"
      R"("iterations":0,"solve_time_ms":0.0,"solver":"",)"
      R"("details":{"raw_code":0,"raw_message":"","starts_tried":0,"start_index":0,"search_ms":0.0,"stop_reason":""},)"
      R"("plan_id":"","revision":0,"start_step":0})";
  EXPECT_EQ(PlanToJson(p, -1), expected);
}

TEST(PlanJson, ARefusalCarriesOnlyItsStatusMessageAndIds) {
  Plan p = Plan::Failure(Status::kBusy, "the solver queue is full; retry");
  p.plan_id = "srv-1-4";
  EXPECT_EQ(PlanToJson(p, -1),
            R"({"status":"busy","message":"the solver queue is full; retry","plan_id":"srv-1-4"})");
  const auto j = nlohmann::json::parse(PlanToJson(Plan::Failure(Status::kInvalidRequest, "horizon: is 0")));
  for (const char* key : {"states", "controls", "gains", "covariance", "nx", "cost", "details", "solver"})
    EXPECT_FALSE(j.contains(key)) << key;
  EXPECT_EQ(j.size(), 2u) << j.dump();
}

TEST(PlanJson, AFailedSolveKeepsItsLastIterateButHasNoGains) {
  Plan p = SmallPlan();
  p.status = Status::kInfeasible;
  p.message = "terminal_equality: unreachable";
  p.gains.clear();
  p.covariance.reset();
  p.noise_sigma.reset();
  p.predicted_cost.reset();
  const auto j = nlohmann::ordered_json::parse(PlanToJson(p));
  EXPECT_EQ(j.begin().key(), "status");
  EXPECT_EQ(std::next(j.begin()).key(), "message");
  EXPECT_FALSE(j.contains("gains"));
  EXPECT_FALSE(j.contains("covariance"));
  EXPECT_EQ(j["states"], nlohmann::ordered_json::parse("[[0,1],[2,3]]"));
  EXPECT_EQ(j["details"], nlohmann::ordered_json::parse(R"({"raw_message":"Solve_Succeeded","starts_tried":1,"search_ms":1.25,"stop_reason":"converged"})"))
      << "the members at their default are left out too";
  const Plan back = ParsePlan(j.dump());
  EXPECT_EQ(back.nominal.states, p.nominal.states);
  EXPECT_TRUE(back.gains.empty());
}

TEST(PlanJson, AHandWrittenPlanReadsToItsValues) {
  // Keys in another order than the writer's, whole numbers where doubles are meant.
  const Plan p = ParsePlan(R"({
    "revision": 3, "start_step": 4, "plan_id": "s-9", "status": "ok", "message": "",
    "model": "unicycle", "nx": 3, "nu": 2, "horizon": 2, "dt": 0.7, "cost": 12,
    "states": [[1, 2, 3], [4, 5, 6], [7, 8, 9]],
    "controls": [[0.1, 0.2], [0.3, 0.4]],
    "gains": [[[1, 0, 2], [0, 3, 0]], [[4, 0, 5], [0, 6, 0]]],
    "details": {"start_index": 2, "raw_code": -3, "raw_message": "Restoration_Failed", "starts_tried": 5},
    "iterations": 11, "solve_time_ms": 4.5, "solver": "ipopt",
    "covariance": [[0,0,0, 0,0,0, 0,0,0], [1,2,3, 4,5,6, 7,8,9], [9,8,7, 6,5,4, 3,2,1]],
    "noise_sigma": 0.02, "predicted_cost": 13.5,
    "replan_reason": "tracking_error", "trigger_error": 0.75,
    "some_future_field": "is ignored"
  })");
  EXPECT_EQ(p.status, Status::kOk);
  EXPECT_EQ(p.model, "unicycle");
  EXPECT_EQ(p.nx, 3);
  EXPECT_EQ(p.nu, 2);
  EXPECT_EQ(p.horizon, 2);
  EXPECT_EQ(p.dt, 0.7);
  EXPECT_EQ(p.cost, 12.0);
  ASSERT_EQ(p.nominal.states.rows(), 3);
  ASSERT_EQ(p.nominal.states.cols(), 3);
  EXPECT_EQ(p.nominal.states(0, 1), 4.0) << "row t of the JSON is x_t, column t of the matrix";
  EXPECT_EQ(p.nominal.states(2, 0), 3.0);
  EXPECT_EQ(p.nominal.controls(1, 0), 0.2);
  EXPECT_EQ(p.nominal.controls(0, 1), 0.3);
  ASSERT_EQ(p.gains.size(), 2u);
  EXPECT_EQ(p.gains[0](0, 2), 2.0) << "gains[t][i][j] multiplies state error j in control i";
  EXPECT_EQ(p.gains[1](1, 1), 6.0);
  EXPECT_EQ(p.details.iterations, 11);
  EXPECT_EQ(p.details.solve_time_ms, 4.5);
  EXPECT_EQ(p.details.solver, "ipopt");
  EXPECT_EQ(p.details.raw_code, -3);
  EXPECT_EQ(p.details.raw_message, "Restoration_Failed");
  EXPECT_EQ(p.details.starts_tried, 5);
  EXPECT_EQ(p.details.start_index, 2);
  ASSERT_TRUE(p.covariance.has_value());
  ASSERT_EQ(p.covariance->size(), 3u);
  EXPECT_EQ((*p.covariance)[1](0, 1), 2.0) << "each covariance row is Sigma_t row-major";
  EXPECT_EQ((*p.covariance)[1](1, 0), 4.0);
  EXPECT_EQ((*p.covariance)[2](2, 2), 1.0);
  EXPECT_EQ(p.noise_sigma, 0.02);
  EXPECT_EQ(p.predicted_cost, 13.5);
  EXPECT_EQ(p.plan_id, "s-9");
  EXPECT_EQ(p.revision, 3);
  EXPECT_EQ(p.start_step, 4);
  EXPECT_EQ(p.replan_reason, "tracking_error");
  EXPECT_EQ(p.trigger_error, 0.75);
}

TEST(PlanJson, PlansWrittenBeforeStillRead) {
  // The former writer put every key in every plan, in alphabetical order, failures
  // included (empty arrays, zeros).
  const Plan refused = ParsePlan(
      R"({"controls":[],"cost":0.0,"details":{"raw_code":0,"raw_message":"","start_index":0,"starts_tried":0},)"
      R"("dt":0.0,"gains":[],"horizon":0,"iterations":0,"message":"busy: retry","model":"","nu":0,"nx":0,)"
      R"("plan_id":"srv-2","revision":0,"solve_time_ms":0.0,"solver":"","start_step":0,"states":[],"status":"busy"})");
  EXPECT_EQ(refused.status, Status::kBusy);
  EXPECT_EQ(refused.message, "busy: retry");
  EXPECT_EQ(refused.plan_id, "srv-2");
  EXPECT_EQ(refused.nominal.states.size(), 0);
  EXPECT_TRUE(refused.gains.empty());
  EXPECT_FALSE(refused.covariance.has_value());
  const Plan failed = ParsePlan(
      R"({"controls":[[0.5]],"cost":2.0,"details":{"raw_code":2,"raw_message":"Infeasible_Problem_Detected",)"
      R"("start_index":0,"starts_tried":1},"dt":0.7,"gains":[],"horizon":1,"iterations":40,"message":"relax it",)"
      R"("model":"car","nu":1,"nx":2,"plan_id":"","revision":0,"solve_time_ms":3.0,"solver":"ipopt",)"
      R"("start_step":0,"states":[[0,0],[1,1]],"status":"infeasible"})");
  EXPECT_EQ(failed.status, Status::kInfeasible);
  EXPECT_EQ(failed.nominal.states(1, 1), 1.0);
  EXPECT_EQ(failed.nominal.controls(0, 0), 0.5);
  EXPECT_TRUE(failed.gains.empty());
  EXPECT_EQ(failed.details.raw_code, 2);
}

TEST(PlanJson, EveryFieldOfTheListSurvivesAWriteAndARead) {
  const Plan p = testing::DistinctPlan();
  ASSERT_EQ(testing::EveryFieldIsSet(p), "");
  const Plan back = ParsePlan(PlanToJson(p));
  EXPECT_EQ(testing::DifferentFields(p, back), "");
  EXPECT_EQ(back.details.start_index, 13);
  EXPECT_EQ(back.details.raw_code, -10);
  EXPECT_EQ(back.nominal.states(2, 4), p.nominal.states(2, 4));
  EXPECT_EQ(back.gains[3](1, 2), p.gains[3](1, 2));
  EXPECT_EQ((*back.covariance)[4](2, 1), (*p.covariance)[4](2, 1));
  EXPECT_EQ(back.trigger_error, 21.5);
}

// The keys a plan may have, as docs/plan.md lists them (written here, not taken from the code).
const std::set<std::string> kPlanKeys = {
    "status", "message", "model", "nx", "nu", "horizon", "dt", "cost", "states", "controls", "gains",
    "iterations", "solve_time_ms", "solver", "details.raw_code", "details.raw_message",
    "details.starts_tried", "details.start_index", "details.search_ms", "details.stop_reason", "covariance", "noise_sigma", "predicted_cost",
    "plan_id", "revision", "start_step", "replan_reason", "trigger_error"};

TEST(PlanJson, TheFieldListNamesTheKeysOfThePlan) {
  std::set<std::string> names;
  const Plan plan;
  Plan::VisitFields(plan, [&](const char* name, const auto&, const auto&...) { names.insert(name); });
  EXPECT_EQ(names, kPlanKeys);
  std::set<std::string> written;
  const auto j = nlohmann::json::parse(PlanToJson(testing::DistinctPlan()));
  for (const auto& [key, value] : j.items()) {
    if (key == "details")
      for (const auto& [inner, unused] : value.items()) written.insert("details." + inner);
    else
      written.insert(key);
  }
  EXPECT_EQ(written, kPlanKeys);
}

TEST(PlanJson, BadPlansAreRefusedNamingTheField) {
  const std::string head = R"({"status":"ok","nx":2,"nu":1,"horizon":1,)";
  const std::string gains = R"("gains":[[[1,2]]])";
  EXPECT_EQ(ErrorOfPlan(head + R"("states":[[0,0],[1]],"controls":[[0]],)" + gains + "}"),
            "states[1]: has 1 numbers, expected 2");
  EXPECT_EQ(ErrorOfPlan(head + R"("states":[[0,0]],"controls":[[0]],)" + gains + "}"),
            "states: has 1 rows, expected 2");
  EXPECT_EQ(ErrorOfPlan(head + R"("states":[[0,0],[1,1]],"controls":[[0]],"gains":[[[1,2,3]]]})"),
            "gains[0][0]: has 3 numbers, expected 2");
  EXPECT_EQ(ErrorOfPlan(head + R"("states":[[0,0],[1,1]],"controls":[[0]]})"), "gains: has 0 matrices, expected 1")
      << "an ok plan has its gain schedule";
  EXPECT_EQ(ErrorOfPlan(head + R"("states":[[0,0],[1,1]],"controls":[[0]],)" + gains +
                        R"(,"covariance":[[1,0,0,1],[1,0,0]]})"),
            "covariance[1]: has 3 numbers, expected 4");
  EXPECT_EQ(ErrorOfPlan(R"({"status":"fine"})").rfind("status: unknown status 'fine'; one of ok, ", 0), 0u);
  EXPECT_EQ(ErrorOfPlan(R"({"message":"x"})").rfind("status: is required", 0), 0u);
  EXPECT_EQ(ErrorOfPlan(R"({"status":"busy","details":[1]})"), "details: must be an object");
  EXPECT_EQ(ErrorOfPlan(R"({"status":"busy","nx":1.5})"), "nx: must be a whole number, got 1.5");
  EXPECT_EQ(ErrorOfPlan(R"({"status":"infeasible","nx":-2,"horizon":1,"states":[[1],[2]]})"),
            "states: the plan's nx, nu and horizon must not be negative");
  EXPECT_EQ(ErrorOfPlan(R"({"status":"busy","nu":-1})"), "nu: must not be negative, got -1");
  EXPECT_EQ(ErrorOfPlan("[1]"), "plan: must be a JSON object");
}

}  // namespace
}  // namespace tlqr
