// The raw-wire hostile suite: what a foreign integrator (or an attacker) can write on the
// DDS topics, written with nothing but the Cyclone DDS C API and the C types idlc makes from
// idl/tlqr.idl. No tlqr client library, no JSON, no mapping code: the limits come from
// docs/request.md and docs/protocol.md ("Limits"), the expected messages from their tables.
//
// One tlqr_server for the whole program, started here on a domain of the test pool
// (tests/support/dds_domain.hpp) and stopped by pid in the environment's TearDown (and in
// ChildProcess's destructor, whatever happens). Every hostile sample must get its reply:
// the test waits for it (no sleep), and only a reply missing after kReplyBound counts as a
// failure. Afterwards the server must plan the reference request exactly as before the
// attack (states equal to 1e-12) with a bounded resident memory.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds_domain.hpp"
#include "tlqr/process/child_process.hpp"
#include "tlqr.h"

namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;
using std::chrono::seconds;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// How long a reply may take before the test calls it missing. Generous on purpose: a reply
/// normally comes in milliseconds (a refusal) or within its request's deadline (a solve);
/// the bound only turns a reply that never comes into a failure instead of a hang.
constexpr auto kReplyBound = seconds(60);
/// Messages are at most this long (docs/request.md: "no message is longer than 1024 characters").
constexpr size_t kMaxMessage = 1024;
/// A refusal carries no trajectory and no copy of the request: besides its two ids it is a
/// few hundred bytes of fixed fields plus the message.
constexpr size_t kMaxRefusalPayload = 4096;

std::string Env(const char* name, const std::string& fallback = {}) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::string(v) : fallback;
}

void Check(dds_return_t rc, const char* what) {
  if (rc < 0) throw std::runtime_error(std::string(what) + ": " + dds_strretcode(rc));
}

// --- The request, as a foreign client holds it -------------------------------------------

struct Rows {
  std::vector<std::vector<double>> rows;
};

/// Every field of tlqr::idl::PlanRequest, with the values a careful client writes
/// (docs/protocol.md, "write when you do not care"), set to the reference request: the car
/// from (-1.5, 0.5, 0) to (-0.5, 1, 0) in 20 steps of 0.7 s around one obstacle.
struct Req {
  std::string client_id = "raw";
  std::string request_id;
  std::string model = "car";
  std::vector<std::pair<std::string, double>> params;
  std::vector<double> start{-1.5, 0.5, 0.0};
  std::vector<double> goal{-0.5, 1.0, 0.0};
  int32_t horizon = 20;
  std::optional<double> dt = 0.7;
  std::optional<std::vector<double>> u_min, u_max, x_min, x_max, Q, R, Qf, Wx, Wu;
  struct Obstacle {
    std::vector<double> center;
    double radius;
  };
  std::vector<Obstacle> obstacles{{{-1.0, 0.75}, 0.1}};
  double margin = 0.0;
  bool terminal = false;
  std::optional<double> threshold;
  std::optional<std::string> metric;
  std::optional<double> deadline = 5000.0;
  // Long enough that the search stops by its convergence rule, not by time: the reference
  // plan before and after the attack compare whatever the load (docs/request.md "The search").
  std::optional<double> search_ms = 60000.0;
  std::optional<std::string> angle_error;
  std::string solver = "auto";
  std::string guess = "auto";
  int32_t starts = 1;
  struct Warm {
    Rows states, controls;
    std::optional<Rows> multipliers;
  };
  std::optional<Warm> warm;
  std::optional<double> noise;
  std::optional<int32_t> max_iterations;
  std::string target_server;
  int32_t target_epoch = 0;
};

/// A tlqr_idl_PlanRequest pointing into a Req (which must outlive it).
class Sample {
 public:
  explicit Sample(const Req& r) {
    s_.client_id = Str(r.client_id);
    s_.request_id = Str(r.request_id);
    s_.model = Str(r.model);
    params_.reserve(r.params.size());
    for (const auto& [name, value] : r.params) params_.push_back({Str(name), value});
    s_.model_params = {static_cast<uint32_t>(params_.size()), static_cast<uint32_t>(params_.size()),
                       params_.data(), false};
    s_.start = View(r.start);
    s_.goal = View(r.goal);
    s_.horizon = r.horizon;
    Opt(s_.has_dt, s_.dt, r.dt);
    OptSeq(s_.bounds.has_u_min, s_.bounds.u_min, r.u_min);
    OptSeq(s_.bounds.has_u_max, s_.bounds.u_max, r.u_max);
    OptSeq(s_.bounds.has_x_min, s_.bounds.x_min, r.x_min);
    OptSeq(s_.bounds.has_x_max, s_.bounds.x_max, r.x_max);
    OptSeq(s_.weights.has_Q, s_.weights.Q, r.Q);
    OptSeq(s_.weights.has_R, s_.weights.R, r.R);
    OptSeq(s_.weights.has_Qf, s_.weights.Qf, r.Qf);
    OptSeq(s_.weights.has_Wx, s_.weights.Wx, r.Wx);
    OptSeq(s_.weights.has_Wu, s_.weights.Wu, r.Wu);
    obstacles_.reserve(r.obstacles.size());
    for (const auto& o : r.obstacles) obstacles_.push_back({View(o.center), o.radius});
    s_.obstacles = {static_cast<uint32_t>(obstacles_.size()), static_cast<uint32_t>(obstacles_.size()),
                    obstacles_.data(), false};
    s_.obstacle_margin = r.margin;
    s_.terminal_equality = r.terminal;
    Opt(s_.has_replan_threshold, s_.replan_threshold, r.threshold);
    s_.has_replan_metric = r.metric.has_value();
    s_.replan_metric = r.metric ? Str(*r.metric) : Str(kEmpty);
    Opt(s_.has_deadline_ms, s_.deadline_ms, r.deadline);
    Opt(s_.has_search_ms, s_.search_ms, r.search_ms);
    s_.has_angle_error = r.angle_error.has_value();
    s_.angle_error = r.angle_error ? Str(*r.angle_error) : Str(kEmpty);
    s_.solver = Str(r.solver);
    s_.initial_guess = Str(r.guess);
    s_.starts = r.starts;
    s_.has_warm_start = r.warm.has_value();
    if (r.warm) {
      s_.warm_start.states = RowsView(r.warm->states);
      s_.warm_start.controls = RowsView(r.warm->controls);
      s_.warm_start.has_multipliers = r.warm->multipliers.has_value();
      if (r.warm->multipliers) s_.warm_start.multipliers = RowsView(*r.warm->multipliers);
    }
    Opt(s_.has_noise_eps, s_.noise_eps, r.noise);
    Opt(s_.has_max_iterations, s_.max_iterations, r.max_iterations);
    s_.target_server = Str(r.target_server);
    s_.target_epoch = r.target_epoch;
  }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  const tlqr_idl_PlanRequest* get() const { return &s_; }

 private:
  static inline const std::string kEmpty;
  static char* Str(const std::string& s) { return const_cast<char*>(s.c_str()); }
  static tlqr_idl_Doubles View(const std::vector<double>& v) {
    return {static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()), const_cast<double*>(v.data()), false};
  }
  template <class T>
  static void Opt(bool& has, T& value, const std::optional<T>& v) {
    has = v.has_value();
    value = v.value_or(T{});
  }
  static void OptSeq(bool& has, tlqr_idl_Doubles& seq, const std::optional<std::vector<double>>& v) {
    has = v.has_value();
    seq = v ? View(*v) : tlqr_idl_Doubles{};
  }
  tlqr_idl_DoubleRows RowsView(const Rows& r) {
    auto& views = rows_.emplace_back();
    views.reserve(r.rows.size());
    for (const auto& row : r.rows) views.push_back(View(row));
    return {static_cast<uint32_t>(views.size()), static_cast<uint32_t>(views.size()), views.data(), false};
  }

  tlqr_idl_PlanRequest s_{};
  std::vector<tlqr_idl_ModelParam> params_;
  std::vector<tlqr_idl_Obstacle> obstacles_;
  std::vector<std::vector<tlqr_idl_Doubles>> rows_;
};

// --- What comes back ---------------------------------------------------------------------

struct Reply {
  std::string client_id, request_id, plan_id, message, server_id;
  int revision = 0;
  tlqr_idl_PlanStatus status = tlqr_idl_STATUS_INTERNAL_ERROR;
  std::vector<double> states;
  double cost = 0;
  size_t payload = 0;        ///< bytes of every string and number in the sample
  size_t echoed_numbers = 0; ///< numbers in the embedded request
  std::string echoed_model;
};

const char* StatusName(tlqr_idl_PlanStatus s) {
  switch (s) {
    case tlqr_idl_STATUS_OK: return "ok";
    case tlqr_idl_STATUS_INFEASIBLE: return "infeasible";
    case tlqr_idl_STATUS_MAX_ITERATIONS: return "max_iterations";
    case tlqr_idl_STATUS_TIMEOUT: return "timeout";
    case tlqr_idl_STATUS_INVALID_REQUEST: return "invalid_request";
    case tlqr_idl_STATUS_BUSY: return "busy";
    case tlqr_idl_STATUS_INTERNAL_ERROR: return "internal_error";
  }
  return "unknown";
}

size_t Len(const char* s) { return s != nullptr ? std::strlen(s) : 0; }
size_t Numbers(const tlqr_idl_Doubles& d) { return d._length; }
size_t Numbers(const tlqr_idl_DoubleRows& d) {
  size_t n = 0;
  for (uint32_t i = 0; i < d._length; ++i) n += d._buffer[i]._length;
  return n;
}

/// Numbers and string bytes of an embedded request.
std::pair<size_t, size_t> RequestSize(const tlqr_idl_PlanRequest& q) {
  size_t numbers = Numbers(q.start) + Numbers(q.goal) + Numbers(q.bounds.u_min) + Numbers(q.bounds.u_max) +
                   Numbers(q.bounds.x_min) + Numbers(q.bounds.x_max) + Numbers(q.weights.Q) + Numbers(q.weights.R) +
                   Numbers(q.weights.Qf) + Numbers(q.weights.Wx) + Numbers(q.weights.Wu) +
                   Numbers(q.warm_start.states) + Numbers(q.warm_start.controls) + Numbers(q.warm_start.multipliers);
  for (uint32_t i = 0; i < q.obstacles._length; ++i) numbers += 1 + q.obstacles._buffer[i].center._length;
  size_t text = Len(q.client_id) + Len(q.request_id) + Len(q.model) + Len(q.replan_metric) + Len(q.solver) +
                Len(q.initial_guess) + Len(q.target_server);
  for (uint32_t i = 0; i < q.model_params._length; ++i) {
    text += Len(q.model_params._buffer[i].name);
    ++numbers;
  }
  return {numbers, text};
}

Reply Read(const tlqr_idl_Plan& p) {
  Reply r;
  r.client_id = p.client_id ? p.client_id : "";
  r.request_id = p.request_id ? p.request_id : "";
  r.plan_id = p.plan_id ? p.plan_id : "";
  r.message = p.message ? p.message : "";
  r.server_id = p.server_id ? p.server_id : "";
  r.revision = p.revision;
  r.status = p.status;
  r.states.assign(p.states._buffer, p.states._buffer + p.states._length);
  r.cost = p.cost;
  const auto [echo_numbers, echo_text] = RequestSize(p.request);
  r.echoed_numbers = echo_numbers;
  r.echoed_model = p.request.model ? p.request.model : "";
  r.payload = Len(p.client_id) + Len(p.request_id) + Len(p.plan_id) + Len(p.message) + Len(p.model) +
              Len(p.solver) + Len(p.raw_message) + Len(p.replan_reason) + Len(p.server_id) +
              Len(p.requester) + Len(p.publisher) + echo_text +
              8 * (Numbers(p.states) + Numbers(p.controls) + Numbers(p.gains) + Numbers(p.covariance) + echo_numbers) +
              200;  // the fixed-size fields
  return r;
}

long RssKb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  }
  return -1;
}

// --- The service under attack --------------------------------------------------------------

class Wire : public ::testing::Environment {
 public:
  void SetUp() override {
    const std::string server_path = Env("TLQR_SERVER");
    ASSERT_FALSE(server_path.empty()) << "TLQR_SERVER is not set (tests/reliability/CMakeLists.txt sets it)";
    config = Env("TLQR_DDS_CONFIG");
    ASSERT_FALSE(config.empty()) << "TLQR_DDS_CONFIG is not set";
    domain = std::make_unique<tlqr::testing::DdsDomain>();
    const std::string log = Env("TLQR_LOG_DIR", "/tmp") + "/raw_wire_server.log";
    std::remove(log.c_str());
    server = std::make_unique<tlqr::reliability::ChildProcess>(
        std::vector<std::string>{server_path, "--domain", std::to_string(domain->id()), "--dds-config", config,
                                 "--workers", "2", "--log-level", "info", "--server-id", "raw-wire-server"},
        log);
    std::printf("raw wire: server pid %d on DDS domain %d, log %s\n", server->pid(), domain->id(), log.c_str());

    const std::string uri = "file://" + config;
    dds_domain = dds_create_domain(static_cast<dds_domainid_t>(domain->id()), uri.c_str());
    Check(dds_domain, "dds_create_domain");
    participant = dds_create_participant(static_cast<dds_domainid_t>(domain->id()), nullptr, nullptr);
    Check(participant, "dds_create_participant");

    request_topic = dds_create_topic(participant, &tlqr_idl_PlanRequest_desc, "tlqr/plan_request", nullptr, nullptr);
    plan_topic = dds_create_topic(participant, &tlqr_idl_Plan_desc, "tlqr/plan", nullptr, nullptr);
    tracking_topic = dds_create_topic(participant, &tlqr_idl_TrackingReport_desc, "tlqr/tracking", nullptr, nullptr);
    Check(request_topic, "request topic");
    Check(plan_topic, "plan topic");
    Check(tracking_topic, "tracking topic");

    // The QoS of docs/protocol.md ("QoS"); writes may block while a huge sample goes out.
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(30));
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    requests = dds_create_writer(participant, request_topic, q, nullptr);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 8);
    tracking = dds_create_writer(participant, tracking_topic, q, nullptr);
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(q, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
    plans = dds_create_reader(participant, plan_topic, q, nullptr);
    dds_delete_qos(q);
    Check(requests, "request writer");
    Check(tracking, "tracking writer");
    Check(plans, "plan reader");
    waitset = dds_create_waitset(participant);
    Check(waitset, "waitset");
    Check(dds_waitset_attach(waitset, dds_create_readcondition(plans, DDS_ANY_STATE), 1), "attach");

    // The server is up when both its request reader and plan writer matched ours.
    const auto until = Clock::now() + kReplyBound;
    for (;;) {
      dds_publication_matched_status_t pub{};
      dds_subscription_matched_status_t sub{};
      dds_get_publication_matched_status(requests, &pub);
      dds_get_subscription_matched_status(plans, &sub);
      if (pub.current_count >= 1 && sub.current_count >= 1) break;
      ASSERT_TRUE(server->running()) << "the server exited (see " << log << ")";
      ASSERT_LT(Clock::now(), until) << "no server matched within the bound (see " << log << ")";
      std::this_thread::sleep_for(milliseconds(20));
    }
  }

  void TearDown() override {
    if (participant > 0) dds_delete(participant);
    if (dds_domain > 0) dds_delete(dds_domain);
    participant = dds_domain = 0;
    if (server) {
      EXPECT_TRUE(server->running()) << "the server died during the attack";
      const int status = server->Stop(SIGTERM, milliseconds(20000));
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "server exit status " << status;
    }
    server.reset();
    domain.reset();
  }

  /// Takes every plan sample that arrived into `replies`.
  void Drain() {
    for (;;) {
      void* samples[64] = {};
      dds_sample_info_t infos[64];
      const dds_return_t n = dds_take(plans, samples, infos, 64, 64);
      Check(n, "dds_take");
      if (n == 0) return;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        Reply r = Read(*static_cast<const tlqr_idl_Plan*>(samples[i]));
        if (r.revision == 0) replies[{r.client_id, r.request_id}].push_back(std::move(r));
        ++taken;
      }
      dds_return_loan(plans, samples, n);
    }
  }

  /// The first `n` replies (revision 0) to (client, request), waiting up to kReplyBound for them.
  std::vector<Reply> Await(const std::string& client, const std::string& request, size_t n = 1) {
    const auto until = Clock::now() + kReplyBound;
    const auto key = std::make_pair(client, request);
    for (;;) {
      Drain();
      auto it = replies.find(key);
      if (it != replies.end() && it->second.size() >= n) {
        return std::vector<Reply>(it->second.begin(), it->second.begin() + static_cast<long>(n));
      }
      const auto left = until - Clock::now();
      if (left <= Clock::duration::zero()) return it == replies.end() ? std::vector<Reply>{} : it->second;
      dds_waitset_wait(waitset, nullptr, 0, std::min<dds_duration_t>(left.count(), DDS_MSECS(200)));
    }
  }

  void Write(const Req& r) {
    Sample s(r);
    Check(dds_write(requests, s.get()), "dds_write (request)");
  }

  std::unique_ptr<tlqr::testing::DdsDomain> domain;
  std::unique_ptr<tlqr::reliability::ChildProcess> server;
  std::string config;
  dds_entity_t dds_domain = 0, participant = 0, request_topic = 0, plan_topic = 0, tracking_topic = 0;
  dds_entity_t requests = 0, tracking = 0, plans = 0, waitset = 0;
  std::map<std::pair<std::string, std::string>, std::vector<Reply>> replies;
  size_t taken = 0;
  // The reference plan before the attack (first test) and the server's memory then.
  std::vector<double> reference_states;
  std::string reference_plan_id;
  long rss_before_kb = -1;
};

Wire* wire = nullptr;
int next_id = 0;
std::string NewId(const std::string& tag) { return "raw-" + std::to_string(++next_id) + "-" + tag; }

/// The reference request under a fresh id.
Req Reference(const std::string& tag) {
  Req r;
  r.request_id = NewId(tag);
  return r;
}

bool Solved(tlqr_idl_PlanStatus s) {
  return s == tlqr_idl_STATUS_OK || s == tlqr_idl_STATUS_INFEASIBLE || s == tlqr_idl_STATUS_MAX_ITERATIONS ||
         s == tlqr_idl_STATUS_TIMEOUT;
}

/// Writes `r` and checks its one reply: invalid_request whose message starts with
/// `field` (and says what to do), bounded; or, with field empty, a solver's answer
/// (ok, infeasible, max_iterations or timeout: the request was valid, only extreme).
void Expect(const Req& r, const std::string& field, const std::string& what) {
  SCOPED_TRACE(what);
  wire->Write(r);
  const auto got = wire->Await(r.client_id, r.request_id);
  ASSERT_EQ(got.size(), 1u) << what << ": no reply within " << kReplyBound.count() << " s";
  const Reply& reply = got[0];
  const std::string shown = reply.message.substr(0, 300);
  EXPECT_LE(reply.message.size(), kMaxMessage) << "unbounded message: " << shown;
  EXPECT_TRUE(std::isfinite(reply.cost)) << "a reply's cost is never NaN or infinite";
  if (field.empty()) {
    EXPECT_TRUE(Solved(reply.status)) << what << ": got " << StatusName(reply.status) << ": " << shown;
    return;
  }
  EXPECT_EQ(reply.status, tlqr_idl_STATUS_INVALID_REQUEST) << what << ": got " << StatusName(reply.status) << ": " << shown;
  EXPECT_EQ(reply.message.rfind(field, 0), 0u) << what << ": the message should start with '" << field << "': " << shown;
  EXPECT_NE(reply.message.find("; "), std::string::npos) << what << ": no fix in: " << shown;
  EXPECT_TRUE(reply.states.empty()) << "a refusal carries no trajectory";
  EXPECT_EQ(reply.echoed_numbers, 0u) << "a refusal does not echo the request";
  EXPECT_LE(reply.payload - reply.client_id.size() - reply.request_id.size(), kMaxRefusalPayload)
      << "the reply grows with the request: " << reply.payload << " bytes";
}

// --- 0. The reference plan, before anything hostile -------------------------------------------

TEST(RawWire, AReferenceRequestIsPlannedBeforeTheAttack) {
  // The first write after matching can still be lost (the server's reader may not have
  // matched this writer yet: docs/protocol.md, Pitfalls), so this one is resent, same id,
  // until its reply comes.
  const Req r = Reference("reference-before");
  const auto until = Clock::now() + kReplyBound;
  std::vector<Reply> got;
  while (got.empty() && Clock::now() < until) {
    wire->Write(r);
    const auto wait_until = Clock::now() + seconds(1);
    while (got.empty() && Clock::now() < wait_until) {
      wire->Drain();
      if (auto it = wire->replies.find({r.client_id, r.request_id}); it != wire->replies.end()) got = it->second;
      dds_waitset_wait(wire->waitset, nullptr, 0, DDS_MSECS(50));
    }
  }
  ASSERT_FALSE(got.empty()) << "no reply to the reference request";
  ASSERT_EQ(got[0].status, tlqr_idl_STATUS_OK) << got[0].message;
  ASSERT_EQ(got[0].states.size(), 21u * 3u);
  wire->reference_states = got[0].states;
  wire->reference_plan_id = got[0].plan_id;
  wire->rss_before_kb = RssKb(wire->server->pid());
  std::printf("raw wire: reference cost %.12g, server VmRSS %ld kB before the attack\n", got[0].cost,
              wire->rss_before_kb);
}

// --- 1. Every field at its limit (served) and just past it (refused, naming the field) --------

struct Case {
  std::string name;
  std::function<void(Req&)> mutate;
  std::string field;  ///< the message's first word; empty: a valid request (a solver answers)
};

/// Just past the limits of states and controls (1e6) and of weights (1e8).
constexpr double above6 = 1e6 * (1 + 1e-6), above8 = 1e8 * (1 + 1e-6);

std::vector<double> Row(size_t n, double v) { return std::vector<double>(n, v); }
Req::Warm Warm(int K, double state = 0.0, double control = 0.0) {
  Req::Warm w;
  w.states.rows.assign(static_cast<size_t>(K) + 1, Row(3, state));
  w.controls.rows.assign(static_cast<size_t>(K), Row(2, control));
  return w;
}

std::vector<Case> LimitCases() {
  std::vector<Case> c;
  auto valid = [&](std::string n, std::function<void(Req&)> f) { c.push_back({std::move(n), std::move(f), ""}); };
  auto invalid = [&](std::string n, std::function<void(Req&)> f, std::string field) {
    c.push_back({std::move(n), std::move(f), std::move(field)});
  };
  // Strings: 64 characters for names, 128 for ids (docs/request.md and docs/protocol.md, Limits).
  invalid("model_64", [](Req& r) { r.model = std::string(64, 'm'); }, "model: unknown model");
  invalid("model_65", [](Req& r) { r.model = std::string(65, 'm'); }, "model: is 65 characters long");
  invalid("model_empty", [](Req& r) { r.model.clear(); }, "model");
  invalid("solver_65", [](Req& r) { r.solver = std::string(65, 's'); }, "solver: is 65 characters long");
  invalid("solver_empty", [](Req& r) { r.solver.clear(); }, "solver");
  invalid("guess_65", [](Req& r) { r.guess = std::string(65, 'g'); }, "initial_guess: is 65 characters long");
  invalid("guess_empty", [](Req& r) { r.guess.clear(); }, "initial_guess");
  invalid("metric_65", [](Req& r) { r.metric = std::string(65, 'e'); }, "replan_metric: is 65 characters long");
  invalid("metric_empty", [](Req& r) { r.metric = std::string(); }, "replan_metric");
  valid("angle_error_plain", [](Req& r) { r.angle_error = "plain"; });
  invalid("angle_error_65", [](Req& r) { r.angle_error = std::string(65, 'e'); }, "angle_error: is 65 characters long");
  invalid("angle_error_unknown", [](Req& r) { r.angle_error = "degrees"; }, "angle_error");
  valid("metric_unset_garbage", [](Req& r) { r.metric.reset(); });  // has_replan_metric false: ignored
  invalid("param_name_65", [](Req& r) { r.params = {{std::string(65, 'p'), 0.5}}; }, "model_params.ppp");
  invalid("param_name_empty", [](Req& r) { r.params = {{"", 0.5}}; }, "model_params.");
  invalid("params_17", [](Req& r) {
    for (int i = 0; i < 17; ++i) r.params.emplace_back("p" + std::to_string(i), 1.0);
  }, "model_params: has 17 entries");
  invalid("params_16_unknown", [](Req& r) {
    for (int i = 0; i < 16; ++i) r.params.emplace_back("p" + std::to_string(i), 1.0);
  }, "model_params.p0: model 'car' has no such parameter");
  invalid("param_twice", [](Req& r) { r.params = {{"wheelbase", 0.5}, {"wheelbase", 0.7}}; },
          "model_params.wheelbase: is given twice");
  valid("client_id_128", [](Req& r) { r.client_id = std::string(128, 'c'); });
  invalid("client_id_129", [](Req& r) { r.client_id = std::string(129, 'c'); }, "client_id: is 129 characters long");
  valid("request_id_128", [](Req& r) { r.request_id = std::string(128 - r.request_id.size(), 'r') + r.request_id; });
  invalid("request_id_129", [](Req& r) { r.request_id = std::string(129 - r.request_id.size(), 'r') + r.request_id; },
          "request_id: is 129 characters long");
  invalid("target_129", [](Req& r) { r.target_server = std::string(129, 't'); }, "target_server: is 129 characters long");
  valid("target_epoch_max", [](Req& r) { r.target_epoch = std::numeric_limits<int32_t>::max(); });
  invalid("target_epoch_minus_1", [](Req& r) { r.target_epoch = -1; }, "target_epoch: must be >= 0");
  invalid("target_epoch_min", [](Req& r) { r.target_epoch = std::numeric_limits<int32_t>::min(); }, "target_epoch");
  // Counts.
  valid("horizon_1", [](Req& r) { r.horizon = 1; });
  valid("horizon_5000", [](Req& r) { r.horizon = 5000; r.deadline = 3000.0; });
  invalid("horizon_0", [](Req& r) { r.horizon = 0; }, "horizon");
  invalid("horizon_5001", [](Req& r) { r.horizon = 5001; }, "horizon");
  invalid("horizon_min", [](Req& r) { r.horizon = std::numeric_limits<int32_t>::min(); }, "horizon");
  invalid("horizon_max", [](Req& r) { r.horizon = std::numeric_limits<int32_t>::max(); }, "horizon");
  valid("starts_256", [](Req& r) { r.starts = 256; r.deadline = 3000.0; });
  invalid("starts_0", [](Req& r) { r.starts = 0; }, "starts");
  invalid("starts_257", [](Req& r) { r.starts = 257; }, "starts");
  invalid("starts_negative", [](Req& r) { r.starts = -1; }, "starts");
  valid("max_iterations_1", [](Req& r) { r.max_iterations = 1; });
  valid("max_iterations_100000", [](Req& r) { r.max_iterations = 100000; });
  invalid("max_iterations_0", [](Req& r) { r.max_iterations = 0; }, "max_iterations");
  invalid("max_iterations_100001", [](Req& r) { r.max_iterations = 100001; }, "max_iterations");
  valid("obstacles_256", [](Req& r) {
    r.obstacles.clear();
    for (int i = 0; i < 256; ++i) r.obstacles.push_back({{100.0 + i, 100.0}, 0.1});
  });
  invalid("obstacles_257", [](Req& r) {
    r.obstacles.clear();
    for (int i = 0; i < 257; ++i) r.obstacles.push_back({{100.0 + i, 100.0}, 0.1});
  }, "obstacles: has 257 entries");
  // Numbers at their limit and just past it.
  valid("dt_min", [](Req& r) { r.dt = 1e-6; });
  valid("dt_max", [](Req& r) { r.dt = 100.0; });
  invalid("dt_below", [](Req& r) { r.dt = 0.99e-6; }, "dt");
  invalid("dt_above", [](Req& r) { r.dt = 100.0001; }, "dt");
  invalid("dt_zero", [](Req& r) { r.dt = 0.0; }, "dt");
  valid("start_1e6", [](Req& r) { r.start = {1e6, -1e6, 0.0}; });
  invalid("start_above", [](Req& r) { r.start[0] = above6; }, "start[0]");
  invalid("start_below", [](Req& r) { r.start[1] = -above6; }, "start[1]");
  valid("goal_1e6", [](Req& r) { r.goal = {-1e6, 1e6, 1e6}; });
  invalid("goal_above", [](Req& r) { r.goal[2] = above6; }, "goal[2]");
  valid("u_bounds_1e6", [](Req& r) { r.u_min = Row(2, -1e6); r.u_max = Row(2, 1e6); });
  invalid("u_min_below", [](Req& r) { r.u_min = std::vector<double>{-above6, -1.5}; }, "bounds.u_min[0]");
  invalid("u_max_above", [](Req& r) { r.u_max = std::vector<double>{0.6, above6}; }, "bounds.u_max[1]");
  valid("x_bounds_1e6", [](Req& r) { r.x_min = Row(3, -1e6); r.x_max = Row(3, 1e6); });
  valid("x_bounds_inf", [](Req& r) { r.x_min = Row(3, -kInf); r.x_max = Row(3, kInf); });
  invalid("x_min_below", [](Req& r) { r.x_min = std::vector<double>{-9, -9, -above6}; }, "bounds.x_min[2]");
  invalid("x_max_above", [](Req& r) { r.x_max = std::vector<double>{above6, 9, 9}; }, "bounds.x_max[0]");
  valid("weights_1e8", [](Req& r) { r.Q = Row(3, 1e8); r.R = Row(2, 1e8); r.Qf = Row(3, 1e8); r.Wx = Row(3, 1e8); r.Wu = Row(2, 1e8); });
  invalid("Q_above", [](Req& r) { r.Q = std::vector<double>{above8, 0, 0}; }, "weights.Q[0]");
  invalid("R_above", [](Req& r) { r.R = std::vector<double>{1, above8}; }, "weights.R[1]");
  invalid("Qf_above", [](Req& r) { r.Qf = std::vector<double>{1, 1, above8}; }, "weights.Qf[2]");
  invalid("Wx_above", [](Req& r) { r.Wx = std::vector<double>{above8, 1, 1}; }, "weights.Wx[0]");
  invalid("Wu_above", [](Req& r) { r.Wu = std::vector<double>{above8, 1}; }, "weights.Wu[0]");
  valid("obstacle_at_limits", [](Req& r) { r.obstacles = {{{1e6, 1e6}, 1e6}}; });
  invalid("center_above", [](Req& r) { r.obstacles[0].center[1] = above6; }, "obstacles[0].center[1]");
  invalid("radius_above", [](Req& r) { r.obstacles = {{{1e6, 1e6}, above6}}; }, "obstacles[0].radius");
  invalid("radius_zero", [](Req& r) { r.obstacles[0].radius = 0.0; }, "obstacles[0].radius");
  valid("margin_1e6", [](Req& r) { r.obstacles.clear(); r.margin = 1e6; });
  invalid("margin_above", [](Req& r) { r.obstacles.clear(); r.margin = above6; }, "obstacle_margin");
  invalid("margin_negative", [](Req& r) { r.margin = -1e-9; }, "obstacle_margin");
  valid("threshold_1e6", [](Req& r) { r.threshold = 1e6; });
  invalid("threshold_above", [](Req& r) { r.threshold = above6; }, "replan_threshold");
  invalid("threshold_zero", [](Req& r) { r.threshold = 0.0; }, "replan_threshold");
  valid("deadline_one_hour", [](Req& r) { r.deadline = 3.6e6; });
  invalid("deadline_above", [](Req& r) { r.deadline = 3.6e6 + 1; }, "deadline_ms");
  invalid("deadline_zero", [](Req& r) { r.deadline = 0.0; }, "deadline_ms");
  valid("search_one_minute", [](Req& r) { r.search_ms = 60000.0; });
  valid("search_tiny", [](Req& r) { r.search_ms = 1e-6; });
  invalid("search_above", [](Req& r) { r.search_ms = 60000.001; }, "search_ms");
  invalid("search_zero", [](Req& r) { r.search_ms = 0.0; }, "search_ms");
  invalid("search_negative", [](Req& r) { r.search_ms = -1.0; }, "search_ms");
  valid("noise_0", [](Req& r) { r.noise = 0.0; });
  valid("noise_10", [](Req& r) { r.noise = 10.0; });
  invalid("noise_negative", [](Req& r) { r.noise = -1e-9; }, "noise_eps");
  invalid("noise_above", [](Req& r) { r.noise = 10.000001; }, "noise_eps");
  valid("wheelbase_min", [](Req& r) { r.params = {{"wheelbase", 0.001}}; });
  valid("wheelbase_max", [](Req& r) { r.params = {{"wheelbase", 1000.0}}; });
  invalid("wheelbase_below", [](Req& r) { r.params = {{"wheelbase", 0.00099}}; }, "model_params.wheelbase");
  invalid("wheelbase_above", [](Req& r) { r.params = {{"wheelbase", 1000.001}}; }, "model_params.wheelbase");
  valid("warm_start_at_limits", [](Req& r) {
    r.warm = Warm(20, 1e6, -1e6);
    r.warm->multipliers = Rows{std::vector<std::vector<double>>(20, Row(3, 1e15))};
  });
  invalid("warm_state_above", [](Req& r) { r.warm = Warm(20); r.warm->states.rows[3][0] = above6; },
          "warm_start.states[3][0]");
  invalid("warm_control_above", [](Req& r) { r.warm = Warm(20); r.warm->controls.rows[19][1] = -above6; },
          "warm_start.controls[19][1]");
  invalid("warm_multiplier_above", [](Req& r) {
    r.warm = Warm(20);
    r.warm->multipliers = Rows{std::vector<std::vector<double>>(20, Row(3, 0.0))};
    r.warm->multipliers->rows[5][2] = 1e15 * (1 + 1e-6);
  }, "warm_start.multipliers[5][2]");
  return c;
}

TEST(RawWire, EveryFieldAtItsLimitIsServedAndJustPastItIsRefusedNamingTheField) {
  for (const Case& c : LimitCases()) {
    Req r = Reference(c.name);
    c.mutate(r);
    Expect(r, c.field, c.name);
  }
}

// --- 2. NaN and infinities in every number ---------------------------------------------------

struct Slot {
  std::string field;  ///< as the message names it
  std::function<void(Req&, double)> set;
  bool infinite_ok = false;  ///< state bounds: +-inf means "no bound"
};

std::vector<Slot> NumberSlots() {
  std::vector<Slot> s;
  for (size_t i = 0; i < 3; ++i) {
    s.push_back({"start[" + std::to_string(i) + "]", [i](Req& r, double v) { r.start[i] = v; }});
    s.push_back({"goal[" + std::to_string(i) + "]", [i](Req& r, double v) { r.goal[i] = v; }});
    s.push_back({"bounds.x_min[" + std::to_string(i) + "]",
                 [i](Req& r, double v) { r.x_min = Row(3, -9); (*r.x_min)[i] = v; }, true});
    s.push_back({"bounds.x_max[" + std::to_string(i) + "]",
                 [i](Req& r, double v) { r.x_max = Row(3, 9); (*r.x_max)[i] = v; }, true});
    s.push_back({"weights.Q[" + std::to_string(i) + "]", [i](Req& r, double v) { r.Q = Row(3, 1); (*r.Q)[i] = v; }});
    s.push_back({"weights.Qf[" + std::to_string(i) + "]", [i](Req& r, double v) { r.Qf = Row(3, 1); (*r.Qf)[i] = v; }});
    s.push_back({"weights.Wx[" + std::to_string(i) + "]", [i](Req& r, double v) { r.Wx = Row(3, 1); (*r.Wx)[i] = v; }});
    s.push_back({"warm_start.states[4][" + std::to_string(i) + "]",
                 [i](Req& r, double v) { r.warm = Warm(20); r.warm->states.rows[4][i] = v; }});
    s.push_back({"warm_start.multipliers[2][" + std::to_string(i) + "]", [i](Req& r, double v) {
                   r.warm = Warm(20);
                   r.warm->multipliers = Rows{std::vector<std::vector<double>>(20, Row(3, 0.0))};
                   r.warm->multipliers->rows[2][i] = v;
                 }});
  }
  for (size_t i = 0; i < 2; ++i) {
    s.push_back({"bounds.u_min[" + std::to_string(i) + "]",
                 [i](Req& r, double v) { r.u_min = std::vector<double>{-0.6, -1.5}; (*r.u_min)[i] = v; }});
    s.push_back({"bounds.u_max[" + std::to_string(i) + "]",
                 [i](Req& r, double v) { r.u_max = std::vector<double>{0.6, 1.5}; (*r.u_max)[i] = v; }});
    s.push_back({"weights.R[" + std::to_string(i) + "]", [i](Req& r, double v) { r.R = Row(2, 1); (*r.R)[i] = v; }});
    s.push_back({"weights.Wu[" + std::to_string(i) + "]", [i](Req& r, double v) { r.Wu = Row(2, 1); (*r.Wu)[i] = v; }});
    s.push_back({"obstacles[0].center[" + std::to_string(i) + "]",
                 [i](Req& r, double v) { r.obstacles[0].center[i] = v; }});
    s.push_back({"warm_start.controls[7][" + std::to_string(i) + "]",
                 [i](Req& r, double v) { r.warm = Warm(20); r.warm->controls.rows[7][i] = v; }});
  }
  s.push_back({"dt", [](Req& r, double v) { r.dt = v; }});
  s.push_back({"obstacles[0].radius", [](Req& r, double v) { r.obstacles[0].radius = v; }});
  s.push_back({"obstacle_margin", [](Req& r, double v) { r.margin = v; }});
  s.push_back({"replan_threshold", [](Req& r, double v) { r.threshold = v; }});
  s.push_back({"deadline_ms", [](Req& r, double v) { r.deadline = v; }});
  s.push_back({"search_ms", [](Req& r, double v) { r.search_ms = v; }});
  s.push_back({"noise_eps", [](Req& r, double v) { r.noise = v; }});
  s.push_back({"model_params.wheelbase", [](Req& r, double v) { r.params = {{"wheelbase", v}}; }});
  return s;
}

TEST(RawWire, NaNAndInfinityInEveryNumberAreRefusedNamingTheField) {
  int cases = 0;
  for (const Slot& slot : NumberSlots()) {
    for (const auto& [tag, v] : {std::pair{"nan", kNaN}, std::pair{"inf", kInf}, std::pair{"-inf", -kInf}}) {
      if (slot.infinite_ok && std::isinf(v)) continue;
      Req r = Reference(slot.field + "=" + tag);
      slot.set(r, v);
      Expect(r, slot.field, slot.field + " = " + tag);
      ++cases;
    }
  }
  EXPECT_GE(cases, 100);
  // Infinite state bounds are "no bound": served.
  Req r = Reference("x-bounds-infinite");
  r.x_min = std::vector<double>{-kInf, -kInf, -kInf};
  Expect(r, "", "x_min all -inf");
}

// --- 3. Empty and huge strings, huge sequences -----------------------------------------------

struct Big {
  std::string name;
  std::function<void(Req&)> mutate;
  std::string field;
};

/// Empty strings, strings of 1 MiB, sequences of a million numbers or 100 000 entries.
std::vector<Big> BigCases() {
  static const std::string mb(std::size_t{1} << 20, 'x');
  return {
      {"client_id_empty", [](Req& r) { r.client_id.clear(); }, "client_id, request_id: must not be empty"},
      {"request_id_empty", [](Req& r) { r.request_id.clear(); }, "client_id, request_id: must not be empty"},
      {"client_id_1mb", [&](Req& r) { r.client_id = mb; }, "client_id: is 1048576 characters long"},
      {"request_id_1mb", [&](Req& r) { r.request_id = mb + r.request_id; }, "request_id: is 10"},
      {"target_1mb", [&](Req& r) { r.target_server = mb; }, "target_server: is 1048576 characters long"},
      {"model_1mb", [&](Req& r) { r.model = mb; }, "model: is 1048576 characters long"},
      {"solver_1mb", [&](Req& r) { r.solver = mb; }, "solver: is 1048576 characters long"},
      {"guess_1mb", [&](Req& r) { r.guess = mb; }, "initial_guess: is 1048576 characters long"},
      {"metric_1mb", [&](Req& r) { r.metric = mb; }, "replan_metric: is 1048576 characters long"},
      {"param_name_1mb", [&](Req& r) { r.params = {{mb, 1.0}}; }, "model_params.xxxx"},
      {"params_100000", [](Req& r) {
         r.params.clear();
         for (int i = 0; i < 100000; ++i) r.params.emplace_back("p" + std::to_string(i), 1.0);
       }, "model_params: has 100000 entries"},
      {"start_1m_numbers", [](Req& r) { r.start.assign(std::size_t{1} << 20, 0.5); }, "start: has 1048576 numbers"},
      {"goal_empty", [](Req& r) { r.goal.clear(); }, "goal: has 0 numbers"},
      {"Qf_1m_numbers", [](Req& r) { r.Qf = Row(std::size_t{1} << 20, 1.0); }, "weights.Qf"},
      {"u_min_1m_numbers", [](Req& r) { r.u_min = Row(std::size_t{1} << 20, -1.0); }, "bounds.u_min"},
      {"obstacles_100000", [](Req& r) { r.obstacles.assign(100000, Req::Obstacle{{5.0, 5.0}, 0.1}); }, "obstacles"},
      {"center_1m_numbers", [](Req& r) { r.obstacles[0].center.assign(std::size_t{1} << 20, 1.0); }, "obstacles[0].center"},
      {"warm_rows_100000", [](Req& r) { r.warm = Warm(20); r.warm->states.rows.assign(100000, Row(3, 0)); },
       "warm_start.states"},
      {"warm_row_1m_numbers", [](Req& r) { r.warm = Warm(20); r.warm->controls.rows[0].assign(std::size_t{1} << 20, 0); },
       "warm_start.controls[0]"},
      {"warm_empty", [](Req& r) { r.warm = Req::Warm{}; }, "warm_start.states"},
  };
}

TEST(RawWire, EmptyAndHugeStringsAndHugeSequencesAreRefusedWithASmallReply) {
  for (const Big& c : BigCases()) {
    Req r = Reference(c.name);
    c.mutate(r);
    Expect(r, c.field, c.name);
  }
}

// --- 4. Reused ids with different content ------------------------------------------------------

TEST(RawWire, AReusedIdWithOtherContentIsRefusedAndTheFirstAnswerStands) {
  const Req first = Reference("reused");
  Expect(first, "", "first use");
  const std::string plan_id = wire->replies[{first.client_id, first.request_id}][0].plan_id;
  Req other = first;
  other.goal = {-0.4, 1.1, 0.0};
  wire->Write(other);
  auto got = wire->Await(first.client_id, first.request_id, 2);
  ASSERT_EQ(got.size(), 2u) << "no reply to the reused id";
  EXPECT_EQ(got[1].status, tlqr_idl_STATUS_INVALID_REQUEST) << got[1].message;
  EXPECT_EQ(got[1].message.rfind("request_id: '" + first.request_id + "' was already used for a different request", 0), 0u)
      << got[1].message;
  wire->Write(first);  // the original again: a retry, the same plan
  got = wire->Await(first.client_id, first.request_id, 3);
  ASSERT_EQ(got.size(), 3u) << "the retry got no reply";
  EXPECT_EQ(got[2].status, tlqr_idl_STATUS_OK) << got[2].message;
  EXPECT_EQ(got[2].plan_id, plan_id) << "a retry is answered with the first plan, not solved again";
  // The same id under another client id is another request.
  Req elsewhere = other;
  elsewhere.client_id = "raw-other-client";
  Expect(elsewhere, "", "same request id, other client");
}

// --- 5. Disposes and unregisters of request instances --------------------------------------------

TEST(RawWire, DisposesAndUnregistersOfRequestInstancesBreakNothing) {
  // A request in flight whose instance is disposed and unregistered at once is still answered.
  Req inflight = Reference("disposed-in-flight");
  inflight.client_id = "raw-disposer";
  {
    Sample s(inflight);
    ASSERT_EQ(dds_write(wire->requests, s.get()), DDS_RETCODE_OK);
    ASSERT_EQ(dds_dispose(wire->requests, s.get()), DDS_RETCODE_OK);
    ASSERT_EQ(dds_unregister_instance(wire->requests, s.get()), DDS_RETCODE_OK);
  }
  const auto got = wire->Await(inflight.client_id, inflight.request_id);
  ASSERT_EQ(got.size(), 1u) << "a disposed request instance lost its reply";
  EXPECT_EQ(got[0].status, tlqr_idl_STATUS_OK) << got[0].message;
  // Disposes and unregisters of instances never written, of the empty key, of a 1 MB key,
  // and writedispose (data and dispose in one sample).
  const std::vector<std::string> keys{"raw-never-written", "", std::string(std::size_t{1} << 20, 'k'), "raw"};
  for (const std::string& key : keys) {
    Req r = Reference("dispose");
    r.client_id = key;
    Sample s(r);
    EXPECT_EQ(dds_dispose(wire->requests, s.get()), DDS_RETCODE_OK);
    dds_unregister_instance(wire->requests, s.get());  // may fail for an instance never registered
    EXPECT_EQ(dds_dispose(wire->requests, s.get()), DDS_RETCODE_OK);
  }
  Req wd = Reference("writedispose");
  {
    Sample s(wd);
    ASSERT_EQ(dds_writedispose(wire->requests, s.get()), DDS_RETCODE_OK);
  }
  const auto wd_reply = wire->Await(wd.client_id, wd.request_id);
  ASSERT_EQ(wd_reply.size(), 1u) << "a request written with writedispose got no reply";
  EXPECT_TRUE(Solved(wd_reply[0].status)) << wd_reply[0].message;
  // The service goes on for the instances that were disposed.
  Req after = Reference("after-dispose");
  Expect(after, "", "a request after the disposes");
}

// --- 6. Tracking reports with garbage -------------------------------------------------------------

TEST(RawWire, GarbageTrackingReportsBreakNothing) {
  const std::string plan_id = wire->reference_plan_id;  // a plan of ours, to aim at
  const std::string mb(std::size_t{1} << 20, 'z');
  std::vector<double> huge(std::size_t{1} << 20, 1.0), nan3{kNaN, kNaN, kNaN}, inf3{kInf, -kInf, 0}, ok3{-1.5, 0.3, 0};
  struct Report {
    std::string client, plan;
    int revision, step;
    const std::vector<double>* state;
    double error;
  };
  const std::vector<Report> reports{
      {"raw", plan_id, 0, 1, &nan3, 10.0},      {"raw", plan_id, 0, 1, &inf3, kInf},
      {"raw", plan_id, 0, 1, &ok3, kNaN},       {"raw", plan_id, 0, -1, &ok3, 10.0},
      {"raw", plan_id, 0, std::numeric_limits<int>::max(), &ok3, 10.0},
      {"raw", plan_id, std::numeric_limits<int>::min(), 1, &ok3, 10.0},
      {"raw", plan_id, std::numeric_limits<int>::max(), 1, &ok3, 10.0},
      {"raw", plan_id, 0, 1, &huge, 10.0},      {"raw", mb, 0, 1, &ok3, 10.0},
      {mb, plan_id, 0, 1, &ok3, 10.0},          {"", "", 0, 0, &ok3, 0.0},
      {"raw", "", 0, 1, &ok3, -kInf},           {"raw", plan_id, 0, 2, &huge, kNaN},
  };
  for (const Report& rep : reports) {
    tlqr_idl_TrackingReport s{};
    s.client_id = const_cast<char*>(rep.client.c_str());
    s.plan_id = const_cast<char*>(rep.plan.c_str());
    s.revision = rep.revision;
    s.step = rep.step;
    s.state = {static_cast<uint32_t>(rep.state->size()), static_cast<uint32_t>(rep.state->size()),
               const_cast<double*>(rep.state->data()), false};
    s.error = rep.error;
    EXPECT_EQ(dds_write(wire->tracking, &s), DDS_RETCODE_OK);
    EXPECT_EQ(dds_dispose(wire->tracking, &s), DDS_RETCODE_OK);
  }
  // The monitor read them all (acknowledged), and the server goes on serving.
  EXPECT_EQ(dds_wait_for_acks(wire->tracking, DDS_SECS(60)), DDS_RETCODE_OK);
  Expect(Reference("after-reports"), "", "a request after the garbage reports");
}

// --- 7. A burst of 2 000 requests -------------------------------------------------------------------

TEST(RawWire, ABurstOf2000RequestsIsAnsweredEveryOne) {
  constexpr int kBurst = 2000;
  std::vector<Req> burst;
  burst.reserve(kBurst);
  for (int i = 0; i < kBurst; ++i) {
    burst.push_back(Reference("burst"));
    burst.back().client_id = "raw-burst";
    if (i % 4 == 1) burst.back().horizon = 0;                        // refused at once
    if (i % 4 == 2) burst.back().start[0] = kNaN;                     // refused at once
  }
  const auto t0 = Clock::now();
  for (const Req& r : burst) wire->Write(r);
  std::map<std::string, int> statuses;
  int missing = 0;
  for (const Req& r : burst) {
    const auto got = wire->Await(r.client_id, r.request_id);
    if (got.empty()) {
      ++missing;
      continue;
    }
    ++statuses[StatusName(got[0].status)];
    EXPECT_LE(got[0].message.size(), kMaxMessage);
  }
  std::string summary;
  for (const auto& [s, n] : statuses) summary += s + " " + std::to_string(n) + ", ";
  std::printf("raw wire: burst of %d answered in %.1f s: %s%d missing\n", kBurst,
              std::chrono::duration<double>(Clock::now() - t0).count(), summary.c_str(), missing);
  EXPECT_EQ(missing, 0) << "requests of the burst got no reply";
  EXPECT_EQ(statuses["invalid_request"], kBurst / 2) << summary;
  EXPECT_EQ(statuses["ok"] + statuses["busy"] + statuses["timeout"], kBurst / 2) << summary;
  EXPECT_EQ(statuses["internal_error"], 0) << summary;
}

// --- 8. Afterwards: the same plan, bounded memory ---------------------------------------------------

TEST(RawWire, AfterTheAttackTheServerPlansAsBeforeWithBoundedMemory) {
  ASSERT_FALSE(wire->reference_states.empty()) << "the first test found no reference plan";
  Req r = Reference("reference-after");
  wire->Write(r);
  const auto got = wire->Await(r.client_id, r.request_id);
  ASSERT_EQ(got.size(), 1u) << "no reply to the reference request after the attack";
  ASSERT_EQ(got[0].status, tlqr_idl_STATUS_OK) << got[0].message;
  ASSERT_EQ(got[0].states.size(), wire->reference_states.size());
  double worst = 0;
  for (size_t i = 0; i < got[0].states.size(); ++i) {
    worst = std::max(worst, std::abs(got[0].states[i] - wire->reference_states[i]));
  }
  EXPECT_LE(worst, 1e-12) << "the plan after the attack differs from the one before by " << worst;
  const long rss_after = RssKb(wire->server->pid());
  ASSERT_GT(rss_after, 0);
  // The attack wrote ~50 MB of hostile samples. What the server keeps of them must not grow
  // with them: besides its fixed reservations (docs/protocol.md, Memory: the heap reserve, the
  // bounded reply cache) it may hold a few copies of the largest sample in its allocator.
  EXPECT_LE(rss_after, wire->rss_before_kb + 96 * 1024) << "the server's memory grew with the attack";
  // The same huge samples twice more, and 16 distinct client ids of 1 MiB (the server used to
  // keep each one's refusal, ids included, for late joiners: +7 MB per id): what the first
  // round made the allocator keep is reused, and no per-client state is kept for ids no
  // client can have.
  for (int round = 0; round < 2; ++round) {
    for (const Big& c : BigCases()) {
      Req big = Reference(c.name);
      c.mutate(big);
      Expect(big, c.field, c.name + " (again)");
    }
  }
  for (int i = 0; i < 16; ++i) {
    Req big = Reference("distinct-overlong-client");
    big.client_id = std::string(std::size_t{1} << 20, 'd') + std::to_string(i);
    Expect(big, "client_id: is 10", "distinct over-long client id");
  }
  const long rss_repeat = RssKb(wire->server->pid());
  std::printf("raw wire: states differ by %.3g; server VmRSS %ld kB before, %ld kB after the attack, %ld kB "
              "after repeating it (%zu plan samples read)\n",
              worst, wire->rss_before_kb, rss_after, rss_repeat, wire->taken);
  EXPECT_LE(rss_repeat, rss_after + 64 * 1024) << "repeating the attack made the server's memory grow again";
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  wire = new Wire;
  ::testing::AddGlobalTestEnvironment(wire);  // gtest owns it
  return RUN_ALL_TESTS();
}
