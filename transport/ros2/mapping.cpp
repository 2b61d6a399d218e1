#include "tlqr/ros2/mapping.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string_view>

#include "tlqr/types/limits.hpp"

namespace tlqr::ros2 {

namespace {

std::string Text(const char* s) { return s == nullptr ? std::string() : std::string(s); }

std::vector<double> Values(const dds_sequence_double& s) {
  if (s._length == 0 || s._buffer == nullptr) return {};
  return std::vector<double>(s._buffer, s._buffer + s._length);
}

std::optional<Numbers> Optional(const dds_sequence_double& s) {
  if (s._length == 0) return std::nullopt;
  return Values(s);
}

std::vector<std::string> Texts(const dds_sequence_string& s) {
  std::vector<std::string> v;
  v.reserve(s._length);
  for (uint32_t i = 0; i < s._length; ++i) v.push_back(Text(s._buffer[i]));
  return v;
}

std::size_t Length(const char* s) { return s == nullptr ? 0 : std::strlen(s); }

/// "<field>: has N <what>; give at most <max> (docs/models.md "Limits")" when `n` > `max`.
std::string CountError(const std::string& field, uint32_t n, std::size_t max, const char* what) {
  if (n <= max) return "";
  return field + ": has " + std::to_string(n) + " " + what + "; give at most " + std::to_string(max) +
         " (docs/models.md \"Limits\")";
}

/// A list of names or expressions of a definition: at most `max` entries of at most
/// `length` characters each, checked before anything is copied.
std::string TextsError(const std::string& field, const dds_sequence_string& s, std::size_t max, const char* what,
                       std::size_t length) {
  if (std::string e = CountError(field, s._length, max, what); !e.empty()) return e;
  for (uint32_t i = 0; i < s._length; ++i) {
    const std::string e = LengthError(field + "[" + std::to_string(i) + "]", Length(s._buffer[i]), length);
    if (!e.empty()) return e;
  }
  return "";
}

/// A ModelDefinition whose fields are all empty or zero: the request has none.
bool IsEmpty(const tlqr_msgs_msg_dds__ModelDefinition_& d) {
  return d.states._length == 0 && d.controls._length == 0 && d.parameter_names._length == 0 &&
         d.parameter_values._length == 0 && d.dynamics._length == 0 && Length(d.time) == 0 && d.dt.sec == 0 &&
         d.dt.nanosec == 0 && d.u_min._length == 0 && d.u_max._length == 0 && d.x_min._length == 0 &&
         d.x_max._length == 0 && d.angles._length == 0;
}

/// The definition of a ROS 2 request, or the message (its field first, after
/// "model_definition.") of the rule it breaks: the counts and lengths of docs/models.md
/// "Limits", one value per parameter name, each parameter once, a valid dt. The rest (the
/// names' spelling, the expressions, the bounds against the counts) is the validator's.
std::string ToDefinition(const tlqr_msgs_msg_dds__ModelDefinition_& d, ModelDefinition& out) {
  const std::pair<const char*, const dds_sequence_string*> names[] = {
      {"states", &d.states}, {"controls", &d.controls}, {"angles", &d.angles}};
  for (const auto& [field, seq] : names) {
    const auto max = static_cast<std::size_t>(std::string_view(field) == "controls" ? kMaxDefinedControls
                                                                                      : kMaxDefinedStates);
    if (std::string e = TextsError(field, *seq, max, "names", kMaxNameLength); !e.empty()) return e;
  }
  if (std::string e = TextsError("dynamics", d.dynamics, static_cast<std::size_t>(kMaxDefinedStates), "expressions",
                                 kMaxExpressionLength);
      !e.empty()) {
    return e;
  }
  if (d.parameter_names._length != d.parameter_values._length) {
    return "parameter_names, parameter_values: " + std::to_string(d.parameter_names._length) + " names and " +
           std::to_string(d.parameter_values._length) + " values; give one value per name";
  }
  if (std::string e = TextsError("parameter_names", d.parameter_names,
                                 static_cast<std::size_t>(kMaxDefinedParameters), "names", kMaxNameLength);
      !e.empty()) {
    return e;
  }
  if (std::string e = LengthError("time", Length(d.time), kMaxNameLength); !e.empty()) return e;
  const std::pair<const char*, const dds_sequence_double*> numbers[] = {
      {"u_min", &d.u_min}, {"u_max", &d.u_max}, {"x_min", &d.x_min}, {"x_max", &d.x_max}};
  for (const auto& [field, seq] : numbers) {
    const auto max = static_cast<std::size_t>(field[0] == 'u' ? kMaxDefinedControls : kMaxDefinedStates);
    if (std::string e = CountError(field, seq->_length, max, "numbers"); !e.empty()) return e;
  }
  if (d.dt.nanosec >= 1000000000u) return "dt.nanosec: must be below 1000000000";
  out.states = Texts(d.states);
  out.controls = Texts(d.controls);
  for (uint32_t i = 0; i < d.parameter_names._length; ++i) {
    const std::string name = Text(d.parameter_names._buffer[i]);
    if (!out.parameters.emplace(name, d.parameter_values._buffer[i]).second) {
      return "parameter_names[" + std::to_string(i) + "]: " + Quote(name) +
             " is given twice; give each parameter once";
    }
  }
  out.dynamics = Texts(d.dynamics);
  out.time = Text(d.time);
  if (d.dt.sec != 0 || d.dt.nanosec != 0) out.dt = d.dt.sec + d.dt.nanosec * 1e-9;
  out.u_min = Values(d.u_min);
  out.u_max = Values(d.u_max);
  out.x_min = Optional(d.x_min);
  out.x_max = Optional(d.x_max);
  out.angles = Texts(d.angles);
  return "";
}

std::string Hex16(std::uint64_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) out[i] = kDigits[v & 15];
  return out;
}

const char* KindName(dds::ReplanEventKind k) {
  switch (k) {
    case dds::ReplanEventKind::kTriggered: return "triggered";
    case dds::ReplanEventKind::kPublished: return "published";
    case dds::ReplanEventKind::kFailed: return "failed";
    case dds::ReplanEventKind::kSkipped: return "skipped";
  }
  return "unknown";
}

template <class Seq, class T>
void Point(Seq& seq, T* data, std::size_t n) {
  seq._maximum = seq._length = static_cast<uint32_t>(n);
  seq._buffer = n == 0 ? nullptr : data;
  seq._release = false;
}

std_msgs_msg_dds__Header_ Header(char* frame, RosTime t) {
  std_msgs_msg_dds__Header_ h{};
  h.stamp.sec = t.sec;
  h.stamp.nanosec = t.nanosec;
  h.frame_id = frame;
  return h;
}

/// Column-major Eigen matrix columns, one after the other: step-major for states (nx x K+1).
std::vector<double> StepMajor(const Eigen::MatrixXd& m) {
  return std::vector<double>(m.data(), m.data() + m.size());
}

}  // namespace

RosTime RosTime::Now() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch()).count();
  RosTime t;
  t.sec = static_cast<std::int32_t>(ns / 1000000000);
  t.nanosec = static_cast<std::uint32_t>(ns % 1000000000);
  return t;
}

RosTime RosTime::FromSeconds(double s) {
  RosTime t;
  const double whole = std::floor(s);
  t.sec = static_cast<std::int32_t>(whole);
  auto ns = static_cast<std::int64_t>(std::llround((s - whole) * 1e9));
  if (ns >= 1000000000) {
    ++t.sec;
    ns -= 1000000000;
  }
  t.nanosec = static_cast<std::uint32_t>(ns);
  return t;
}

builtin_interfaces_msg_dds__Duration_ ToDuration(double s) {
  const RosTime t = RosTime::FromSeconds(std::isfinite(s) ? s : 0.0);
  return {t.sec, t.nanosec};
}

char* Storage::Str(std::string s) { return strings_.emplace_back(std::move(s)).data(); }

PlanCall FromPlanRequest(const tlqr_msgs_srv_dds__Plan_Request_& sample) {
  PlanCall call;
  call.header = {sample.request_header_guid, sample.request_header_seq};
  const tlqr_msgs_msg_dds__PlanRequest_& s = sample.request;
  dds::RequestMessage& m = call.message;
  m.client_id = Text(s.client_id);
  m.request_id = Text(s.request_id);
  if (m.client_id.empty()) m.client_id = "ros2-" + Hex16(call.header.guid);
  if (m.request_id.empty()) m.request_id = std::to_string(call.header.seq);
  auto refuse = [&](std::string why) {
    call.refused = "request." + why;
    m.request = Request{};
    return call;
  };
  if (m.client_id.size() > kMaxIdLength || m.request_id.size() > kMaxIdLength) {
    m.client_id.resize(std::min(m.client_id.size(), kMaxIdLength));
    m.request_id.resize(std::min(m.request_id.size(), kMaxIdLength));
    return refuse("client_id, request_id: longer than " + std::to_string(kMaxIdLength) +
                  " characters; use shorter ids");
  }
  Request& r = m.request;
  r.model = Text(s.model);
  if (r.model.size() > kMaxNameLength) return refuse("model: longer than " + std::to_string(kMaxNameLength) + " characters");
  if (s.model_param_names._length != s.model_param_values._length) {
    return refuse("model_param_names, model_param_values: " + std::to_string(s.model_param_names._length) +
                  " names and " + std::to_string(s.model_param_values._length) +
                  " values; give one value per name");
  }
  if (s.model_param_names._length > kMaxModelParams) {
    return refuse("model_param_names: more than " + std::to_string(kMaxModelParams) + " parameters");
  }
  for (uint32_t i = 0; i < s.model_param_names._length; ++i) {
    const std::string name = Text(s.model_param_names._buffer[i]);
    if (name.size() > kMaxNameLength) return refuse("model_param_names: a name longer than " + std::to_string(kMaxNameLength) + " characters");
    if (!r.model_params.emplace(name, s.model_param_values._buffer[i]).second) {
      return refuse("model_param_names: " + Quote(name) + " is given twice; give each parameter once");
    }
  }
  r.start = Values(s.start);
  r.goal = Values(s.goal);
  if (s.horizon > static_cast<uint32_t>(kMaxHorizon)) {
    return refuse("horizon: " + std::to_string(s.horizon) + " is more than " + std::to_string(kMaxHorizon) +
                  " steps; plan a shorter horizon");
  }
  r.horizon = static_cast<int>(s.horizon);
  if (s.dt.nanosec >= 1000000000u) return refuse("dt.nanosec: must be below 1000000000");
  if (s.dt.sec != 0 || s.dt.nanosec != 0) r.dt = s.dt.sec + s.dt.nanosec * 1e-9;
  r.bounds.u_min = Optional(s.u_min);
  r.bounds.u_max = Optional(s.u_max);
  r.bounds.x_min = Optional(s.x_min);
  r.bounds.x_max = Optional(s.x_max);
  r.weights.Q = Optional(s.q);
  r.weights.R = Optional(s.r);
  r.weights.Qf = Optional(s.qf);
  r.weights.Wx = Optional(s.wx);
  r.weights.Wu = Optional(s.wu);
  if (s.obstacles._length > static_cast<uint32_t>(kMaxObstacles)) {
    return refuse("obstacles: more than " + std::to_string(kMaxObstacles));
  }
  for (uint32_t i = 0; i < s.obstacles._length; ++i) {
    const auto& o = s.obstacles._buffer[i];
    r.obstacles.push_back(Obstacle{{o.x, o.y}, o.radius});
  }
  r.obstacle_margin = s.obstacle_margin;
  r.terminal_equality = s.terminal_equality;
  if (s.replan_threshold != 0) r.replan_threshold = s.replan_threshold;
  if (s.replan_metric != nullptr && *s.replan_metric) r.replan_metric = Text(s.replan_metric);
  if (s.deadline_ms != 0) r.deadline_ms = s.deadline_ms;
  if (s.solver != nullptr && *s.solver) r.solver = Text(s.solver);
  if (s.initial_guess != nullptr && *s.initial_guess) r.initial_guess = Text(s.initial_guess);
  if (s.starts > static_cast<uint32_t>(kMaxStarts)) return refuse("starts: more than " + std::to_string(kMaxStarts));
  r.starts = s.starts == 0 ? 1 : static_cast<int>(s.starts);
  if (s.noise_eps != 0) r.noise_eps = s.noise_eps;
  if (s.max_iterations > static_cast<uint32_t>(kMaxIterationsLimit)) {
    return refuse("max_iterations: more than " + std::to_string(kMaxIterationsLimit));
  }
  if (s.max_iterations != 0) r.max_iterations = static_cast<int>(s.max_iterations);
  if (s.angle_error != nullptr && *s.angle_error) r.angle_error = Text(s.angle_error);
  if (s.search_ms != 0) r.search_ms = s.search_ms;
  if (s.integrator != nullptr && *s.integrator) r.integrator = Text(s.integrator);
  for (const std::string* text : {&r.solver, &r.initial_guess}) {
    if (text->size() > kMaxNameLength) return refuse("solver, initial_guess: longer than " + std::to_string(kMaxNameLength) + " characters");
  }
  if (!IsEmpty(s.model_definition)) {
    if (!r.model.empty()) {
      return refuse("model, model_definition: give either a model name or a model_definition, not both; "
                    "leave model empty");
    }
    if (!r.model_params.empty()) {
      return refuse("model_param_names: a defined model takes its parameters from "
                    "model_definition.parameter_names and parameter_values; leave model_param_names empty");
    }
    ModelDefinition d;
    if (std::string e = ToDefinition(s.model_definition, d); !e.empty()) return refuse("model_definition." + e);
    r.model_definition = std::move(d);
  }
  return call;
}

template <class Seq>
void PlanRequestSample::PutTexts(Seq& seq, const std::vector<std::string>& v) {
  std::vector<char*> items;
  items.reserve(v.size());
  for (const auto& text : v) items.push_back(Str(text));
  const std::size_t n = items.size();
  Point(seq, Keep(std::move(items)), n);
}

template <class Seq>
void PlanRequestSample::PutNumbers(Seq& seq, const std::vector<double>& v) {
  Point(seq, Keep(v), v.size());
}

PlanRequestSample::PlanRequestSample(RequestHeader header, const dds::RequestMessage& m) {
  s_.request_header_guid = header.guid;
  s_.request_header_seq = header.seq;
  tlqr_msgs_msg_dds__PlanRequest_& s = s_.request;
  const Request& r = m.request;
  auto text = [this](const std::optional<std::string>& v) { return Str(v.value_or("")); };
  auto numbers = [this](auto& seq, const std::optional<tlqr::Numbers>& v) {
    PutNumbers(seq, v.value_or(tlqr::Numbers{}));
  };
  s.client_id = Str(m.client_id);
  s.request_id = Str(m.request_id);
  s.model = Str(r.model);
  std::vector<std::string> names;
  std::vector<double> values;
  for (const auto& [name, value] : r.model_params) names.push_back(name), values.push_back(value);
  PutTexts(s.model_param_names, names);
  PutNumbers(s.model_param_values, values);
  PutNumbers(s.start, r.start);
  PutNumbers(s.goal, r.goal);
  s.horizon = static_cast<uint32_t>(std::max(r.horizon, 0));
  s.dt = r.dt ? ToDuration(*r.dt) : builtin_interfaces_msg_dds__Duration_{};
  numbers(s.u_min, r.bounds.u_min);
  numbers(s.u_max, r.bounds.u_max);
  numbers(s.x_min, r.bounds.x_min);
  numbers(s.x_max, r.bounds.x_max);
  numbers(s.q, r.weights.Q);
  numbers(s.r, r.weights.R);
  numbers(s.qf, r.weights.Qf);
  numbers(s.wx, r.weights.Wx);
  numbers(s.wu, r.weights.Wu);
  std::vector<tlqr_msgs_msg_dds__Obstacle_> obstacles;
  for (const Obstacle& o : r.obstacles) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    obstacles.push_back({o.center.size() > 0 ? o.center[0] : nan, o.center.size() > 1 ? o.center[1] : nan, o.radius});
  }
  const std::size_t no = obstacles.size();
  Point(s.obstacles, Keep(std::move(obstacles)), no);
  s.obstacle_margin = r.obstacle_margin;
  s.terminal_equality = r.terminal_equality;
  s.replan_threshold = r.replan_threshold.value_or(0.0);
  s.replan_metric = text(r.replan_metric);
  s.deadline_ms = r.deadline_ms.value_or(0.0);
  s.solver = Str(r.solver);
  s.initial_guess = Str(r.initial_guess);
  s.starts = static_cast<uint32_t>(std::max(r.starts, 0));
  s.noise_eps = r.noise_eps.value_or(0.0);
  s.max_iterations = static_cast<uint32_t>(std::max(r.max_iterations.value_or(0), 0));
  s.angle_error = text(r.angle_error);
  s.search_ms = r.search_ms.value_or(0.0);
  s.integrator = text(r.integrator);
  tlqr_msgs_msg_dds__ModelDefinition_& d = s.model_definition;
  d.time = Str("");
  if (r.model_definition) {
    const ModelDefinition& def = *r.model_definition;
    PutTexts(d.states, def.states);
    PutTexts(d.controls, def.controls);
    names.clear();
    values.clear();
    for (const auto& [name, value] : def.parameters) names.push_back(name), values.push_back(value);
    PutTexts(d.parameter_names, names);
    PutNumbers(d.parameter_values, values);
    PutTexts(d.dynamics, def.dynamics);
    d.time = Str(def.time);
    d.dt = def.dt ? ToDuration(*def.dt) : builtin_interfaces_msg_dds__Duration_{};
    PutNumbers(d.u_min, def.u_min);
    PutNumbers(d.u_max, def.u_max);
    numbers(d.x_min, def.x_min);
    numbers(d.x_max, def.x_max);
    PutTexts(d.angles, def.angles);
  }
}

PolicySample::PolicySample(const dds::PlanMessage& m, const std::string& frame_id, RosTime stamp) {
  const Plan& p = m.plan;
  s_.header = Header(Str(frame_id), stamp);
  s_.client_id = Str(m.client_id);
  s_.request_id = Str(m.request_id);
  s_.status = Str(std::string(ToString(p.status)));
  s_.message = Str(p.message);
  s_.plan_id = Str(p.plan_id);
  s_.revision = p.revision;
  s_.start_step = p.start_step;
  s_.model = Str(p.model);
  s_.nx = static_cast<uint32_t>(std::max(p.nx, 0));
  s_.nu = static_cast<uint32_t>(std::max(p.nu, 0));
  s_.horizon = static_cast<uint32_t>(std::max(p.horizon, 0));
  s_.dt = ToDuration(p.dt);
  s_.cost = p.cost;
  auto states = StepMajor(p.nominal.states);
  Point(s_.states, Keep(std::move(states)), static_cast<std::size_t>(p.nominal.states.size()));
  auto controls = StepMajor(p.nominal.controls);
  Point(s_.controls, Keep(std::move(controls)), static_cast<std::size_t>(p.nominal.controls.size()));
  std::vector<double> gains;
  for (std::size_t t = 0; t < p.gains.size(); ++t) {
    const auto L = p.gains[t];
    for (int j = 0; j < L.rows(); ++j) {
      for (int i = 0; i < L.cols(); ++i) gains.push_back(L(j, i));
    }
  }
  const std::size_t ng = gains.size();
  Point(s_.gains, Keep(std::move(gains)), ng);
  std::vector<double> cov;
  if (p.covariance) {
    for (const Eigen::MatrixXd& S : *p.covariance) {
      for (int i = 0; i < S.rows(); ++i) {
        for (int k = 0; k < S.cols(); ++k) cov.push_back(S(i, k));
      }
    }
  }
  const std::size_t nc = cov.size();
  Point(s_.covariance, Keep(std::move(cov)), nc);
  s_.noise_sigma = p.noise_sigma.value_or(0.0);
  s_.predicted_cost = p.predicted_cost.value_or(0.0);
  s_.solver = Str(p.details.solver);
  s_.iterations = p.details.iterations;
  s_.solve_time_ms = p.details.solve_time_ms;
  s_.replan_reason = Str(p.replan_reason);
  s_.trigger_error = p.trigger_error;
  s_.server_id = Str(m.server_id);
  s_.search_ms = p.details.search_ms;
  s_.stop_reason = Str(p.details.stop_reason);
}

PlanReplySample::PlanReplySample(RequestHeader header, const dds::PlanMessage& m, const std::string& frame_id,
                                 RosTime stamp)
    : policy_(m, frame_id, stamp) {
  s_.request_header_guid = header.guid;
  s_.request_header_seq = header.seq;
  s_.policy = policy_.get();
}

namespace {
double Yaw(const Eigen::MatrixXd& x, int t) {
  const int n = static_cast<int>(x.cols());
  if (x.rows() < 2 || n < 2) return 0.0;
  const int a = t + 1 < n ? t : t - 1;
  const double dx = x(0, a + 1) - x(0, a), dy = x(1, a + 1) - x(1, a);
  if (dx == 0 && dy == 0) return t > 0 ? Yaw(x, t - 1) : 0.0;
  return std::atan2(dy, dx);
}
geometry_msgs_msg_dds__Quaternion_ YawQuaternion(double yaw) {
  return {0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2)};
}
}  // namespace

PathSample::PathSample(const dds::PlanMessage& m, const std::string& frame_id, RosTime stamp) {
  char* frame = Str(frame_id);
  s_.header = Header(frame, stamp);
  const Eigen::MatrixXd& x = m.plan.nominal.states;
  if (m.plan.ok() && x.rows() >= 2) {
    poses_.resize(static_cast<std::size_t>(x.cols()));
    for (int t = 0; t < x.cols(); ++t) {
      auto& pose = poses_[static_cast<std::size_t>(t)];
      pose.header = Header(frame, RosTime::FromSeconds(stamp.seconds() + t * m.plan.dt));
      pose.pose.position = {x(0, t), x(1, t), 0.0};
      pose.pose.orientation = YawQuaternion(Yaw(x, t));
    }
  }
  Point(s_.poses, poses_.data(), poses_.size());
}

Ellipse TwoSigmaEllipse(double sxx, double sxy, double syy) {
  const double mean = (sxx + syy) / 2, half = (sxx - syy) / 2;
  const double r = std::sqrt(half * half + sxy * sxy);
  Ellipse e;
  e.semi_major = 2 * std::sqrt(std::max(mean + r, 0.0));
  e.semi_minor = 2 * std::sqrt(std::max(mean - r, 0.0));
  e.angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  return e;
}

TubeSample::TubeSample(const dds::PlanMessage& m, const std::string& frame_id, RosTime stamp, int previous_markers) {
  char* frame = Str(frame_id);
  char* ns = Str("tlqr_tube/" + m.client_id);
  char* empty = Str("");
  auto marker = [&](int id, int action) {
    visualization_msgs_msg_dds__Marker_ k{};
    k.header = Header(frame, stamp);
    k.ns = ns;
    k.id = id;
    k.type = 3;  // CYLINDER
    k.action = action;
    k.pose.orientation.w = 1.0;
    k.texture_resource = k.text = k.mesh_resource = empty;
    k.texture.header = Header(frame, stamp);
    k.texture.format = empty;
    k.mesh_file.filename = empty;
    return k;
  };
  const Plan& p = m.plan;
  const Eigen::MatrixXd& x = p.nominal.states;
  if (p.ok() && p.covariance && x.rows() >= 2 && p.nx >= 2) {
    for (int t = 0; t < static_cast<int>(p.covariance->size()) && t < x.cols(); ++t) {
      const Eigen::MatrixXd& S = (*p.covariance)[static_cast<std::size_t>(t)];
      const Ellipse e = TwoSigmaEllipse(S(0, 0), S(0, 1), S(1, 1));
      auto k = marker(t, 0);  // ADD
      k.pose.position = {x(0, t), x(1, t), 0.0};
      k.pose.orientation = YawQuaternion(e.angle);
      k.scale = {2 * e.semi_major, 2 * e.semi_minor, 0.01};  // diameters
      k.color = {0.2f, 0.5f, 1.0f, 0.25f};
      list_.push_back(k);
    }
  }
  markers_ = static_cast<int>(list_.size());
  for (int id = markers_; id < previous_markers; ++id) list_.push_back(marker(id, 2));  // DELETE
  Point(s_.markers, list_.data(), list_.size());
}

ReplanEventSample::ReplanEventSample(const dds::ReplanEvent& e, const std::string& frame_id, RosTime stamp) {
  s_.header = Header(Str(frame_id), stamp);
  s_.client_id = Str(e.client_id);
  s_.plan_id = Str(e.plan_id);
  s_.kind = Str(KindName(e.kind));
  s_.from_revision = e.from_revision;
  s_.to_revision = e.to_revision;
  s_.step = e.step;
  s_.trigger_error = e.trigger_error;
  s_.threshold = e.threshold;
  s_.reason = Str(e.reason);
  s_.status = Str(std::string(ToString(e.status)));
  s_.message = Str(e.message);
}

dds::TrackingReport FromTrackingReport(const tlqr_msgs_msg_dds__TrackingReport_& s) {
  dds::TrackingReport r;
  r.client_id = Text(s.client_id);
  r.plan_id = Text(s.plan_id);
  r.revision = s.revision;
  r.step = s.step;
  const auto v = Values(s.state);
  r.state = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  r.error = s.error;
  return r;
}

}  // namespace tlqr::ros2
