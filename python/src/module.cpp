// The compiled half of the Python package `tlqr` (docs/python.md): thin bindings over the
// C++ libraries. Requests and plans cross the border as the JSON of docs/request.md and
// docs/plan.md, read and written by the io layer, so a plan's to_json() is byte for byte
// what `tlqr_client solve` writes. Arrays are numpy views of the plan's own memory
// (read-only). Every wait and every solve runs without the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "tlqr/client/client.hpp"
#include "tlqr/dds/participant.hpp"
#include "tlqr/eval/sweep.hpp"
#include "tlqr/io/json_io.hpp"
#include "tlqr/models/model.hpp"
#include "tlqr/planner/planner.hpp"
#include "tlqr/problem/problem.hpp"
#include "tlqr/replan/replan_rule.hpp"
#include "tlqr/sim/simulator.hpp"
#include "tlqr/types/validate.hpp"

namespace py = pybind11;
using namespace tlqr;

namespace {

/// A plan with what the Python side needs beside it: the request it answers (for simulate
/// and evaluate) and, for a plan from a server, the reply's envelope.
struct PyPlan {
  Plan plan;
  std::optional<Request> request;
  double replan_threshold = 0;
  std::string server_id, request_id;
};

/// The planner of the calling thread: a Planner is not thread-safe (planner.hpp) and is
/// reused from one solve to the next (its optimizers keep their storage).
Planner& ThreadPlanner() {
  thread_local Planner planner;
  return planner;
}

/// How long the calling thread's last C++ solve or request took, in seconds (the pure C++
/// part of the last tlqr.solve or Client.plan): bench/python_bench.py subtracts it from the
/// Python call's time.
thread_local double last_cpp_seconds = 0;

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Request ParseOrThrow(const std::string& json) {
  try {
    return ParseRequest(json);
  } catch (const JsonError& e) {
    // Python side: tlqr.InvalidRequest with this message (the CLI's).
    throw std::domain_error(e.what());
  }
}

/// `h` as JSON when it holds only plain Python values: dicts with string keys, lists,
/// tuples, strings, bools, ints within 64 bits, finite floats and None; false on anything
/// else (numpy arrays and scalars, NaN, other keys), which the Python side converts itself
/// with messages naming the field. The same JSON as json.dumps and the io layer's reader
/// give, without the text in between (docs/python.md "Speed").
bool PlainJson(py::handle h, nlohmann::json& out, int depth = 0) {
  PyObject* o = h.ptr();
  if (depth > 64) return false;
  if (o == Py_None) {
    out = nullptr;
  } else if (PyBool_Check(o)) {
    out = o == Py_True;
  } else if (PyLong_CheckExact(o)) {
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(o, &overflow);
    if (overflow) return false;
    if (v >= 0)
      out = static_cast<std::uint64_t>(v);  // as the reader of the text: unsigned
    else
      out = static_cast<std::int64_t>(v);
  } else if (PyFloat_CheckExact(o)) {
    const double v = PyFloat_AS_DOUBLE(o);
    if (!std::isfinite(v)) return false;
    out = v;
  } else if (PyUnicode_Check(o)) {
    Py_ssize_t n = 0;
    const char* text = PyUnicode_AsUTF8AndSize(o, &n);
    if (!text) {
      PyErr_Clear();
      return false;
    }
    out = std::string(text, static_cast<std::size_t>(n));
  } else if (PyList_Check(o) || PyTuple_Check(o)) {
    const bool list = PyList_Check(o);
    const Py_ssize_t n = list ? PyList_GET_SIZE(o) : PyTuple_GET_SIZE(o);
    out = nlohmann::json::array();
    auto& a = out.get_ref<nlohmann::json::array_t&>();
    a.resize(static_cast<std::size_t>(n));
    for (Py_ssize_t i = 0; i < n; ++i)
      if (!PlainJson(list ? PyList_GET_ITEM(o, i) : PyTuple_GET_ITEM(o, i), a[static_cast<std::size_t>(i)], depth + 1))
        return false;
  } else if (PyDict_Check(o)) {
    out = nlohmann::json::object();
    PyObject *key = nullptr, *value = nullptr;
    Py_ssize_t pos = 0;
    while (PyDict_Next(o, &pos, &key, &value)) {
      if (!PyUnicode_Check(key)) return false;
      Py_ssize_t n = 0;
      const char* name = PyUnicode_AsUTF8AndSize(key, &n);
      if (!name) {
        PyErr_Clear();
        return false;
      }
      if (!PlainJson(value, out[std::string(name, static_cast<std::size_t>(n))], depth + 1)) return false;
    }
  } else {
    return false;
  }
  return true;
}

PyPlan SolveRequest(Request request) {
  PyPlan out;
  out.request = std::move(request);
  {
    py::gil_scoped_release release;
    const auto t0 = std::chrono::steady_clock::now();
    out.plan = ThreadPlanner().Solve(*out.request);
    last_cpp_seconds = Since(t0);
  }
  return out;
}

/// tlqr.solve of a dict of plain values; None when the dict holds anything else.
std::optional<PyPlan> SolvePlain(const py::dict& request) {
  nlohmann::json j;
  if (!PlainJson(request, j)) return std::nullopt;
  Request r;
  try {
    r = RequestFromJson(j);
  } catch (const JsonError& e) {
    throw std::domain_error(e.what());  // as ParseOrThrow
  }
  return SolveRequest(std::move(r));
}

PyPlan Solve(const std::string& json) { return SolveRequest(ParseOrThrow(json)); }

/// A read-only numpy view of `count` numbers of `self`'s memory.
py::array View(const py::object& self, const double* data, std::vector<py::ssize_t> shape,
               std::vector<py::ssize_t> strides) {
  py::array a(py::dtype::of<double>(), std::move(shape), std::move(strides), data, self);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

constexpr py::ssize_t kD = sizeof(double);

py::array States(const py::object& self) {
  const Plan& p = self.cast<const PyPlan&>().plan;
  const auto& m = p.nominal.states;  // nx x (K+1) column-major = (K+1, nx) row-major
  return View(self, m.data(), {m.cols(), m.rows()}, {m.rows() * kD, kD});
}

py::array Controls(const py::object& self) {
  const Plan& p = self.cast<const PyPlan&>().plan;
  const auto& m = p.nominal.controls;
  return View(self, m.data(), {m.cols(), m.rows()}, {m.rows() * kD, kD});
}

py::array Gains(const py::object& self) {
  const Plan& p = self.cast<const PyPlan&>().plan;
  const MatrixSequence& g = p.gains;  // each L_t row-major, one block
  const py::ssize_t r = g.rows(), c = g.cols();
  return View(self, g.data(), {static_cast<py::ssize_t>(g.size()), r, c}, {r * c * kD, c * kD, kD});
}

py::object Covariance(const PyPlan& self) {
  if (!self.plan.covariance) return py::none();
  const auto& cov = *self.plan.covariance;
  const py::ssize_t n = cov.empty() ? self.plan.nx : cov.front().rows();
  py::array_t<double> a({static_cast<py::ssize_t>(cov.size()), n, n});
  auto w = a.mutable_unchecked<3>();
  for (std::size_t t = 0; t < cov.size(); ++t) {
    for (py::ssize_t i = 0; i < n; ++i) {
      for (py::ssize_t j = 0; j < n; ++j) w(t, i, j) = cov[t](i, j);
    }
  }
  return a;
}

/// An (n,) float64 vector from a Python sequence or array, or a ValueError naming `what`.
Eigen::VectorXd Vector(const py::handle& value, py::ssize_t n, const std::string& what) {
  py::array a;
  try {
    a = py::array::ensure(value);
  } catch (const py::error_already_set&) {
  }
  if (!a) throw py::value_error(what + ": is not an array of numbers; give " + std::to_string(n) + " numbers");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    throw py::value_error(what + ": has dtype " + std::string(py::str(a.dtype())) +
                          "; give " + std::to_string(n) + " real numbers (float64)");
  }
  if (a.ndim() != 1 || a.shape(0) != n) {
    std::ostringstream shape;
    shape << "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape << (i ? ", " : "") << a.shape(i);
    shape << (a.ndim() == 1 ? ",)" : ")");
    throw py::value_error(what + ": has shape " + shape.str() + ", expected (" + std::to_string(n) +
                          ",); give one number per state");
  }
  auto d = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  Eigen::VectorXd v(n);
  for (py::ssize_t i = 0; i < n; ++i) v(i) = d.at(i);
  return v;
}

/// Executes the plan's gain schedule on its noisy model (docs/problem.md, noise model):
/// the same draws as `tlqr_client run --seed`.
py::dict Simulate(const PyPlan& self, double eps, std::uint64_t seed, bool closed_loop) {
  if (!self.plan.ok()) {
    throw py::value_error("plan: has status " + std::string(ToString(self.plan.status)) +
                          "; simulate an ok plan");
  }
  if (!self.request) {
    throw py::value_error("plan: carries no request (a plan read from JSON); pass request=");
  }
  if (!(eps >= 0) || !std::isfinite(eps)) {
    throw py::value_error("eps: is " + std::to_string(eps) + "; give a finite number >= 0");
  }
  ExecutedRun run;
  double sigma = 0;
  {
    py::gil_scoped_release release;
    const PlanningProblem problem = BuildProblem(*self.request);
    if (problem.nx() != self.plan.nx || problem.K != self.plan.horizon) {
      throw std::invalid_argument("request: does not match the plan (model or horizon)");
    }
    const TrackingPolicy policy(self.plan.nominal, self.plan.gains, problem.u_min, problem.u_max);
    sigma = NoiseSigma(self.plan.nominal, eps);
    const Eigen::MatrixXd draws = StandardNormalDraws(problem.nx(), problem.K, seed);
    run = Execute(problem, policy, sigma, draws, closed_loop);
  }
  auto rows = [](const Eigen::MatrixXd& m) {
    py::array_t<double> a({m.cols(), m.rows()});
    auto w = a.mutable_unchecked<2>();
    for (Eigen::Index t = 0; t < m.cols(); ++t) {
      for (Eigen::Index i = 0; i < m.rows(); ++i) w(t, i) = m(i, t);
    }
    return a;
  };
  py::dict d;
  d["states"] = rows(run.states);
  d["controls"] = rows(run.controls);
  d["cost"] = run.cost;
  d["nmse"] = run.nmse;
  d["first_order_cost_error"] = run.first_order_cost_error;
  d["sigma"] = sigma;
  d["eps"] = eps;
  d["seed"] = seed;
  d["closed_loop"] = closed_loop;
  return d;
}

struct EvaluateArgs {
  double eps_min, eps_max, eps_step;
  int runs, threads;
  std::uint64_t seed;
  bool replanning;
  std::string replan_solver;
  int replan_cooldown;
  int starts;
  double tube_eps;
};

/// The sweep of `tlqr_client evaluate` (fig3.csv's columns), as numpy columns.
py::tuple Evaluate(const std::string& json, const EvaluateArgs& o) {
  Request request = ParseOrThrow(json);
  if (!request.noise_eps) request.noise_eps = o.tube_eps;
  if (o.starts > 0) request.starts = o.starts;
  std::optional<Plan> failed;
  std::unique_ptr<PyPlan> plan = std::make_unique<PyPlan>();
  SweepResult sweep;
  {
    py::gil_scoped_release release;
    plan->plan = ThreadPlanner().Solve(request);
    plan->request = request;
    if (plan->plan.ok()) {
      ReplanOptions replan;
      replan.rule = ReplanRuleFor(request);
      replan.solver = o.replan_solver;
      replan.cooldown_steps = o.replan_cooldown;
      const Evaluator ev(request, plan->plan, replan);
      SweepConfig config;
      config.eps_min = o.eps_min, config.eps_max = o.eps_max, config.eps_step = o.eps_step;
      config.runs = o.runs, config.threads = o.threads, config.seed = o.seed;
      config.replanning = o.replanning;
      config.replan = replan;
      sweep = RunSweep(ev, config);
    }
  }
  py::dict cols;
  const py::ssize_t n = static_cast<py::ssize_t>(sweep.points.size());
  auto column = [&](const char* name, auto get) {
    py::array_t<double> a(n);
    auto w = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) w(i) = get(sweep.points[i]);
    cols[name] = a;
  };
  column("eps", [](const SweepPoint& p) { return p.eps; });
  column("sigma", [](const SweepPoint& p) { return p.sigma; });
  {
    py::array_t<std::int64_t> a(n);
    auto w = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) w(i) = sweep.points[i].runs;
    cols["runs"] = a;
  }
#define TLQR_EST(name)                                                               \
  column(#name, [](const SweepPoint& p) { return p.name.mean; });                    \
  column(#name "_se", [](const SweepPoint& p) { return p.name.std_error; });
  TLQR_EST(nmse_closed)
  TLQR_EST(nmse_open)
  TLQR_EST(nmse_replan)
  column("replans_per_run", [](const SweepPoint& p) { return p.replans_per_run; });
  {
    py::array_t<std::int64_t> a(n);
    auto w = a.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) w(i) = sweep.points[i].replan_failures;
    cols["replan_failures"] = a;
  }
  TLQR_EST(terminal_closed)
  TLQR_EST(terminal_open)
  TLQR_EST(terminal_replan)
  TLQR_EST(cost_closed)
  TLQR_EST(cost_open)
  TLQR_EST(cost_replan)
  TLQR_EST(nmse_replan_original)
  TLQR_EST(first_order_error)
  TLQR_EST(cost_gap)
  TLQR_EST(cost_gap_cv)
#undef TLQR_EST
  column("predicted_gap", [](const SweepPoint& p) { return p.predicted_gap; });
  py::dict info;
  info["threads"] = sweep.threads;
  info["rollouts"] = sweep.rollouts;
  info["replans"] = sweep.replans;
  info["wall_seconds"] = sweep.wall_seconds;
  return py::make_tuple(std::move(plan), cols, info);
}

py::list Models() {
  py::list out;
  std::string names = ModelNames();
  std::stringstream ss(names);
  std::string name;
  while (std::getline(ss, name, ',')) {
    const auto b = name.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    name = name.substr(b, name.find_last_not_of(' ') - b + 1);
    const ModelInfo* m = FindModelInfo(name);
    if (!m) continue;
    py::dict d;
    d["name"] = m->name;
    d["nx"] = m->nx;
    d["nu"] = m->nu;
    d["dt"] = m->default_dt;
    d["state_names"] = m->state_names;
    d["control_names"] = m->control_names;
    d["u_min"] = std::vector<double>(m->u_min.data(), m->u_min.data() + m->u_min.size());
    d["u_max"] = std::vector<double>(m->u_max.data(), m->u_max.data() + m->u_max.size());
    py::dict params;
    for (const auto& [k, v] : m->param_defaults) {
      py::dict p;
      p["default"] = v;
      if (auto r = m->param_ranges.find(k); r != m->param_ranges.end()) {
        p["min"] = r->second.first;
        p["max"] = r->second.second;
      }
      params[py::str(k)] = p;
    }
    d["params"] = params;
    d["angle_states"] = m->angle_states;
    d["planar_position"] = m->planar_position;
    out.append(d);
  }
  return out;
}

// ---- the service ----------------------------------------------------------------------

/// One DDS participant per (domain, config) and process (participant.hpp), shared by the
/// Python Clients of that domain; it lives until the interpreter exits.
std::shared_ptr<dds::Participant> SharedParticipant(int domain, const std::string& config) {
  static std::mutex mutex;
  static std::map<std::pair<int, std::string>, std::weak_ptr<dds::Participant>> participants;
  std::lock_guard lock(mutex);
  auto& slot = participants[{domain, config}];
  if (auto p = slot.lock()) return p;
  dds::DomainOptions options;
  options.domain = domain;
  options.config_file = config;
  auto p = std::make_shared<dds::Participant>(options);
  slot = p;
  return p;
}

std::unique_ptr<PyPlan> FromMessage(dds::PlanMessage&& m) {
  auto out = std::make_unique<PyPlan>();
  out->plan = std::move(m.plan);
  out->request = std::move(m.request);
  out->replan_threshold = m.replan_threshold;
  out->server_id = std::move(m.server_id);
  out->request_id = std::move(m.request_id);
  return out;
}

class PyClient {
 public:
  PyClient(int domain, const std::string& dds_config, const std::string& client_id,
           int discovery_timeout_ms) {
    if (domain < 0 || domain > 230) {
      throw py::value_error("domain: is " + std::to_string(domain) + "; give a DDS domain id from 0 to 230");
    }
    if (discovery_timeout_ms < 0) throw py::value_error("discovery_timeout_ms: give a number >= 0");
    py::gil_scoped_release release;
    participant_ = SharedParticipant(domain, dds_config);
    client::ClientOptions options;
    options.client_id = client_id;
    options.discovery_timeout = std::chrono::milliseconds(discovery_timeout_ms);
    client_ = std::make_unique<client::Client>(*participant_, options);
  }
  ~PyClient() {
    py::gil_scoped_release release;  // the receive thread may be waiting for the GIL-free lock
    client_.reset();
    participant_.reset();
  }

  const std::string& id() const { return client_->id(); }
  int domain() const { return participant_->domain(); }
  const std::string& config_source() const { return participant_->config_source(); }

  std::unique_ptr<PyPlan> Plan(const std::string& json, int timeout_ms, int retries,
                               const std::string& request_id) {
    if (timeout_ms <= 0) throw py::value_error("timeout_ms: is " + std::to_string(timeout_ms) + "; give a number > 0");
    if (retries < 0) throw py::value_error("retries: is " + std::to_string(retries) + "; give a number >= 0");
    Request request = ParseOrThrow(json);
    client::RequestOptions ro;
    ro.timeout = std::chrono::milliseconds(timeout_ms);
    ro.retries = retries;
    ro.request_id = request_id;
    dds::PlanMessage reply;
    {
      py::gil_scoped_release release;
      const auto t0 = std::chrono::steady_clock::now();
      reply = client_->RequestPlan(request, ro);
      last_cpp_seconds = Since(t0);
    }
    if (reply.request.model.empty()) reply.request = std::move(request);
    return FromMessage(std::move(reply));
  }

  bool WaitForServer(int timeout_ms) {
    py::gil_scoped_release release;
    return client_->WaitForServer(std::chrono::milliseconds(timeout_ms));
  }

  void Report(const std::string& plan_id, int revision, int step, const py::handle& state, int nx,
              double error) {
    dds::TrackingReport r;
    r.plan_id = plan_id;
    r.revision = revision;
    r.step = step;
    r.state = Vector(state, nx, "state");
    r.error = error;
    py::gil_scoped_release release;
    client_->Report(std::move(r));
  }

  std::unique_ptr<PyPlan> WaitRevision(const std::string& plan_id, int revision, int timeout_ms) {
    std::optional<dds::PlanMessage> m;
    {
      py::gil_scoped_release release;
      m = client_->WaitRevision(plan_id, revision, Deadline(timeout_ms));
    }
    return m ? FromMessage(std::move(*m)) : nullptr;
  }

  std::unique_ptr<PyPlan> WaitReplan(const std::string& plan_id, int revision, int step, int timeout_ms) {
    std::optional<dds::PlanMessage> m;
    {
      py::gil_scoped_release release;
      m = client_->WaitReplan(plan_id, revision, step, Deadline(timeout_ms));
    }
    return m ? FromMessage(std::move(*m)) : nullptr;
  }

  /// bench/python_bench.py: `n` requests through the C++ client alone; seconds per request.
  std::vector<double> BenchPlan(const std::string& json, int n) {
    const Request request = ParseOrThrow(json);
    std::vector<double> seconds;
    py::gil_scoped_release release;
    for (int i = 0; i < n; ++i) {
      const auto t0 = client::Clock::now();
      const auto reply = client_->RequestPlan(request);
      seconds.push_back(std::chrono::duration<double>(client::Clock::now() - t0).count());
      if (!reply.plan.ok()) throw std::runtime_error("bench: plan " + reply.plan.message);
    }
    return seconds;
  }

  py::list TakeEvents() {
    py::list out;
    for (const dds::ReplanEvent& e : client_->TakeEvents()) {
      static const char* kinds[] = {"triggered", "published", "failed", "skipped"};
      py::dict d;
      d["client_id"] = e.client_id;
      d["plan_id"] = e.plan_id;
      d["kind"] = kinds[static_cast<int>(e.kind)];
      d["from_revision"] = e.from_revision;
      d["to_revision"] = e.to_revision;
      d["step"] = e.step;
      d["trigger_error"] = e.trigger_error;
      d["threshold"] = e.threshold;
      d["reason"] = e.reason;
      d["status"] = std::string(ToString(e.status));
      d["message"] = e.message;
      out.append(d);
    }
    return out;
  }

 private:
  static client::Clock::time_point Deadline(int timeout_ms) {
    return client::Clock::now() + std::chrono::milliseconds(std::max(timeout_ms, 0));
  }

  std::shared_ptr<dds::Participant> participant_;
  std::unique_ptr<client::Client> client_;
};

}  // namespace

PYBIND11_MODULE(_tlqr, m) {
  m.doc() = "The compiled core of the tlqr package (docs/python.md); use `import tlqr`.";

  py::class_<PyPlan>(m, "Plan")
      .def_property_readonly("status", [](const PyPlan& p) { return std::string(ToString(p.plan.status)); })
      .def_property_readonly("message", [](const PyPlan& p) { return p.plan.message; })
      .def_property_readonly("ok", [](const PyPlan& p) { return p.plan.ok(); })
      .def_property_readonly("model", [](const PyPlan& p) { return p.plan.model; })
      .def_property_readonly("nx", [](const PyPlan& p) { return p.plan.nx; })
      .def_property_readonly("nu", [](const PyPlan& p) { return p.plan.nu; })
      .def_property_readonly("horizon", [](const PyPlan& p) { return p.plan.horizon; })
      .def_property_readonly("dt", [](const PyPlan& p) { return p.plan.dt; })
      .def_property_readonly("cost", [](const PyPlan& p) { return p.plan.cost; })
      .def_property_readonly("states", &States)
      .def_property_readonly("controls", &Controls)
      .def_property_readonly("gains", &Gains)
      .def_property_readonly("covariance", &Covariance)
      .def_property_readonly("noise_sigma", [](const PyPlan& p) { return p.plan.noise_sigma; })
      .def_property_readonly("predicted_cost", [](const PyPlan& p) { return p.plan.predicted_cost; })
      .def_property_readonly("solver", [](const PyPlan& p) { return p.plan.details.solver; })
      .def_property_readonly("iterations", [](const PyPlan& p) { return p.plan.details.iterations; })
      .def_property_readonly("solve_time_ms", [](const PyPlan& p) { return p.plan.details.solve_time_ms; })
      .def_property_readonly("plan_id", [](const PyPlan& p) { return p.plan.plan_id; })
      .def_property_readonly("revision", [](const PyPlan& p) { return p.plan.revision; })
      .def_property_readonly("start_step", [](const PyPlan& p) { return p.plan.start_step; })
      .def_property_readonly("replan_reason", [](const PyPlan& p) { return p.plan.replan_reason; })
      .def_property_readonly("trigger_error", [](const PyPlan& p) { return p.plan.trigger_error; })
      .def_property_readonly("replan_threshold", [](const PyPlan& p) { return p.replan_threshold; })
      .def_property_readonly("server_id", [](const PyPlan& p) { return p.server_id; })
      .def_property_readonly("request_id", [](const PyPlan& p) { return p.request_id; })
      .def("request_json", [](const PyPlan& p) -> py::object {
        if (!p.request) return py::none();
        return py::str(RequestToJson(*p.request));
      })
      .def("to_json", [](const PyPlan& p, int indent) { return PlanToJson(p.plan, indent); },
           py::arg("indent") = 2)
      .def("_simulate", &Simulate, py::arg("eps"), py::arg("seed"), py::arg("closed_loop"))
      .def("_with_request", [](const PyPlan& p, const std::string& json) {
        auto out = std::make_unique<PyPlan>(p);
        out->request = ParseOrThrow(json);
        return out;
      });

  m.def("solve_json", &Solve, py::arg("request_json"),
        "Plans a request given as JSON text (docs/request.md) in-process.");
  m.def("solve_plain", &SolvePlain, py::arg("request"),
        "Plans a request given as a dict of plain values in-process; None for any other dict.");
  m.def("plan_from_json", [](const std::string& json, const std::optional<std::string>& request) {
    auto out = std::make_unique<PyPlan>();
    try {
      out->plan = ParsePlan(json);
    } catch (const JsonError& e) {
      throw py::value_error(e.what());
    }
    if (request) out->request = ParseOrThrow(*request);
    return out;
  }, py::arg("plan_json"), py::arg("request_json") = py::none());
  m.def("validate_json", [](const std::string& json) {
    const Request r = ParseOrThrow(json);
    const StatusMessage s = ValidateRequest(r);
    return py::make_tuple(std::string(ToString(s.status)), s.message);
  });
  m.def("models", &Models);
  m.def("evaluate_json", [](const std::string& json, double eps_min, double eps_max, double eps_step,
                            int runs, int threads, std::uint64_t seed, bool replanning,
                            const std::string& replan_solver, int replan_cooldown, int starts,
                            double tube_eps) {
    return Evaluate(json, {eps_min, eps_max, eps_step, runs, threads, seed, replanning, replan_solver,
                           replan_cooldown, starts, tube_eps});
  });
  // bench/python_bench.py: `n` solves by the C++ planner alone; seconds per solve.
  m.def("_bench_solve", [](const std::string& json, int n) {
    const Request request = ParseOrThrow(json);
    std::vector<double> seconds;
    py::gil_scoped_release release;
    for (int i = 0; i < n; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const Plan plan = ThreadPlanner().Solve(request);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (!plan.ok()) throw std::runtime_error("bench: plan " + plan.message);
    }
    return seconds;
  });
  // bench/python_bench.py: `n` readings of a request's JSON by the io layer; seconds each.
  m.def("_bench_parse", [](const std::string& json, int n) {
    std::vector<double> seconds;
    for (int i = 0; i < n; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const Request r = ParseOrThrow(json);
      seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return seconds;
  });
  m.def("_last_cpp_seconds", [] { return last_cpp_seconds; });
  m.def("loopback_config", [] { return std::string(dds::kLoopbackConfig); });

  py::class_<PyClient>(m, "Client")
      .def(py::init<int, const std::string&, const std::string&, int>(), py::arg("domain"),
           py::arg("dds_config"), py::arg("client_id"), py::arg("discovery_timeout_ms"))
      .def_property_readonly("id", &PyClient::id)
      .def_property_readonly("domain", &PyClient::domain)
      .def_property_readonly("config_source", &PyClient::config_source)
      .def("plan", &PyClient::Plan)
      .def("wait_for_server", &PyClient::WaitForServer)
      .def("report", &PyClient::Report)
      .def("wait_revision", &PyClient::WaitRevision)
      .def("wait_replan", &PyClient::WaitReplan)
      .def("take_events", &PyClient::TakeEvents)
      .def("_bench_plan", &PyClient::BenchPlan);

  // std::domain_error carries an invalid request's message: the package raises
  // tlqr.InvalidRequest for it (registered by tlqr/__init__.py via _set_invalid_request).
  // Never destroyed: it would be released after the interpreter ends.
  static py::object* invalid_request = new py::object();
  m.def("_set_invalid_request", [](py::object cls) { *invalid_request = std::move(cls); });
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const std::domain_error& e) {
      if (*invalid_request) {
        PyErr_SetString(invalid_request->ptr(), e.what());
      } else {
        PyErr_SetString(PyExc_ValueError, e.what());
      }
    }
  });
}
