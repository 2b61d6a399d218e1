#include "tlqr/dds/mapping.hpp"

#include <cstring>
#include <initializer_list>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "tlqr/types/limits.hpp"

namespace tlqr::dds {

namespace {

char* Str(const std::string& s) { return const_cast<char*>(s.c_str()); }
std::string Text(const char* s) { return s != nullptr ? std::string(s) : std::string(); }

tlqr_idl_Doubles View(const double* data, size_t n) {
  tlqr_idl_Doubles seq{};
  seq._maximum = seq._length = static_cast<uint32_t>(n);
  seq._buffer = const_cast<double*>(data);
  seq._release = false;
  return seq;
}
tlqr_idl_Doubles View(const Numbers& v) { return View(v.data(), v.size()); }
template <class Derived>
tlqr_idl_Doubles View(const Eigen::DenseBase<Derived>& m) {
  return View(m.derived().data(), static_cast<size_t>(m.size()));
}

Numbers Copy(const tlqr_idl_Doubles& seq) {
  return seq._length == 0 ? Numbers() : Numbers(seq._buffer, seq._buffer + seq._length);
}

// Sets has/value from an optional.
template <class T, class V, class F>
void SetOpt(bool& has, V& value, const std::optional<T>& opt, F&& convert) {
  has = opt.has_value();
  if (has) value = convert(*opt);
}
template <class T>
void SetOpt(bool& has, T& value, const std::optional<T>& opt) {
  SetOpt(has, value, opt, [](const T& x) { return x; });
}
template <class T, class V, class F>
std::optional<T> GetOpt(bool has, const V& value, F&& convert) {
  return has ? std::optional<T>(convert(value)) : std::nullopt;
}

tlqr_idl_DoubleRows RowsView(const NumberRows& rows, SampleStorage& storage) {
  std::vector<tlqr_idl_Doubles> views;
  views.reserve(rows.size());
  for (const auto& row : rows) views.push_back(View(row));
  tlqr_idl_DoubleRows seq{};
  seq._maximum = seq._length = static_cast<uint32_t>(views.size());
  seq._buffer = storage.Keep(std::move(views));
  seq._release = false;
  return seq;
}

NumberRows CopyRows(const tlqr_idl_DoubleRows& seq) {
  NumberRows rows;
  rows.reserve(seq._length);
  for (uint32_t i = 0; i < seq._length; ++i) rows.push_back(Copy(seq._buffer[i]));
  return rows;
}

tlqr_idl_Strings StringsView(const std::vector<std::string>& v, SampleStorage& storage) {
  std::vector<char*> items;
  for (const auto& text : v) items.push_back(Str(text));
  tlqr_idl_Strings seq{};
  seq._maximum = seq._length = static_cast<uint32_t>(items.size());
  seq._buffer = storage.Keep(std::move(items));
  seq._release = false;
  return seq;
}

std::vector<std::string> CopyStrings(const tlqr_idl_Strings& seq) {
  std::vector<std::string> v;
  for (uint32_t i = 0; i < seq._length; ++i) v.push_back(Text(seq._buffer[i]));
  return v;
}

void FillDefinition(tlqr_idl_ModelDefinition& s, const ModelDefinition& d, SampleStorage& storage) {
  s.states = StringsView(d.states, storage);
  s.controls = StringsView(d.controls, storage);
  std::vector<tlqr_idl_ModelParam> params;
  for (const auto& [name, value] : d.parameters) params.push_back({Str(name), value});
  s.parameters._maximum = s.parameters._length = static_cast<uint32_t>(params.size());
  s.parameters._buffer = storage.Keep(std::move(params));
  s.dynamics = StringsView(d.dynamics, storage);
  s.time = Str(d.time);
  SetOpt(s.has_dt, s.dt, d.dt);
  s.u_min = View(d.u_min);
  s.u_max = View(d.u_max);
  auto view = [](const Numbers& v) { return View(v); };
  SetOpt(s.has_x_min, s.x_min, d.x_min, view);
  SetOpt(s.has_x_max, s.x_max, d.x_max, view);
  s.angles = StringsView(d.angles, storage);
}

ModelDefinition ToDefinition(const tlqr_idl_ModelDefinition& s) {
  ModelDefinition d;
  d.states = CopyStrings(s.states);
  d.controls = CopyStrings(s.controls);
  for (uint32_t i = 0; i < s.parameters._length; ++i)
    d.parameters[Text(s.parameters._buffer[i].name)] = s.parameters._buffer[i].value;
  d.dynamics = CopyStrings(s.dynamics);
  d.time = Text(s.time);
  d.dt = GetOpt<double>(s.has_dt, s.dt, [](double x) { return x; });
  d.u_min = Copy(s.u_min);
  d.u_max = Copy(s.u_max);
  d.x_min = GetOpt<Numbers>(s.has_x_min, s.x_min, Copy);
  d.x_max = GetOpt<Numbers>(s.has_x_max, s.x_max, Copy);
  d.angles = CopyStrings(s.angles);
  return d;
}

void FillRequest(tlqr_idl_PlanRequest& s, const std::string& client_id,
                 const std::string& request_id, const Request& r, SampleStorage& storage) {
  s.client_id = Str(client_id);
  s.request_id = Str(request_id);
  s.model = Str(r.model);
  std::vector<tlqr_idl_ModelParam> params;
  for (const auto& [name, value] : r.model_params) params.push_back({Str(name), value});
  s.model_params._maximum = s.model_params._length = static_cast<uint32_t>(params.size());
  s.model_params._buffer = storage.Keep(std::move(params));
  s.start = View(r.start);
  s.goal = View(r.goal);
  s.horizon = r.horizon;
  SetOpt(s.has_dt, s.dt, r.dt);
  auto view = [](const Numbers& v) { return View(v); };
  SetOpt(s.bounds.has_u_min, s.bounds.u_min, r.bounds.u_min, view);
  SetOpt(s.bounds.has_u_max, s.bounds.u_max, r.bounds.u_max, view);
  SetOpt(s.bounds.has_x_min, s.bounds.x_min, r.bounds.x_min, view);
  SetOpt(s.bounds.has_x_max, s.bounds.x_max, r.bounds.x_max, view);
  SetOpt(s.weights.has_Q, s.weights.Q, r.weights.Q, view);
  SetOpt(s.weights.has_R, s.weights.R, r.weights.R, view);
  SetOpt(s.weights.has_Qf, s.weights.Qf, r.weights.Qf, view);
  SetOpt(s.weights.has_Wx, s.weights.Wx, r.weights.Wx, view);
  SetOpt(s.weights.has_Wu, s.weights.Wu, r.weights.Wu, view);
  std::vector<tlqr_idl_Obstacle> obstacles;
  for (const auto& o : r.obstacles) obstacles.push_back({View(o.center), o.radius});
  s.obstacles._maximum = s.obstacles._length = static_cast<uint32_t>(obstacles.size());
  s.obstacles._buffer = storage.Keep(std::move(obstacles));
  s.obstacle_margin = r.obstacle_margin;
  s.terminal_equality = r.terminal_equality;
  SetOpt(s.has_replan_threshold, s.replan_threshold, r.replan_threshold);
  s.replan_metric = const_cast<char*>("");
  SetOpt(s.has_replan_metric, s.replan_metric, r.replan_metric,
         [](const std::string& m) { return Str(m); });
  SetOpt(s.has_deadline_ms, s.deadline_ms, r.deadline_ms);
  s.solver = Str(r.solver);
  s.initial_guess = Str(r.initial_guess);
  s.starts = r.starts;
  s.has_warm_start = r.warm_start.has_value();
  if (s.has_warm_start) {
    const WarmStart& w = *r.warm_start;
    s.warm_start.states = RowsView(w.states, storage);
    s.warm_start.controls = RowsView(w.controls, storage);
    SetOpt(s.warm_start.has_multipliers, s.warm_start.multipliers, w.multipliers,
           [&storage](const NumberRows& m) { return RowsView(m, storage); });
  }
  SetOpt(s.has_noise_eps, s.noise_eps, r.noise_eps);
  SetOpt(s.has_max_iterations, s.max_iterations, r.max_iterations);
  s.target_server = const_cast<char*>("");
  s.target_epoch = 0;
  SetOpt(s.has_search_ms, s.search_ms, r.search_ms);
  s.integrator = const_cast<char*>("");
  SetOpt(s.has_integrator, s.integrator, r.integrator, [](const std::string& m) { return Str(m); });
  s.model_definition.time = const_cast<char*>("");
  s.has_model_definition = r.model_definition.has_value();
  if (s.has_model_definition) FillDefinition(s.model_definition, *r.model_definition, storage);
  s.angle_error = const_cast<char*>("");
  SetOpt(s.has_angle_error, s.angle_error, r.angle_error, [](const std::string& m) { return Str(m); });
}

Request ToRequest(const tlqr_idl_PlanRequest& s) {
  Request r;
  r.model = Text(s.model);
  for (uint32_t i = 0; i < s.model_params._length; ++i) {
    r.model_params[Text(s.model_params._buffer[i].name)] = s.model_params._buffer[i].value;
  }
  r.start = Copy(s.start);
  r.goal = Copy(s.goal);
  r.horizon = s.horizon;
  auto same = [](double x) { return x; };
  r.dt = GetOpt<double>(s.has_dt, s.dt, same);
  r.bounds.u_min = GetOpt<Numbers>(s.bounds.has_u_min, s.bounds.u_min, Copy);
  r.bounds.u_max = GetOpt<Numbers>(s.bounds.has_u_max, s.bounds.u_max, Copy);
  r.bounds.x_min = GetOpt<Numbers>(s.bounds.has_x_min, s.bounds.x_min, Copy);
  r.bounds.x_max = GetOpt<Numbers>(s.bounds.has_x_max, s.bounds.x_max, Copy);
  r.weights.Q = GetOpt<Numbers>(s.weights.has_Q, s.weights.Q, Copy);
  r.weights.R = GetOpt<Numbers>(s.weights.has_R, s.weights.R, Copy);
  r.weights.Qf = GetOpt<Numbers>(s.weights.has_Qf, s.weights.Qf, Copy);
  r.weights.Wx = GetOpt<Numbers>(s.weights.has_Wx, s.weights.Wx, Copy);
  r.weights.Wu = GetOpt<Numbers>(s.weights.has_Wu, s.weights.Wu, Copy);
  for (uint32_t i = 0; i < s.obstacles._length; ++i) {
    r.obstacles.push_back({Copy(s.obstacles._buffer[i].center), s.obstacles._buffer[i].radius});
  }
  r.obstacle_margin = s.obstacle_margin;
  r.terminal_equality = s.terminal_equality;
  r.replan_threshold = GetOpt<double>(s.has_replan_threshold, s.replan_threshold, same);
  r.replan_metric = GetOpt<std::string>(s.has_replan_metric, s.replan_metric, Text);
  r.deadline_ms = GetOpt<double>(s.has_deadline_ms, s.deadline_ms, same);
  r.solver = Text(s.solver);
  r.initial_guess = Text(s.initial_guess);
  r.starts = s.starts;
  if (s.has_warm_start) {
    WarmStart w;
    w.states = CopyRows(s.warm_start.states);
    w.controls = CopyRows(s.warm_start.controls);
    w.multipliers = GetOpt<NumberRows>(s.warm_start.has_multipliers, s.warm_start.multipliers, CopyRows);
    r.warm_start = std::move(w);
  }
  r.noise_eps = GetOpt<double>(s.has_noise_eps, s.noise_eps, same);
  r.max_iterations = GetOpt<int>(s.has_max_iterations, s.max_iterations, [](int32_t x) { return int{x}; });
  r.search_ms = GetOpt<double>(s.has_search_ms, s.search_ms, same);
  r.integrator = GetOpt<std::string>(s.has_integrator, s.integrator, Text);
  if (s.has_model_definition) r.model_definition = ToDefinition(s.model_definition);
  r.angle_error = GetOpt<std::string>(s.has_angle_error, s.angle_error, Text);
  return r;
}

size_t Length(const char* s) { return s != nullptr ? std::strlen(s) : 0; }

// The rules of the wire that the request's value type cannot hold (limits.hpp): string
// lengths (checked before anything is copied), model parameters given twice (a map keeps
// one), the target epoch's sign. "" when the sample keeps them all; else the message of
// the invalid_request reply, as the JSON reader words it.
std::string WireError(const tlqr_idl_PlanRequest& s) {
  for (auto [field, text] : {std::pair{"client_id", s.client_id}, std::pair{"request_id", s.request_id},
                             std::pair{"target_server", s.target_server}}) {
    if (std::string e = LengthError(field, Length(text), kMaxIdLength); !e.empty()) return e;
  }
  if (s.target_epoch < 0) {
    return "target_epoch: must be >= 0, got " + std::to_string(s.target_epoch) +
           "; give 0 for the first target and add 1 each time the request moves to another server";
  }
  std::vector<std::pair<const char*, const char*>> names{
      {"model", s.model}, {"solver", s.solver}, {"initial_guess", s.initial_guess}};
  if (s.has_replan_metric) names.emplace_back("replan_metric", s.replan_metric);
  if (s.has_integrator) names.emplace_back("integrator", s.integrator);
  if (s.has_angle_error) names.emplace_back("angle_error", s.angle_error);
  for (auto [field, text] : names) {
    if (std::string e = LengthError(field, Length(text), kMaxNameLength); !e.empty()) return e;
  }
  if (s.model_params._length > kMaxModelParams) {
    return "model_params: has " + std::to_string(s.model_params._length) + " entries; give at most " +
           std::to_string(kMaxModelParams) + " (the model's own parameters)";
  }
  std::set<std::string_view> seen;
  for (uint32_t i = 0; i < s.model_params._length; ++i) {
    const char* name = s.model_params._buffer[i].name;
    const std::string_view key(name != nullptr ? name : "");
    if (std::string e = LengthError("model_params." + Shown(key), key.size(), kMaxNameLength); !e.empty()) {
      return e;
    }
    if (!seen.insert(key).second) return "model_params." + Shown(key) + ": is given twice; give each key once";
  }
  return "";
}

void CheckLength(const tlqr_idl_Doubles& seq, size_t expected, const char* field) {
  if (seq._length != expected) {
    throw std::invalid_argument(std::string("plan.") + field + ": has " +
                                std::to_string(seq._length) + " numbers, expected " +
                                std::to_string(expected));
  }
}

Eigen::MatrixXd ToMatrix(const tlqr_idl_Doubles& seq, int rows, int cols, const char* field) {
  CheckLength(seq, static_cast<size_t>(rows) * cols, field);
  if (seq._length == 0) return Eigen::MatrixXd(rows, cols);
  return Eigen::Map<const Eigen::MatrixXd>(seq._buffer, rows, cols);
}

// K matrices rows x cols, each row-major, stacked.
std::vector<Eigen::MatrixXd> ToMatrices(const tlqr_idl_Doubles& seq, int count, int rows,
                                        int cols, const char* field) {
  CheckLength(seq, static_cast<size_t>(count) * rows * cols, field);
  std::vector<Eigen::MatrixXd> out;
  out.reserve(count);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (int k = 0; k < count; ++k) {
    out.emplace_back(Eigen::Map<const RowMajor>(seq._buffer + static_cast<size_t>(k) * rows * cols, rows, cols));
  }
  return out;
}

// The same into one block (one copy).
MatrixSequence ToSequence(const tlqr_idl_Doubles& seq, int count, int rows, int cols, const char* field) {
  CheckLength(seq, static_cast<size_t>(count) * rows * cols, field);
  MatrixSequence out;
  out.AssignRowMajor(static_cast<size_t>(count), rows, cols, seq._buffer);
  return out;
}

tlqr_idl_Doubles Stack(const std::vector<Eigen::MatrixXd>& matrices, SampleStorage& storage) {
  std::vector<double> flat;
  for (const auto& m : matrices) {
    for (int i = 0; i < m.rows(); ++i) {
      for (int j = 0; j < m.cols(); ++j) flat.push_back(m(i, j));
    }
  }
  const size_t n = flat.size();
  return View(storage.Keep(std::move(flat)), n);
}

// --- The replies and reports: generated from their field lists (messages.hpp, plan.hpp). ---

// A has_<name> flag and the member it guards.
template <class H, class M>
struct OptionalMember {
  H& has;
  M& value;
};
template <class H, class M>
OptionalMember<H, M> Optional(H& has, M& value) {
  return {has, value};
}

template <class S, class Idl>
concept SampleOf = std::is_same_v<std::remove_const_t<S>, Idl>;

template <class F>
inline constexpr bool kNoIdlMember = false;

// The member of an IDL sample that carries field F: the one named as the field's last part
// ("details.raw_code" -> raw_code). A field of a list without one here does not compile:
// add the member to idl/tlqr.idl (at the end of its struct) and a line here.
#define TLQR_MEMBER(m) if constexpr (F::leaf == #m) return (s.m); else
#define TLQR_OPTIONAL(m) if constexpr (F::leaf == #m) return Optional(s.has_##m, s.m); else
#define TLQR_NO_MEMBER \
  static_assert(kNoIdlMember<F>, "this field of a field list has no member in its IDL struct (mapping.cpp)");

template <class F, SampleOf<tlqr_idl_Plan> S>
decltype(auto) Member(S& s) {
  TLQR_MEMBER(client_id) TLQR_MEMBER(request_id) TLQR_MEMBER(plan_id) TLQR_MEMBER(revision)
  TLQR_MEMBER(start_step) TLQR_MEMBER(status) TLQR_MEMBER(message) TLQR_MEMBER(model)
  TLQR_MEMBER(nx) TLQR_MEMBER(nu) TLQR_MEMBER(horizon) TLQR_MEMBER(dt) TLQR_MEMBER(cost)
  TLQR_MEMBER(states) TLQR_MEMBER(controls) TLQR_MEMBER(gains) TLQR_MEMBER(solver)
  TLQR_MEMBER(iterations) TLQR_MEMBER(solve_time_ms) TLQR_MEMBER(raw_code) TLQR_MEMBER(raw_message)
  TLQR_MEMBER(starts_tried) TLQR_MEMBER(start_index) TLQR_OPTIONAL(covariance)
  TLQR_OPTIONAL(noise_sigma) TLQR_OPTIONAL(predicted_cost) TLQR_MEMBER(replan_reason)
  TLQR_MEMBER(trigger_error) TLQR_MEMBER(replan_threshold) TLQR_MEMBER(server_id)
  TLQR_MEMBER(solves_total) TLQR_MEMBER(request) TLQR_MEMBER(requester) TLQR_MEMBER(target_epoch)
  TLQR_MEMBER(publisher) TLQR_MEMBER(search_ms) TLQR_MEMBER(stop_reason) { TLQR_NO_MEMBER }
}

template <class F, SampleOf<tlqr_idl_TrackingReport> S>
decltype(auto) Member(S& s) {
  TLQR_MEMBER(client_id) TLQR_MEMBER(plan_id) TLQR_MEMBER(revision) TLQR_MEMBER(step)
  TLQR_MEMBER(state) TLQR_MEMBER(error) { TLQR_NO_MEMBER }
}

template <class F, SampleOf<tlqr_idl_ReplanEvent> S>
decltype(auto) Member(S& s) {
  TLQR_MEMBER(client_id) TLQR_MEMBER(plan_id) TLQR_MEMBER(kind) TLQR_MEMBER(from_revision)
  TLQR_MEMBER(to_revision) TLQR_MEMBER(step) TLQR_MEMBER(trigger_error) TLQR_MEMBER(threshold)
  TLQR_MEMBER(reason) TLQR_MEMBER(status) TLQR_MEMBER(message) { TLQR_NO_MEMBER }
}

template <class F, SampleOf<tlqr_idl_ServerStatus> S>
decltype(auto) Member(S& s) {
  TLQR_MEMBER(server_id) TLQR_MEMBER(version) TLQR_MEMBER(workers) TLQR_MEMBER(queue_depth)
  TLQR_MEMBER(queue_capacity) TLQR_MEMBER(in_flight) TLQR_MEMBER(requests_total)
  TLQR_MEMBER(replies_total) TLQR_MEMBER(solves_total) TLQR_MEMBER(busy_total)
  TLQR_MEMBER(replans_total) TLQR_MEMBER(draining) TLQR_MEMBER(accepts_requests)
  TLQR_MEMBER(lease_ms) TLQR_MEMBER(solves_per_s) TLQR_MEMBER(load) TLQR_MEMBER(clients)
  TLQR_MEMBER(ignored_total) TLQR_MEMBER(host) TLQR_MEMBER(fenced_total) { TLQR_NO_MEMBER }
}

#undef TLQR_MEMBER
#undef TLQR_OPTIONAL
#undef TLQR_NO_MEMBER

tlqr_idl_ReplanEventKind ToIdl(ReplanEventKind kind) {
  switch (kind) {
    case ReplanEventKind::kTriggered: return tlqr_idl_REPLAN_TRIGGERED;
    case ReplanEventKind::kPublished: return tlqr_idl_REPLAN_PUBLISHED;
    case ReplanEventKind::kFailed: return tlqr_idl_REPLAN_FAILED;
    case ReplanEventKind::kSkipped: return tlqr_idl_REPLAN_SKIPPED;
  }
  return tlqr_idl_REPLAN_FAILED;
}

ReplanEventKind FromIdl(tlqr_idl_ReplanEventKind kind) {
  switch (kind) {
    case tlqr_idl_REPLAN_TRIGGERED: return ReplanEventKind::kTriggered;
    case tlqr_idl_REPLAN_PUBLISHED: return ReplanEventKind::kPublished;
    case tlqr_idl_REPLAN_SKIPPED: return ReplanEventKind::kSkipped;
    default: return ReplanEventKind::kFailed;
  }
}

// Value -> sample: the sample points into the value (strings, number blocks); what needs
// another layout (the covariance, the embedded request) goes to the storage.
template <class S>
class ToSample {
 public:
  ToSample(S& s, SampleStorage* storage) : s_(s), storage_(storage) {}

  template <class F, class T, class... A>
  void operator()(F, const T& field, const A&...) {
    if constexpr (std::is_same_v<T, Plan>) {
      Plan::VisitFields(field, *this);  // the plan's fields are members of the same sample
    } else {
      Put(Member<F>(s_), field);
    }
  }

 private:
  template <class T>
    requires std::is_arithmetic_v<T>
  void Put(T& m, const T& v) { m = v; }
  void Put(char*& m, const std::string& v) { m = Str(v); }
  void Put(tlqr_idl_PlanStatus& m, Status v) { m = dds::ToIdl(v); }
  void Put(tlqr_idl_ReplanEventKind& m, ReplanEventKind v) { m = ToIdl(v); }
  // Column-major nx x (K+1): row t of the IDL is x_t.
  void Put(tlqr_idl_Doubles& m, const Eigen::MatrixXd& v) { m = View(v); }
  void Put(tlqr_idl_Doubles& m, const Eigen::VectorXd& v) { m = View(v); }
  // The schedule's block is the IDL layout: the sample points into it (no copy).
  void Put(tlqr_idl_Doubles& m, const MatrixSequence& v) { m = View(v.data(), v.values()); }
  void Put(tlqr_idl_Doubles& m, const std::vector<Eigen::MatrixXd>& v) { m = Stack(v, *storage_); }
  void Put(tlqr_idl_PlanRequest& m, const Request& v) {
    static const std::string kNone;  // the ids are the enclosing sample's (PlanSample)
    FillRequest(m, kNone, kNone, v, *storage_);
  }
  template <class H, class M, class T>
  void Put(OptionalMember<H, M> m, const std::optional<T>& v) {
    m.has = v.has_value();
    if (v) Put(m.value, *v);
  }

  S& s_;
  SampleStorage* storage_;
};

void CheckDims(std::initializer_list<int> dims) {
  for (int d : dims)
    if (d < 0) throw std::invalid_argument("plan: negative dimension");
}

// Sample -> value. The shapes come from the plan's nx, nu and horizon, read before them.
template <class S>
class FromSample {
 public:
  explicit FromSample(const S& s) : s_(s) {}

  template <class F, class T, class... A>
  void operator()(F field_name, T& field, const A&... attrs) {
    if constexpr (std::is_same_v<T, Plan>) {
      plan_ = &field;
      Plan::VisitFields(field, *this);
    } else {
      Get(Member<F>(s_), field, field_name, attrs...);
    }
  }

 private:
  template <class T, class... A>
    requires std::is_arithmetic_v<T>
  void Get(const T& m, T& v, const char*, const A&...) { v = m; }
  template <class... A>
  void Get(char* const& m, std::string& v, const char*, const A&...) { v = Text(m); }
  template <class... A>
  void Get(const tlqr_idl_PlanStatus& m, Status& v, const char*, const A&...) { v = dds::FromIdl(m); }
  void Get(const tlqr_idl_ReplanEventKind& m, ReplanEventKind& v, const char*) { v = FromIdl(m); }
  void Get(const tlqr_idl_Doubles& m, Eigen::VectorXd& v, const char*) {
    v = Eigen::Map<const Eigen::VectorXd>(m._buffer, static_cast<Eigen::Index>(m._length));
  }
  void Get(const tlqr_idl_PlanRequest& m, Request& v, const char*) { v = ToRequest(m); }
  // An empty sequence of a failure is "none" (a failed solve carries its last iterate but
  // no gain schedule; a refusal nothing); any other must have the shape.
  bool None(const tlqr_idl_Doubles& m) const { return m._length == 0 && !plan_->ok(); }
  void Get(const tlqr_idl_Doubles& m, Eigen::MatrixXd& v, const char* name, const StepColumns& shape) {
    if (None(m)) return;
    CheckDims({shape.rows, shape.count});
    v = ToMatrix(m, shape.rows, shape.count, name);
  }
  void Get(const tlqr_idl_Doubles& m, MatrixSequence& v, const char* name, const StepMatrices& shape) {
    if (None(m)) return;
    CheckDims({shape.count, shape.rows, shape.cols});
    v = ToSequence(m, shape.count, shape.rows, shape.cols, name);
  }
  void Get(const tlqr_idl_Doubles& m, std::vector<Eigen::MatrixXd>& v, const char* name,
           const StepMatrices& shape) {
    CheckDims({shape.count, shape.rows, shape.cols});
    v = ToMatrices(m, shape.count, shape.rows, shape.cols, name);
  }
  template <class H, class M, class T, class... A>
  void Get(OptionalMember<H, M> m, std::optional<T>& v, const char* name, const A&... attrs) {
    if (!m.has) return v.reset();
    Get(m.value, v.emplace(), name, attrs...);
  }

  const S& s_;
  const Plan* plan_ = nullptr;
};

}  // namespace

template <class T>
T* SampleStorage::Keep(std::vector<T> items) {
  if constexpr (std::is_same_v<T, tlqr_idl_Doubles>) {
    return rows_.emplace_back(std::move(items)).data();
  } else if constexpr (std::is_same_v<T, tlqr_idl_ModelParam>) {
    return params_.emplace_back(std::move(items)).data();
  } else if constexpr (std::is_same_v<T, tlqr_idl_Obstacle>) {
    return obstacles_.emplace_back(std::move(items)).data();
  } else if constexpr (std::is_same_v<T, char*>) {
    return strings_.emplace_back(std::move(items)).data();
  } else {
    return numbers_.emplace_back(std::move(items)).data();
  }
}

tlqr_idl_PlanStatus ToIdl(Status status) {
  switch (status) {
    case Status::kOk: return tlqr_idl_STATUS_OK;
    case Status::kInfeasible: return tlqr_idl_STATUS_INFEASIBLE;
    case Status::kMaxIterations: return tlqr_idl_STATUS_MAX_ITERATIONS;
    case Status::kTimeout: return tlqr_idl_STATUS_TIMEOUT;
    case Status::kInvalidRequest: return tlqr_idl_STATUS_INVALID_REQUEST;
    case Status::kBusy: return tlqr_idl_STATUS_BUSY;
    case Status::kInternalError: return tlqr_idl_STATUS_INTERNAL_ERROR;
  }
  return tlqr_idl_STATUS_INTERNAL_ERROR;
}

Status FromIdl(tlqr_idl_PlanStatus status) {
  switch (status) {
    case tlqr_idl_STATUS_OK: return Status::kOk;
    case tlqr_idl_STATUS_INFEASIBLE: return Status::kInfeasible;
    case tlqr_idl_STATUS_MAX_ITERATIONS: return Status::kMaxIterations;
    case tlqr_idl_STATUS_TIMEOUT: return Status::kTimeout;
    case tlqr_idl_STATUS_INVALID_REQUEST: return Status::kInvalidRequest;
    case tlqr_idl_STATUS_BUSY: return Status::kBusy;
    case tlqr_idl_STATUS_INTERNAL_ERROR: return Status::kInternalError;
  }
  return Status::kInternalError;
}

RequestSample::RequestSample(const RequestMessage& m) {
  FillRequest(sample_, m.client_id, m.request_id, m.request, storage_);
  sample_.target_server = Str(m.target_server);
  sample_.target_epoch = m.target_epoch;
}

RequestMessage ToRequestMessage(const tlqr_idl_PlanRequest& s) {
  RequestMessage m;
  m.client_id = Text(s.client_id);  // the ids in full, whatever their length: the reply needs them
  m.request_id = Text(s.request_id);
  m.target_server = Text(s.target_server);
  m.target_epoch = s.target_epoch;
  m.refused = WireError(s);
  if (m.refused.empty()) m.request = ToRequest(s);
  return m;
}

PlanSample::PlanSample(const PlanMessage& m) {
  PlanMessage::VisitFields(m, ToSample(sample_, &storage_));
  // The embedded request carries the reply's ids and no warm start (it echoes what was
  // planned). A refusal echoes nothing (an empty request): its ids stay empty there too, so
  // that a reply carries an over-long id once, not twice (docs/protocol.md, Limits).
  if (!m.request.model.empty()) {
    sample_.request.client_id = sample_.client_id;
    sample_.request.request_id = sample_.request_id;
  }
  sample_.request.has_warm_start = false;
}

PlanMessage ToPlanMessage(const tlqr_idl_Plan& s) {
  PlanMessage m;
  PlanMessage::VisitFields(m, FromSample(s));
  CheckDims({m.plan.nx, m.plan.nu, m.plan.horizon});
  return m;
}

TrackingSample::TrackingSample(const TrackingReport& r) {
  TrackingReport::VisitFields(r, ToSample(sample_, nullptr));
}

TrackingReport ToTrackingReport(const tlqr_idl_TrackingReport& s) {
  TrackingReport r;
  TrackingReport::VisitFields(r, FromSample(s));
  return r;
}

ReplanEventSample::ReplanEventSample(const ReplanEvent& e) {
  ReplanEvent::VisitFields(e, ToSample(sample_, nullptr));
}

ReplanEvent ToReplanEvent(const tlqr_idl_ReplanEvent& s) {
  ReplanEvent e;
  ReplanEvent::VisitFields(e, FromSample(s));
  return e;
}

ServerStatusSample::ServerStatusSample(const ServerStatus& st) {
  ServerStatus::VisitFields(st, ToSample(sample_, nullptr));
}

ServerStatus ToServerStatus(const tlqr_idl_ServerStatus& s) {
  ServerStatus st;
  ServerStatus::VisitFields(st, FromSample(s));
  return st;
}

}  // namespace tlqr::dds
