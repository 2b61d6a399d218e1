// The ROS 2 mapping (transport/ros2, docs/ros2.md): names, the request's defaults, a request
// (model_definition included) written as a ROS 2 sample and read back, every malformed
// model_definition field refused naming the field, the tube's ellipses.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "field_texts.hpp"
#include "tlqr/ros2/mapping.hpp"
#include "tlqr/ros2/names.hpp"

namespace tlqr::ros2 {
namespace {

TEST(Ros2Names, TopicsAndServicesGetRmwCycloneddsPrefixesUnderTheNamespace) {
  const Names n("/fleet/tlqr");
  EXPECT_EQ(n.Topic("path"), "rt/fleet/tlqr/path");
  EXPECT_EQ(n.ServiceRequest("plan"), "rq/fleet/tlqr/planRequest");
  EXPECT_EQ(n.ServiceReply("plan"), "rr/fleet/tlqr/planReply");
  EXPECT_EQ(Names("/").Topic("path"), "rt/path");
  EXPECT_EQ(Names("/").Ros("plan"), "/plan");
}

TEST(Ros2Names, NamespacesAreChecked) {
  EXPECT_FALSE(NamespaceProblem("/tlqr"));
  EXPECT_FALSE(NamespaceProblem("/"));
  EXPECT_FALSE(NamespaceProblem("/a_1/b"));
  EXPECT_TRUE(NamespaceProblem(""));
  EXPECT_TRUE(NamespaceProblem("tlqr"));
  EXPECT_TRUE(NamespaceProblem("/tlqr/"));
  EXPECT_TRUE(NamespaceProblem("/a//b"));
  EXPECT_TRUE(NamespaceProblem("/a-b"));
  EXPECT_TRUE(NamespaceProblem("/1a"));
}

TEST(Ros2Mapping, ZeroAndEmptyFieldsAreLeftOutAndTheIdsComeFromTheHeader) {
  tlqr_msgs_srv_dds__Plan_Request_ s{};
  s.request_header_guid = 0xabcdefull;
  s.request_header_seq = 42;
  char empty[] = "", model[] = "unicycle";
  s.request.client_id = s.request.request_id = s.request.replan_metric = s.request.solver = empty;
  s.request.initial_guess = s.request.angle_error = s.request.integrator = empty;
  s.request.model = model;
  s.request.horizon = 7;
  const PlanCall call = FromPlanRequest(s);
  EXPECT_TRUE(call.refused.empty()) << call.refused;
  EXPECT_EQ(call.message.client_id, "ros2-0000000000abcdef");
  EXPECT_EQ(call.message.request_id, "42");
  const Request& r = call.message.request;
  EXPECT_EQ(r.model, "unicycle");
  EXPECT_EQ(r.horizon, 7);
  EXPECT_FALSE(r.dt);
  EXPECT_FALSE(r.replan_threshold);
  EXPECT_FALSE(r.deadline_ms);
  EXPECT_FALSE(r.noise_eps);
  EXPECT_FALSE(r.max_iterations);
  EXPECT_FALSE(r.bounds.u_min);
  EXPECT_FALSE(r.weights.Q);
  EXPECT_EQ(r.solver, "auto");
  EXPECT_EQ(r.starts, 1);
  EXPECT_FALSE(r.search_ms);
  EXPECT_FALSE(r.integrator);
  char rk4[] = "rk4";
  s.request.integrator = rk4;
  s.request.search_ms = 12.5;
  EXPECT_EQ(FromPlanRequest(s).message.request.integrator, std::optional<std::string>("rk4"));
  EXPECT_EQ(FromPlanRequest(s).message.request.search_ms, std::optional<double>(12.5));
  s.request.integrator = empty;
  s.request.search_ms = 0;
  s.request.dt = {1, 500000000};
  EXPECT_DOUBLE_EQ(*FromPlanRequest(s).message.request.dt, 1.5);
  s.request.dt = {0, 1000000000};
  EXPECT_NE(FromPlanRequest(s).refused.find("dt.nanosec"), std::string::npos);
}

// The paper car as a continuous model (docs/models.md "Models defined in the request").
ModelDefinition CarDefinition() {
  ModelDefinition d;
  d.states = {"px", "py", "theta"};
  d.controls = {"v", "phi"};
  d.parameters = {{"L", 0.5}, {"k", -2.25}};
  d.dynamics = {"v*cos(theta)", "v*sin(theta)", "k*0 + v*tan(phi)/L"};
  d.time = "continuous";
  d.dt = 0.7;
  d.u_min = {-0.6, -1.5};
  d.u_max = {0.6, 1.5};
  d.x_max = Numbers{10, 20, 30};
  d.angles = {"theta"};
  return d;
}

/// Every field a ROS 2 request carries, each away from its "left out" value.
dds::RequestMessage FullRequest() {
  dds::RequestMessage m;
  m.client_id = "robot7";
  m.request_id = "r-3";
  Request& r = m.request;
  r.model = "car";
  r.model_params = {{"wheelbase", 0.4}};
  r.start = {-1.5, 0.5, 0.0};
  r.goal = {-0.5, 1.0, 0.25};
  r.horizon = 20;
  r.dt = 0.7;
  r.bounds.u_min = Numbers{-0.5, -1.0};
  r.bounds.u_max = Numbers{0.5, 1.0};
  r.bounds.x_min = Numbers{-5, -5, -INFINITY};
  r.bounds.x_max = Numbers{5, 5, INFINITY};
  r.weights.Q = Numbers{1, 2, 3};
  r.weights.R = Numbers{1, 0.5, 0.5, 2};
  r.weights.Qf = Numbers{100, 100, 10};
  r.weights.Wx = Numbers{1, 1, 1};
  r.weights.Wu = Numbers{2, 2};
  r.obstacles = {Obstacle{{-1.0, 0.75}, 0.1}, Obstacle{{2.0, -3.0}, 0.5}};
  r.obstacle_margin = 0.05;
  r.terminal_equality = true;
  r.replan_threshold = 0.2;
  r.replan_metric = "mahalanobis";
  r.deadline_ms = 1500;
  r.solver = "riccati";
  r.initial_guess = "interpolate";
  r.starts = 4;
  r.noise_eps = 0.01;
  r.max_iterations = 77;
  r.angle_error = "plain";
  r.search_ms = 12.5;
  r.integrator = "rk4";
  return m;
}

// Field by field through Request's field list (field_texts.hpp): a field the mapping drops
// shows up by name. A Duration keeps nanoseconds: a dt within 1e-9 counts as the same.
void ExpectSameRequest(const dds::RequestMessage& x, const dds::RequestMessage& y) {
  EXPECT_EQ(x.client_id, y.client_id);
  EXPECT_EQ(x.request_id, y.request_id);
  Request b = y.request;
  auto near = [](const std::optional<double>& want, std::optional<double>& got) {
    if (want && got && std::abs(*want - *got) <= 1e-9) got = want;
  };
  near(x.request.dt, b.dt);
  if (x.request.model_definition && b.model_definition)
    near(x.request.model_definition->dt, b.model_definition->dt);
  EXPECT_EQ(testing::DifferentFields(x.request, b), "");
}

PlanCall ReadBack(const dds::RequestMessage& m) {
  const PlanRequestSample sample({0x99, 5}, m);
  PlanCall call = FromPlanRequest(sample.get());
  EXPECT_EQ(call.header, (RequestHeader{0x99, 5}));
  return call;
}

TEST(Ros2Mapping, EveryFieldOfARequestIsWrittenAndReadBack) {
  const dds::RequestMessage m = FullRequest();
  const PlanCall call = ReadBack(m);
  EXPECT_TRUE(call.refused.empty()) << call.refused;
  ExpectSameRequest(call.message, m);
  EXPECT_FALSE(call.message.request.model_definition);
}

TEST(Ros2Mapping, AModelDefinitionIsWrittenAndReadBack) {
  dds::RequestMessage m = FullRequest();
  m.request.model.clear();
  m.request.model_params.clear();
  m.request.model_definition = CarDefinition();
  const PlanCall call = ReadBack(m);
  EXPECT_TRUE(call.refused.empty()) << call.refused;
  ExpectSameRequest(call.message, m);
  // The sample as a ROS 2 client fills it: parameters as two parallel lists.
  const PlanRequestSample sample({1, 1}, m);
  const auto& d = sample.get().request.model_definition;
  ASSERT_EQ(d.parameter_names._length, 2u);
  EXPECT_STREQ(d.parameter_names._buffer[0], "L");
  EXPECT_EQ(d.parameter_values._buffer[0], 0.5);
  EXPECT_EQ(d.dt.sec, 0);
  EXPECT_EQ(d.dt.nanosec, 700000000u);
  // Left out: no x_min, no dt (the request's dt is then required, by the validator).
  m.request.model_definition->x_max.reset();
  m.request.model_definition->dt.reset();
  m.request.model_definition->angles.clear();
  ExpectSameRequest(ReadBack(m).message, m);
}

TEST(Ros2Mapping, ADefinitionWithAllFieldsEmptyIsNoneAndAnyFieldSetMakesOne) {
  dds::RequestMessage m = FullRequest();
  const PlanRequestSample sample({1, 1}, m);
  tlqr_msgs_srv_dds__Plan_Request_ s = sample.get();
  EXPECT_FALSE(FromPlanRequest(s).message.request.model_definition);
  s.request.model = nullptr;  // Text() reads it as ""
  s.request.model_param_names._length = s.request.model_param_values._length = 0;
  s.request.model_definition.dt = {1, 0};
  const PlanCall call = FromPlanRequest(s);
  EXPECT_TRUE(call.refused.empty()) << call.refused;
  ASSERT_TRUE(call.message.request.model_definition);
  EXPECT_EQ(call.message.request.model_definition->dt, std::optional<double>(1.0));
  EXPECT_TRUE(call.message.request.model_definition->states.empty());  // the validator refuses it
}

/// The refusal of `m` once `change` is applied to its written sample.
template <class Change>
std::string RefusalOf(const dds::RequestMessage& m, Change change) {
  const PlanRequestSample sample({1, 1}, m);
  tlqr_msgs_srv_dds__Plan_Request_ s = sample.get();
  std::vector<char*> texts;
  std::vector<double> numbers;
  change(s.request, s.request.model_definition, texts, numbers);
  const PlanCall call = FromPlanRequest(s);
  if (!call.refused.empty()) {
    EXPECT_FALSE(call.message.request.model_definition) << "a refused request keeps nothing";
  }
  return call.refused;
}

#define EXPECT_REFUSED(change, text)                                                      \
  do {                                                                                    \
    const std::string e = RefusalOf(defined, change);                                     \
    EXPECT_EQ(e.rfind(text, 0), 0u) << "refusal: " << e << "\nexpected to start: " << text; \
  } while (false)

TEST(Ros2Mapping, EveryMalformedDefinitionFieldIsRefusedNamingTheField) {
  dds::RequestMessage defined = FullRequest();
  defined.request.model.clear();
  defined.request.model_params.clear();
  defined.request.model_definition = CarDefinition();
  using Req = tlqr_msgs_msg_dds__PlanRequest_;
  using Def = tlqr_msgs_msg_dds__ModelDefinition_;
  using Texts = std::vector<char*>;
  using Doubles = std::vector<double>;
  static char kName[] = "x", kModel[] = "car";
  static std::string long_name(kMaxNameLength + 1, 'a'), long_expression(kMaxExpressionLength + 1, '1');
  // n copies of kName as the sequence `seq`.
  auto names = [](auto& seq, Texts& keep, std::size_t n) {
    keep.assign(n, kName);
    seq._buffer = keep.data();
    seq._length = seq._maximum = static_cast<uint32_t>(n);
  };
  auto doubles = [](auto& seq, Doubles& keep, std::size_t n) {
    keep.assign(n, 1.0);
    seq._buffer = keep.data();
    seq._length = seq._maximum = static_cast<uint32_t>(n);
  };
  EXPECT_EQ(RefusalOf(defined, [](Req&, Def&, Texts&, Doubles&) {}), "");

  EXPECT_REFUSED([](Req& r, Def&, Texts&, Doubles&) { r.model = kModel; },
                 "request.model, model_definition: give either a model name or a model_definition, not both");
  EXPECT_REFUSED(
      [&](Req& r, Def&, Texts& t, Doubles& v) {
        names(r.model_param_names, t, 1);
        doubles(r.model_param_values, v, 1);
      },
      "request.model_param_names: a defined model takes its parameters from model_definition.parameter_names");
  EXPECT_REFUSED([&](Req&, Def& d, Texts& t, Doubles&) { names(d.states, t, kMaxDefinedStates + 1); },
                 "request.model_definition.states: has 17 names; give at most 16");
  EXPECT_REFUSED([&](Req&, Def& d, Texts& t, Doubles&) { names(d.controls, t, kMaxDefinedControls + 1); },
                 "request.model_definition.controls: has 9 names; give at most 8");
  EXPECT_REFUSED([&](Req&, Def& d, Texts& t, Doubles&) { names(d.angles, t, kMaxDefinedStates + 1); },
                 "request.model_definition.angles: has 17 names; give at most 16");
  EXPECT_REFUSED([&](Req&, Def& d, Texts& t, Doubles&) { names(d.dynamics, t, kMaxDefinedStates + 1); },
                 "request.model_definition.dynamics: has 17 expressions; give at most 16");
  EXPECT_REFUSED(
      [&](Req&, Def& d, Texts& t, Doubles& v) {
        names(d.parameter_names, t, kMaxDefinedParameters + 1);
        doubles(d.parameter_values, v, kMaxDefinedParameters + 1);
      },
      "request.model_definition.parameter_names: has 33 names; give at most 32");
  EXPECT_REFUSED([&](Req&, Def& d, Texts&, Doubles& v) { doubles(d.parameter_values, v, 3); },
                 "request.model_definition.parameter_names, parameter_values: 2 names and 3 values; give one value per name");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.parameter_names._buffer[1] = d.parameter_names._buffer[0]; },
                 "request.model_definition.parameter_names[1]: 'L' is given twice; give each parameter once");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.states._buffer[1] = long_name.data(); },
                 "request.model_definition.states[1]: is 65 characters long; give at most 64 characters");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.controls._buffer[0] = long_name.data(); },
                 "request.model_definition.controls[0]: is 65 characters long");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.parameter_names._buffer[0] = long_name.data(); },
                 "request.model_definition.parameter_names[0]: is 65 characters long");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.angles._buffer[0] = long_name.data(); },
                 "request.model_definition.angles[0]: is 65 characters long");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.dynamics._buffer[2] = long_expression.data(); },
                 "request.model_definition.dynamics[2]: is 2001 characters long; give at most 2000 characters");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.time = long_name.data(); },
                 "request.model_definition.time: is 65 characters long");
  EXPECT_REFUSED([&](Req&, Def& d, Texts&, Doubles& v) { doubles(d.u_min, v, kMaxDefinedControls + 1); },
                 "request.model_definition.u_min: has 9 numbers; give at most 8");
  EXPECT_REFUSED([&](Req&, Def& d, Texts&, Doubles& v) { doubles(d.u_max, v, kMaxDefinedControls + 1); },
                 "request.model_definition.u_max: has 9 numbers; give at most 8");
  EXPECT_REFUSED([&](Req&, Def& d, Texts&, Doubles& v) { doubles(d.x_min, v, kMaxDefinedStates + 1); },
                 "request.model_definition.x_min: has 17 numbers; give at most 16");
  EXPECT_REFUSED([&](Req&, Def& d, Texts&, Doubles& v) { doubles(d.x_max, v, kMaxDefinedStates + 1); },
                 "request.model_definition.x_max: has 17 numbers; give at most 16");
  EXPECT_REFUSED([](Req&, Def& d, Texts&, Doubles&) { d.dt.nanosec = 1000000000u; },
                 "request.model_definition.dt.nanosec: must be below 1000000000");
  // At the limits: accepted by the mapping (the validator checks the rest).
  const std::string at_limit = RefusalOf(defined, [&](Req&, Def& d, Texts& t, Doubles&) {
    names(d.states, t, kMaxDefinedStates);
    static std::string name(kMaxNameLength, 'b'), expression(kMaxExpressionLength, '1');
    d.controls._buffer[0] = name.data();
    d.dynamics._buffer[0] = expression.data();
  });
  EXPECT_EQ(at_limit, "");
}

#undef EXPECT_REFUSED

TEST(Ros2Mapping, TheTwoSigmaEllipseOfADiagonalAndOfARotatedCovariance) {
  Ellipse e = TwoSigmaEllipse(4.0, 0.0, 1.0);
  EXPECT_DOUBLE_EQ(e.semi_major, 4.0);  // 2 sigma, sigma = 2
  EXPECT_DOUBLE_EQ(e.semi_minor, 2.0);
  EXPECT_DOUBLE_EQ(e.angle, 0.0);
  // Rotated by 45 degrees: R diag(4, 1) R' = [[2.5, 1.5], [1.5, 2.5]].
  e = TwoSigmaEllipse(2.5, 1.5, 2.5);
  EXPECT_NEAR(e.semi_major, 4.0, 1e-12);
  EXPECT_NEAR(e.semi_minor, 2.0, 1e-12);
  EXPECT_NEAR(e.angle, M_PI / 4, 1e-12);
}

}  // namespace
}  // namespace tlqr::ros2
