// Value types <-> IDL samples (common/dds/mapping.hpp): every field survives the round trip,
// unset optionals stay unset, and inconsistent samples are refused with the field's name.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <limits>
#include <string>

#include "field_texts.hpp"
#include "tlqr/dds/mapping.hpp"
#include "rng.hpp"

namespace tlqr::dds {
namespace {

Request FullRequest() {
  Request r;
  r.model = "car";
  r.model_params = {{"wheelbase", 0.4}};
  r.start = {-1.5, 0.5, 0.0};
  r.goal = {-0.5, 1.0, 0.1};
  r.horizon = 3;
  r.dt = 0.7;
  r.bounds.u_min = Numbers{-0.6, -1.5};
  r.bounds.x_max = Numbers{1, 2, std::numeric_limits<double>::infinity()};
  r.weights.Q = Numbers{1, 2, 3};
  r.weights.Wu = Numbers{1, 0, 0, 1};
  r.obstacles = {{{-1.0, 0.75}, 0.1}, {{0.0, 0.0}, 0.2}};
  r.obstacle_margin = 0.05;
  r.terminal_equality = true;
  r.replan_threshold = 0.3;
  r.replan_metric = "mahalanobis";
  r.deadline_ms = 250;
  r.solver = "ipopt";
  r.initial_guess = "interpolate";
  r.starts = 4;
  r.warm_start = WarmStart{{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}, {1, 1, 1}}, {{0.1, 0.2}, {0.3, 0.4}, {0.5, 0.6}},
                           NumberRows{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}};
  r.noise_eps = 0.05;
  r.max_iterations = 77;
  r.angle_error = "plain";
  r.search_ms = 12.5;
  r.integrator = "rk4";
  ModelDefinition d;
  d.states = {"px", "py", "theta"};
  d.controls = {"v", "phi"};
  d.parameters = {{"L", 0.5}, {"k", -2}};
  d.dynamics = {"v*cos(theta)", "v*sin(theta)", "v*tan(phi)/L"};
  d.time = "continuous";
  d.dt = 0.7;
  d.u_min = {-0.6, -1.5};
  d.u_max = {0.6, 1.5};
  d.x_max = Numbers{1, 2, 3};
  d.angles = {"theta"};
  r.model_definition = d;
  return r;
}

// Field by field through Request's field list (field_texts.hpp): a field the mapping drops
// shows up by name, a field added to the list is compared without a change here.
void ExpectSameRequest(const Request& a, const Request& b) {
  EXPECT_EQ(testing::DifferentFields(a, b), "");
}

TEST(Mapping, RequestWithEveryFieldRoundTrips) {
  ASSERT_EQ(testing::EveryFieldIsSet(FullRequest()), "") << "set the new field in FullRequest";
  const RequestMessage in{"client-a", "req-1", FullRequest()};
  const RequestSample sample(in);
  const RequestMessage out = ToRequestMessage(sample.get());
  EXPECT_EQ(out.client_id, "client-a");
  EXPECT_EQ(out.request_id, "req-1");
  ExpectSameRequest(in.request, out.request);
}

TEST(Mapping, UnsetOptionalsStayUnsetAndEmptySequencesStayEmpty) {
  Request r;
  r.model = "unicycle";
  r.start = {0, 0, 0};
  r.goal = {1, 1, 0};
  r.horizon = 5;
  r.bounds.u_max = Numbers{};  // given but empty: the validator must see it
  const RequestMessage out = ToRequestMessage(RequestSample({"c", "r", r}).get());
  ExpectSameRequest(r, out.request);
  EXPECT_FALSE(out.request.dt.has_value());
  EXPECT_FALSE(out.request.warm_start.has_value());
  EXPECT_FALSE(out.request.integrator.has_value());
  EXPECT_FALSE(out.request.model_definition.has_value());
  ASSERT_TRUE(out.request.bounds.u_max.has_value());
  EXPECT_TRUE(out.request.bounds.u_max->empty());
  EXPECT_FALSE(out.request.bounds.u_min.has_value());
}

// The rules of the wire that the value type cannot hold (limits.hpp): the sample is read as
// refused, with the message of its invalid_request reply; the ids are kept whole.
TEST(Mapping, SamplesBreakingAWireRuleAreReadAsRefused) {
  auto refused = [](const RequestMessage& m, const std::function<void(tlqr_idl_PlanRequest&)>& edit = {}) {
    const RequestSample sample(m);
    tlqr_idl_PlanRequest s = sample.get();
    if (edit) edit(s);
    return ToRequestMessage(s);
  };
  RequestMessage ok{"c", "r", FullRequest()};
  EXPECT_EQ(refused(ok).refused, "");

  RequestMessage m = ok;
  m.target_epoch = -1;
  EXPECT_EQ(refused(m).refused.rfind("target_epoch: must be >= 0, got -1; ", 0), 0u);
  m = ok;
  m.client_id = std::string(129, 'c');
  const RequestMessage long_client = refused(m);
  EXPECT_EQ(long_client.refused, "client_id: is 129 characters long; give at most 128 characters");
  EXPECT_EQ(long_client.client_id, m.client_id) << "the reply needs the id as sent";
  EXPECT_TRUE(long_client.request.model.empty()) << "a refused request is not read further";
  m = ok;
  m.request_id = std::string(1 << 20, 'r');
  EXPECT_EQ(refused(m).refused, "request_id: is 1048576 characters long; give at most 128 characters");
  m = ok;
  m.target_server = std::string(200, 't');
  EXPECT_EQ(refused(m).refused, "target_server: is 200 characters long; give at most 128 characters");
  m = ok;
  m.target_server = std::string(128, 't');
  m.client_id = std::string(128, 'c');
  EXPECT_EQ(refused(m).refused, "") << "128 characters is the limit, not beyond it";
  m = ok;
  m.request.model = std::string(65, 'x');
  EXPECT_EQ(refused(m).refused, "model: is 65 characters long; give at most 64 characters");
  m = ok;
  m.request.solver = std::string(8 << 20, 's');
  EXPECT_EQ(refused(m).refused, "solver: is 8388608 characters long; give at most 64 characters");
  m = ok;
  m.request.initial_guess = std::string(65, 'g');
  EXPECT_EQ(refused(m).refused, "initial_guess: is 65 characters long; give at most 64 characters");
  m = ok;
  m.request.replan_metric = std::string(65, 'm');
  EXPECT_EQ(refused(m).refused, "replan_metric: is 65 characters long; give at most 64 characters");
  m.request.replan_metric.reset();  // has_replan_metric false: the value is not looked at
  EXPECT_EQ(refused(m, [](tlqr_idl_PlanRequest& s) { s.replan_metric = const_cast<char*>("x"); }).refused, "");
  m = ok;
  m.request.model_params[std::string(65, 'p')] = 1;
  EXPECT_EQ(refused(m).refused, "model_params." + std::string(64, 'p') +
                                    "... (65 characters): is 65 characters long; give at most 64 characters");
  m = ok;
  for (int i = 0; i < 17; ++i) m.request.model_params["p" + std::to_string(i)] = i;
  EXPECT_EQ(refused(m).refused, "model_params: has 18 entries; give at most 16 (the model's own parameters)");

  // Two parameters with one name (a map cannot hold them; the sample can).
  tlqr_idl_ModelParam twice[3] = {{const_cast<char*>("wheelbase"), 0.5}, {const_cast<char*>("other"), 1},
                                  {const_cast<char*>("wheelbase"), 0.7}};
  const RequestMessage duplicate = refused(ok, [&](tlqr_idl_PlanRequest& s) {
    s.model_params._buffer = twice;
    s.model_params._length = s.model_params._maximum = 3;
  });
  EXPECT_EQ(duplicate.refused, "model_params.wheelbase: is given twice; give each key once");
  // Null strings (a foreign writer's) read as empty, never a crash.
  const RequestMessage nulls = refused(ok, [](tlqr_idl_PlanRequest& s) {
    s.model = nullptr;
    s.client_id = nullptr;
    s.target_server = nullptr;
  });
  EXPECT_EQ(nulls.refused, "");
  EXPECT_EQ(nulls.client_id, "");
  EXPECT_EQ(nulls.request.model, "");
}

Plan SomePlan(int K, int nx, int nu) {
  testing::Rng rng(1);
  Plan p;
  p.status = Status::kOk;
  p.model = "car";
  p.nx = nx;
  p.nu = nu;
  p.horizon = K;
  p.dt = 0.7;
  p.cost = 1.25;
  p.nominal.states = rng.Matrix(nx, K + 1);
  p.nominal.controls = rng.Matrix(nu, K);
  for (int t = 0; t < K; ++t) p.gains.push_back(rng.Matrix(nu, nx));
  p.covariance = std::vector<Eigen::MatrixXd>(K + 1, rng.Matrix(nx, nx));
  p.noise_sigma = 0.01;
  p.details = {"ipopt", 14, 2.5, 0, "Solve_Succeeded", 3, 1, 4.5, "converged"};
  p.plan_id = "srv-7";
  p.revision = 2;
  p.start_step = 5;
  p.replan_reason = "tracking_error";
  p.trigger_error = 0.4;
  return p;
}

TEST(Mapping, PlanRoundTripsExactly) {
  PlanMessage in;
  in.client_id = "c1";
  in.request_id = "r9";
  in.plan = SomePlan(4, 3, 2);
  in.replan_threshold = 0.25;
  in.server_id = "srv";
  in.solves_total = 42;
  in.request = FullRequest();
  in.request.warm_start.reset();
  const PlanMessage out = ToPlanMessage(PlanSample(in).get());
  const Plan& a = in.plan;
  const Plan& b = out.plan;
  EXPECT_EQ(out.client_id, "c1");
  EXPECT_EQ(out.request_id, "r9");
  EXPECT_EQ(out.server_id, "srv");
  EXPECT_EQ(out.solves_total, 42u);
  EXPECT_EQ(out.replan_threshold, 0.25);
  EXPECT_EQ(b.status, Status::kOk);
  EXPECT_EQ(b.nominal.states, a.nominal.states);
  EXPECT_EQ(b.nominal.controls, a.nominal.controls);
  ASSERT_EQ(b.gains.size(), a.gains.size());
  for (size_t t = 0; t < a.gains.size(); ++t) EXPECT_EQ(b.gains[t], a.gains[t]);
  ASSERT_TRUE(b.covariance.has_value());
  EXPECT_EQ((*b.covariance)[3], (*a.covariance)[3]);
  EXPECT_EQ(b.noise_sigma, a.noise_sigma);
  EXPECT_FALSE(b.predicted_cost.has_value());
  EXPECT_EQ(b.details.raw_message, "Solve_Succeeded");
  EXPECT_EQ(b.details.iterations, 14);
  EXPECT_EQ(b.plan_id, "srv-7");
  EXPECT_EQ(b.revision, 2);
  EXPECT_EQ(b.start_step, 5);
  EXPECT_EQ(b.replan_reason, "tracking_error");
  EXPECT_EQ(b.trigger_error, 0.4);
  ExpectSameRequest(in.request, out.request);
}

// Every field of the lists (PlanMessage's and the plan's own), each set to a value of its
// own, through the IDL sample and back: compared field by field through the list, a few by
// name, and the sample's layout checked against idl/tlqr.idl's conventions by hand.
PlanMessage DistinctPlanMessage() {
  PlanMessage m;
  m.client_id = "client-31";
  m.request_id = "request-32";
  m.plan = testing::DistinctPlan();
  m.replan_threshold = 33.5;
  m.server_id = "server-34";
  m.solves_total = 35;
  m.request = FullRequest();
  m.request.warm_start.reset();  // the sample never carries it
  m.requester = "requester-36";
  m.target_epoch = 37;
  m.publisher = "publisher-38";
  return m;
}

TEST(Mapping, EveryFieldOfAPlanMessageSurvivesTheSample) {
  const PlanMessage in = DistinctPlanMessage();
  ASSERT_EQ(testing::EveryFieldIsSet(in.plan), "");
  ASSERT_EQ(testing::EveryFieldIsSet(in), "");
  const PlanSample sample(in);
  const PlanMessage out = ToPlanMessage(sample.get());
  EXPECT_EQ(testing::DifferentFields(in.plan, out.plan), "");
  EXPECT_EQ(testing::DifferentFields(in, out), "");
  // By name.
  EXPECT_EQ(out.plan.details.start_index, 13);
  EXPECT_EQ(out.plan.details.raw_code, -10);
  EXPECT_EQ(out.plan.details.raw_message, "raw-message-11");
  EXPECT_EQ(out.plan.start_step, 19);
  EXPECT_EQ(out.plan.trigger_error, 21.5);
  EXPECT_EQ(out.plan.predicted_cost, 16.5);
  EXPECT_EQ(out.plan.nominal.states(2, 4), in.plan.nominal.states(2, 4));
  EXPECT_EQ(out.plan.gains[3](1, 2), in.plan.gains[3](1, 2));
  EXPECT_EQ((*out.plan.covariance)[4](2, 1), (*in.plan.covariance)[4](2, 1));
  EXPECT_EQ(out.publisher, "publisher-38");
  EXPECT_EQ(out.target_epoch, 37);
}

TEST(Mapping, ThePlanSampleHasTheIdlLayout) {
  const PlanMessage in = DistinctPlanMessage();
  const PlanSample sample(in);
  const tlqr_idl_Plan& s = sample.get();
  const Plan& p = in.plan;
  EXPECT_STREQ(s.client_id, "client-31");
  EXPECT_STREQ(s.request.client_id, "client-31") << "the embedded request carries the reply's ids";
  EXPECT_STREQ(s.request.request_id, "request-32");
  EXPECT_FALSE(s.request.has_warm_start);
  EXPECT_EQ(s.status, tlqr_idl_STATUS_OK);
  EXPECT_EQ(s.raw_code, -10);
  EXPECT_EQ(s.start_index, 13);
  EXPECT_STREQ(s.raw_message, "raw-message-11");
  // states (K+1)*nx with row t = x_t; gains K*nu*nx, L_t row-major; covariance Sigma_t row-major.
  ASSERT_EQ(s.states._length, 15u);
  EXPECT_EQ(s.states._buffer[3 * 4 + 2], p.nominal.states(2, 4));
  ASSERT_EQ(s.controls._length, 8u);
  EXPECT_EQ(s.controls._buffer[2 * 3 + 1], p.nominal.controls(1, 3));
  ASSERT_EQ(s.gains._length, 24u);
  EXPECT_EQ(s.gains._buffer[6 * 3 + 3 * 1 + 2], p.gains[3](1, 2));
  ASSERT_TRUE(s.has_covariance);
  ASSERT_EQ(s.covariance._length, 45u);
  EXPECT_EQ(s.covariance._buffer[9 * 4 + 3 * 2 + 1], (*p.covariance)[4](2, 1));
  EXPECT_TRUE(s.has_noise_sigma);
  EXPECT_EQ(s.noise_sigma, 0.015);
  EXPECT_EQ(s.trigger_error, 21.5);
  EXPECT_EQ(s.solves_total, 35u);
}

// A refusal echoes no request: its embedded request stays empty, ids included, so that a
// reply to an over-long id carries that id once (docs/protocol.md, Limits).
TEST(Mapping, ARefusalsEmbeddedRequestCarriesNoIds) {
  PlanMessage in;
  in.client_id = std::string(1000, 'c');
  in.request_id = std::string(1000, 'r');
  in.plan = Plan::Failure(Status::kInvalidRequest, "client_id: is 1000 characters long; give at most 128 characters");
  const PlanSample sample(in);
  EXPECT_EQ(std::strlen(sample.get().client_id), 1000u);
  EXPECT_STREQ(sample.get().request.client_id, "");
  EXPECT_STREQ(sample.get().request.request_id, "");
}

TEST(Mapping, FailuresSurviveTheSampleWithTheirParts) {
  PlanMessage refused;
  refused.plan = Plan::Failure(Status::kInvalidRequest, "horizon: is 0");
  refused.plan.plan_id = "srv-3";
  const PlanMessage a = ToPlanMessage(PlanSample(refused).get());
  EXPECT_EQ(testing::DifferentFields(refused.plan, a.plan), "");
  PlanMessage failed;
  failed.plan = testing::DistinctPlan();
  failed.plan.status = Status::kInfeasible;
  failed.plan.gains.clear();  // a failed solve: the last iterate, no gains, no covariance
  failed.plan.covariance.reset();
  const PlanMessage b = ToPlanMessage(PlanSample(failed).get());
  EXPECT_EQ(testing::DifferentFields(failed.plan, b.plan), "");
  EXPECT_EQ(b.plan.nominal.states.cols(), 5);
}

TEST(Mapping, EveryFieldOfTheReportsSurvivesTheSample) {
  const TrackingReport r{"client-1", "plan-2", 3, 4, Eigen::Vector3d(5.5, 6.5, 7.5), 8.5};
  ASSERT_EQ(testing::EveryFieldIsSet(r), "");
  EXPECT_EQ(testing::DifferentFields(r, ToTrackingReport(TrackingSample(r).get())), "");
  for (ReplanEventKind kind : {ReplanEventKind::kTriggered, ReplanEventKind::kPublished, ReplanEventKind::kFailed,
                               ReplanEventKind::kSkipped}) {
    const ReplanEvent e{"client-1", "plan-2", kind, 3, 4, 5, 6.5, 7.5, "reason-8", Status::kTimeout, "message-9"};
    if (kind != ReplanEventKind::kTriggered) {  // kTriggered is the default kind
      ASSERT_EQ(testing::EveryFieldIsSet(e), "");
    }
    EXPECT_EQ(testing::DifferentFields(e, ToReplanEvent(ReplanEventSample(e).get())), "");
  }
  ServerStatus st;
  st.server_id = "server-1";
  st.version = "version-2";
  st.workers = 3;
  st.queue_depth = 4;
  st.queue_capacity = 5;
  st.in_flight = 6;
  st.requests_total = 7;
  st.replies_total = 8;
  st.solves_total = 9;
  st.busy_total = 10;
  st.replans_total = 11;
  st.draining = true;
  st.accepts_requests = false;
  st.lease_ms = 12;
  st.solves_per_s = 13.5;
  st.load = 14.5;
  st.clients = 15;
  st.ignored_total = 16;
  st.host = "host-17";
  st.fenced_total = 18;
  ASSERT_EQ(testing::EveryFieldIsSet(st), "");
  const ServerStatus back = ToServerStatus(ServerStatusSample(st).get());
  EXPECT_EQ(testing::DifferentFields(st, back), "");
  EXPECT_EQ(back.fenced_total, 18u);
  EXPECT_EQ(back.host, "host-17");
  EXPECT_FALSE(back.accepts_requests);
}

TEST(Mapping, FailurePlanNeedsNoTrajectory) {
  PlanMessage in;
  in.plan = Plan::Failure(Status::kBusy, "queue full");
  const PlanMessage out = ToPlanMessage(PlanSample(in).get());
  EXPECT_EQ(out.plan.status, Status::kBusy);
  EXPECT_EQ(out.plan.message, "queue full");
  EXPECT_EQ(out.plan.nominal.states.size(), 0);
}

TEST(Mapping, InconsistentPlanSampleNamesTheField) {
  PlanMessage in;
  in.plan = SomePlan(4, 3, 2);
  PlanSample sample(in);
  tlqr_idl_Plan broken = sample.get();
  broken.horizon = 5;  // states now one column short
  try {
    ToPlanMessage(broken);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plan.states"), std::string::npos) << e.what();
  }
}

// The statuses of docs/plan.md and docs/protocol.md, written out: the C++ value, its JSON
// spelling and the IDL enumerator (idl/tlqr.idl numbers them in this order).
TEST(Mapping, StatusesMapBothWays) {
  struct Row {
    Status status;
    const char* text;
    tlqr_idl_PlanStatus idl;
    int idl_value;
  };
  const Row table[] = {
      {Status::kOk, "ok", tlqr_idl_STATUS_OK, 0},
      {Status::kInfeasible, "infeasible", tlqr_idl_STATUS_INFEASIBLE, 1},
      {Status::kMaxIterations, "max_iterations", tlqr_idl_STATUS_MAX_ITERATIONS, 2},
      {Status::kTimeout, "timeout", tlqr_idl_STATUS_TIMEOUT, 3},
      {Status::kInvalidRequest, "invalid_request", tlqr_idl_STATUS_INVALID_REQUEST, 4},
      {Status::kBusy, "busy", tlqr_idl_STATUS_BUSY, 5},
      {Status::kInternalError, "internal_error", tlqr_idl_STATUS_INTERNAL_ERROR, 6},
  };
  for (const Row& row : table) {
    EXPECT_EQ(ToString(row.status), row.text);
    EXPECT_EQ(StatusFromString(row.text), row.status) << row.text;
    EXPECT_EQ(ToIdl(row.status), row.idl) << row.text;
    EXPECT_EQ(static_cast<int>(row.idl), row.idl_value) << row.text << ": the wire value";
    EXPECT_EQ(FromIdl(row.idl), row.status) << row.text;
  }
  EXPECT_EQ(StatusFromString("OK"), std::nullopt) << "spellings are lower case";
  EXPECT_EQ(StatusFromString("STATUS_OK"), std::nullopt);
  EXPECT_EQ(StatusFromString(""), std::nullopt);
}

TEST(Mapping, TrackingReportAndReplanEventRoundTrip) {
  TrackingReport r{"c", "p", 1, 7, Eigen::Vector3d(1, 2, 3), 0.5};
  const TrackingReport r2 = ToTrackingReport(TrackingSample(r).get());
  EXPECT_EQ(r2.client_id, "c");
  EXPECT_EQ(r2.plan_id, "p");
  EXPECT_EQ(r2.revision, 1);
  EXPECT_EQ(r2.step, 7);
  EXPECT_EQ(r2.state, r.state);
  EXPECT_EQ(r2.error, 0.5);
  ReplanEvent e{"c", "p", ReplanEventKind::kSkipped, 1, 1, 7, 0.5, 0.25, "cool-down", Status::kOk, ""};
  const ReplanEvent e2 = ToReplanEvent(ReplanEventSample(e).get());
  EXPECT_EQ(e2.kind, ReplanEventKind::kSkipped);
  EXPECT_EQ(e2.reason, "cool-down");
  EXPECT_EQ(e2.threshold, 0.25);
}

}  // namespace
}  // namespace tlqr::dds
