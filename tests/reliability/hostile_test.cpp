// Hostile input over DDS: every malformed request we can think of gets exactly one
// reply with the right status and a message naming the field, while a well-behaved client
// keeps receiving correct plans from the same server. One server for the whole suite
// (started by the environment below, stopped by pid in its destructor).
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <tuple>

#include "tlqr/client/client.hpp"
#include "tlqr/dds/endpoint.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/qos.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/types/limits.hpp"
#include "tlqr/harness/harness.hpp"
#include "time_scale.hpp"

namespace tlqr::reliability {
namespace {

using std::chrono::milliseconds;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The server, one participant, the attacker's client, a spy and the well-behaved client.
class Service : public ::testing::Environment {
 public:
  void SetUp() override {
    server = std::make_unique<ChildProcess>(
        env.ServerArgv({"--workers", "2", "--log-level", "warn", "--replan-cooldown-ms", "0"}),
        env.log_dir + "/hostile_server.log");
    participant = std::make_unique<dds::Participant>(env.domain_options());
    spy = std::make_unique<PlanSpy>(*participant);
    raw_topic = std::make_unique<dds::Topic<tlqr_idl_PlanRequest>>(*participant);
    raw = std::make_unique<dds::Writer<tlqr_idl_PlanRequest>>(*participant, *raw_topic, dds::qos::RequestWriter());
    attacker = std::make_unique<client::Client>(*participant, client::ClientOptions{"attacker"});
    good = std::make_unique<client::Client>(*participant, client::ClientOptions{"good"});
    ASSERT_TRUE(attacker->WaitForServer(milliseconds(15000))) << "no server (see hostile_server.log)";
    ASSERT_TRUE(good->WaitForServer(milliseconds(15000)));
    good_thread = std::thread([this] { GoodClientLoop(); });
  }

  void TearDown() override {
    stop = true;
    if (good_thread.joinable()) good_thread.join();
    // The well-behaved client was served throughout, with correct plans only.
    EXPECT_GE(good_ok.load(), 10) << "the well-behaved client got too few plans";
    EXPECT_EQ(good_bad.load(), 0) << good_failure;
    EXPECT_LT(good_worst_ms.load(), 5000.0 * tlqr::testing::TimeScale()) << "a good request waited too long";
    std::printf("well-behaved client: %d correct plans, worst round trip %.1f ms\n",
                good_ok.load(), good_worst_ms.load());
    // Nothing reached the server that killed it.
    EXPECT_TRUE(server->running()) << "the server died during the hostile suite";
    good.reset();
    attacker.reset();
    raw.reset();
    raw_topic.reset();
    spy.reset();
    participant.reset();
    const int status = server->Stop(SIGTERM, milliseconds(10000));
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "server exit status " << status;
    server.reset();
  }

  void GoodClientLoop() {
    const Request r = PaperRequest();
    while (!stop) {
      const auto t0 = Clock::now();
      client::RequestOptions o;
      o.timeout = milliseconds(10000);
      const dds::PlanMessage m = good->RequestPlan(r, o);
      const double ms = MsSince(t0);
      const std::string err = CheckPlan(r, m);
      if (err.empty()) {
        ++good_ok;
      } else {
        ++good_bad;
        std::lock_guard lock(mutex);
        good_failure = "well-behaved client: " + err;
      }
      if (ms > good_worst_ms) good_worst_ms = ms;
      std::this_thread::sleep_for(milliseconds(50));
    }
  }

  TestEnv env;
  std::unique_ptr<ChildProcess> server;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<PlanSpy> spy;
  // Samples the client library cannot write (duplicate parameters, negative epochs, ...).
  std::unique_ptr<dds::Topic<tlqr_idl_PlanRequest>> raw_topic;
  std::unique_ptr<dds::Writer<tlqr_idl_PlanRequest>> raw;
  std::unique_ptr<client::Client> attacker, good;
  std::thread good_thread;
  std::atomic<bool> stop{false};
  std::atomic<int> good_ok{0}, good_bad{0};
  std::atomic<double> good_worst_ms{0};
  std::mutex mutex;
  std::string good_failure;
};

Service* service = nullptr;

/// Sends `r` as the attacker and returns the one reply (status timeout if none came).
dds::PlanMessage Ask(const Request& r, const std::string& id = {}) {
  const std::string sent = service->attacker->Send(r, id);
  auto reply = service->attacker->WaitReply(sent, Clock::now() + milliseconds(20000));
  if (!reply) {
    dds::PlanMessage none;
    none.plan = Plan::Failure(Status::kTimeout, "test: no reply to " + sent);
    return none;
  }
  return *reply;
}

struct Case {
  std::string name;
  std::function<void(Request&)> mutate;
  Status status;
  std::string message_prefix;  // the field the message must start with
  bool says_fix = true;        // the message has "; <what to do>"
  // The reply is checked on the wire (the spy), not through the client library (which now
  // delivers such plans too: NonOkPlanWithTrajectoryReachesTheClientLibrary below).
  bool on_the_wire = false;
};

std::vector<Case> Cases() {
  std::vector<Case> cases;
  auto bad = [&](std::string name, std::function<void(Request&)> f, std::string prefix) {
    cases.push_back({std::move(name), std::move(f), Status::kInvalidRequest, std::move(prefix)});
  };
  // NaN and +-inf in every numeric field.
  const std::vector<std::pair<std::string, double>> specials{{"nan", kNaN}, {"inf", kInf}, {"minf", -kInf}};
  for (const auto& [tag, v] : specials) {
    for (int i = 0; i < 3; ++i) {
      bad("start" + std::to_string(i) + "_" + tag, [i, v = v](Request& r) { r.start[i] = v; },
          "start[" + std::to_string(i) + "]");
      bad("goal" + std::to_string(i) + "_" + tag, [i, v = v](Request& r) { r.goal[i] = v; },
          "goal[" + std::to_string(i) + "]");
    }
    bad("dt_" + tag, [v = v](Request& r) { r.dt = v; }, "dt");
    bad("obstacle_margin_" + tag, [v = v](Request& r) { r.obstacle_margin = v; }, "obstacle_margin");
    bad("replan_threshold_" + tag, [v = v](Request& r) { r.replan_threshold = v; }, "replan_threshold");
    bad("deadline_ms_" + tag, [v = v](Request& r) { r.deadline_ms = v; }, "deadline_ms");
    bad("noise_eps_" + tag, [v = v](Request& r) { r.noise_eps = v; }, "noise_eps");
    bad("wheelbase_" + tag, [v = v](Request& r) { r.model_params["wheelbase"] = v; }, "model_params.wheelbase");
    for (int i = 0; i < 2; ++i) {
      bad("u_min" + std::to_string(i) + "_" + tag,
          [i, v = v](Request& r) { r.bounds.u_min = Numbers{-0.6, -1.5}; (*r.bounds.u_min)[i] = v; },
          v == -kInf ? "bounds.u_min[" + std::to_string(i) + "]" : "bounds.u_min[" + std::to_string(i) + "]");
      bad("u_max" + std::to_string(i) + "_" + tag,
          [i, v = v](Request& r) { r.bounds.u_max = Numbers{0.6, 1.5}; (*r.bounds.u_max)[i] = v; },
          "bounds.u_max[" + std::to_string(i) + "]");
      bad("R" + std::to_string(i) + "_" + tag,
          [i, v = v](Request& r) { r.weights.R = Numbers{1, 1}; (*r.weights.R)[i] = v; },
          "weights.R[" + std::to_string(i) + "]");
      bad("Wu" + std::to_string(i) + "_" + tag,
          [i, v = v](Request& r) { r.weights.Wu = Numbers{1, 1}; (*r.weights.Wu)[i] = v; },
          "weights.Wu[" + std::to_string(i) + "]");
      bad("center" + std::to_string(i) + "_" + tag, [i, v = v](Request& r) { r.obstacles[0].center[i] = v; },
          "obstacles[0].center[" + std::to_string(i) + "]");
    }
    for (const char* w : {"Q", "Qf", "Wx"}) {
      bad(std::string(w) + "_" + tag,
          [w = std::string(w), v = v](Request& r) {
            Numbers n{1, 1, 1};
            n[1] = v;
            if (w == "Q") r.weights.Q = n;
            if (w == "Qf") r.weights.Qf = n;
            if (w == "Wx") r.weights.Wx = n;
          },
          "weights." + std::string(w) + "[1]");
    }
    bad("radius_" + tag, [v = v](Request& r) { r.obstacles[0].radius = v; }, "obstacles[0].radius");
    bad("warm_state_" + tag,
        [v = v](Request& r) {
          WarmStart w;
          w.states.assign(21, Numbers{0, 0, 0});
          w.controls.assign(20, Numbers{0, 0});
          w.states[7][2] = v;
          r.warm_start = w;
        },
        "warm_start.states[7][2]");
    bad("warm_control_" + tag,
        [v = v](Request& r) {
          WarmStart w;
          w.states.assign(21, Numbers{0, 0, 0});
          w.controls.assign(20, Numbers{0, 0});
          w.controls[19][1] = v;
          r.warm_start = w;
        },
        "warm_start.controls[19][1]");
  }
  bad("x_min_nan", [](Request& r) { r.bounds.x_min = Numbers{-9, kNaN, -9}; }, "bounds.x_min[1]");
  bad("x_max_nan", [](Request& r) { r.bounds.x_max = Numbers{9, 9, kNaN}; }, "bounds.x_max[2]");
  // Wrong dimensions, empty and giant sequences.
  bad("start_short", [](Request& r) { r.start = {0, 0}; }, "start");
  bad("start_long", [](Request& r) { r.start = {0, 0, 0, 0}; }, "start");
  bad("start_empty", [](Request& r) { r.start.clear(); }, "start");
  bad("start_giant", [](Request& r) { r.start.assign(200000, 0.5); }, "start");
  bad("goal_empty", [](Request& r) { r.goal.clear(); }, "goal");
  bad("u_min_dims", [](Request& r) { r.bounds.u_min = Numbers{-1, -1, -1}; }, "bounds.u_min");
  bad("u_max_empty", [](Request& r) { r.bounds.u_max = Numbers{}; }, "bounds.u_max");
  bad("x_min_dims", [](Request& r) { r.bounds.x_min = Numbers{-1}; }, "bounds.x_min");
  bad("Q_dims", [](Request& r) { r.weights.Q = Numbers{1, 1, 1, 1, 1}; }, "weights.Q");
  bad("R_empty", [](Request& r) { r.weights.R = Numbers{}; }, "weights.R");
  bad("Qf_giant", [](Request& r) { r.weights.Qf.emplace(300000, 1.0); }, "weights.Qf");
  bad("center_dims", [](Request& r) { r.obstacles[0].center = {1, 2, 3}; }, "obstacles[0].center");
  bad("center_empty", [](Request& r) { r.obstacles[0].center.clear(); }, "obstacles[0].center");
  bad("obstacles_giant",
      [](Request& r) { r.obstacles.assign(20000, Obstacle{{5.0, 5.0}, 0.1}); }, "obstacles");
  bad("warm_rows", [](Request& r) {
        r.warm_start = WarmStart{NumberRows(5, Numbers{0, 0, 0}), NumberRows(20, Numbers{0, 0}), std::nullopt};
      }, "warm_start.states");
  bad("warm_empty", [](Request& r) { r.warm_start = WarmStart{}; }, "warm_start.states");
  bad("warm_giant", [](Request& r) {
        r.warm_start = WarmStart{NumberRows(30000, Numbers{0, 0, 0}), NumberRows(20, Numbers{0, 0}), std::nullopt};
      }, "warm_start.states");
  bad("warm_col_dims", [](Request& r) {
        r.warm_start = WarmStart{NumberRows(21, Numbers{0, 0, 0}), NumberRows(20, Numbers{0}), std::nullopt};
      }, "warm_start.controls[0]");
  bad("multipliers_dims", [](Request& r) {
        r.warm_start = WarmStart{NumberRows(21, Numbers{0, 0, 0}), NumberRows(20, Numbers{0, 0}),
                                 NumberRows(3, Numbers{0, 0, 0})};
      }, "warm_start.multipliers");
  // Horizon, dt, counts.
  bad("horizon_0", [](Request& r) { r.horizon = 0; }, "horizon");
  bad("horizon_negative", [](Request& r) { r.horizon = -20; }, "horizon");
  bad("horizon_huge", [](Request& r) { r.horizon = kMaxHorizon + 1; }, "horizon");
  bad("horizon_int_max", [](Request& r) { r.horizon = std::numeric_limits<int>::max(); }, "horizon");
  bad("horizon_int_min", [](Request& r) { r.horizon = std::numeric_limits<int>::min(); }, "horizon");
  bad("dt_0", [](Request& r) { r.dt = 0.0; }, "dt");
  bad("dt_negative", [](Request& r) { r.dt = -0.7; }, "dt");
  bad("deadline_0", [](Request& r) { r.deadline_ms = 0.0; }, "deadline_ms");
  bad("deadline_negative", [](Request& r) { r.deadline_ms = -1.0; }, "deadline_ms");
  bad("starts_0", [](Request& r) { r.starts = 0; }, "starts");
  bad("starts_huge", [](Request& r) { r.starts = 100000; }, "starts");
  bad("max_iterations_0", [](Request& r) { r.max_iterations = 0; }, "max_iterations");
  bad("max_iterations_negative", [](Request& r) { r.max_iterations = -5; }, "max_iterations");
  bad("noise_eps_huge", [](Request& r) { r.noise_eps = 1e9; }, "noise_eps");
  bad("margin_negative", [](Request& r) { r.obstacle_margin = -0.5; }, "obstacle_margin");
  bad("threshold_0", [](Request& r) { r.replan_threshold = 0.0; }, "replan_threshold");
  bad("radius_0", [](Request& r) { r.obstacles[0].radius = 0.0; }, "obstacles[0].radius");
  bad("radius_negative", [](Request& r) { r.obstacles[0].radius = -1.0; }, "obstacles[0].radius");
  bad("wheelbase_0", [](Request& r) { r.model_params["wheelbase"] = 0.0; }, "model_params.wheelbase");
  // Extreme but finite numbers (limits.hpp): each came back as internal_error once, some
  // with a NaN cost.
  bad("dt_huge", [](Request& r) { r.dt = 1e300; }, "dt");
  bad("dt_tiny", [](Request& r) { r.dt = 1e-300; }, "dt");
  bad("wheelbase_tiny", [](Request& r) { r.model_params["wheelbase"] = 1e-300; }, "model_params.wheelbase");
  bad("Qf_huge", [](Request& r) { r.weights.Qf = Numbers{1e308, 1e308, 1e308}; }, "weights.Qf[0]");
  bad("start_huge", [](Request& r) { r.start = {1e300, 0.5, 0.0}; }, "start[0]");
  bad("deadline_huge", [](Request& r) { r.deadline_ms = 1e300; }, "deadline_ms");
  bad("u_bounds_huge", [](Request& r) { r.bounds.u_min = Numbers{-1e300, -1.5}; r.bounds.u_max = Numbers{1e300, 1.5}; },
      "bounds.u_min[0]");
  // Names.
  bad("unknown_model", [](Request& r) { r.model = "boat"; }, "model");
  bad("empty_model", [](Request& r) { r.model = ""; }, "model");
  bad("giant_model_name", [](Request& r) { r.model = std::string(100000, 'x'); }, "model");
  bad("model_name_8mb", [](Request& r) { r.model = std::string(std::size_t{8} << 20, 'x'); }, "model");
  bad("model_name_65", [](Request& r) { r.model = std::string(65, 'x'); }, "model");
  bad("giant_solver_name", [](Request& r) { r.solver = std::string(std::size_t{1} << 20, 's'); }, "solver");
  bad("giant_metric_name", [](Request& r) { r.replan_metric = std::string(std::size_t{1} << 20, 'm'); }, "replan_metric");
  bad("giant_param_name", [](Request& r) { r.model_params[std::string(std::size_t{1} << 20, 'p')] = 1; },
      "model_params.pppp");
  bad("unknown_long_guess", [](Request& r) { r.initial_guess = std::string(64, 'g'); }, "initial_guess");
  bad("unknown_solver", [](Request& r) { r.solver = "simplex"; }, "solver");
  bad("unknown_guess", [](Request& r) { r.initial_guess = "psychic"; }, "initial_guess");
  bad("unknown_metric", [](Request& r) { r.replan_metric = "manhattan"; }, "replan_metric");
  // Weights that are not PSD / PD / symmetric.
  bad("Q_not_psd", [](Request& r) { r.weights.Q = Numbers{1, 0, 0, 0, -1, 0, 0, 0, 1}; }, "weights.Q");
  bad("Q_diag_negative", [](Request& r) { r.weights.Q = Numbers{1, -1e-3, 1}; }, "weights.Q");
  bad("Qf_not_symmetric", [](Request& r) { r.weights.Qf = Numbers{1, 2, 0, 0, 1, 0, 0, 0, 1}; }, "weights.Qf");
  bad("R_singular", [](Request& r) { r.weights.R = Numbers{1, 0}; }, "weights.R");
  bad("R_indefinite", [](Request& r) { r.weights.R = Numbers{1, 3, 3, 1}; }, "weights.R");
  bad("Wu_zero", [](Request& r) { r.weights.Wu = Numbers{0, 0}; }, "weights.Wu");
  bad("Wx_not_psd", [](Request& r) { r.weights.Wx = Numbers{-1, 0, 0}; }, "weights.Wx");
  // Inverted bounds; the start where it cannot be.
  bad("u_bounds_inverted", [](Request& r) { r.bounds.u_min = Numbers{1, 1}; r.bounds.u_max = Numbers{-1, -1}; },
      "bounds.u_min[0]");
  bad("x_bounds_inverted", [](Request& r) { r.bounds.x_min = Numbers{0, 5, 0}; r.bounds.x_max = Numbers{9, 1, 9}; },
      "bounds.x_min");
  bad("start_in_obstacle", [](Request& r) { r.obstacles[0].center = {-1.5, 0.5}; r.obstacles[0].radius = 0.2; },
      "start");
  bad("start_in_margin", [](Request& r) { r.obstacles[0].center = {-1.3, 0.5}; r.obstacle_margin = 0.15; },
      "start");
  bad("start_outside_x_bounds", [](Request& r) { r.bounds.x_min = Numbers{-1, -10, -10}; }, "start[0]");
  bad("terminal_goal_outside_bounds", [](Request& r) {
        r.terminal_equality = true;
        r.bounds.x_max = Numbers{0, 10, 10};
        r.goal = {5, 1, 0};
      }, "goal[0]");
  // Valid-looking but impossible: the goal is 50 m away, the car drives at most 0.6 m/s for
  // 14 s and terminal_equality demands reaching it.
  cases.push_back({"terminal_unreachable",
                   [](Request& r) {
                     r.terminal_equality = true;
                     r.goal = {48.5, 1.0, 0.0};
                     r.obstacles.clear();
                   },
                   Status::kInfeasible, "", true, true});
  return cases;
}

class Malformed : public ::testing::TestWithParam<Case> {};

TEST_P(Malformed, GetsItsStatusAndAMessageNamingTheField) {
  const Case& c = GetParam();
  Request r = PaperRequest();
  c.mutate(r);
  if (c.on_the_wire) {
    const std::string id = service->attacker->Send(r);
    const auto until = Clock::now() + milliseconds(20000);
    std::optional<PlanSpy::Seen> reply;
    while (!reply && Clock::now() < until) {
      for (const auto& s : service->spy->seen())
        if (s.client_id == "attacker" && s.request_id == id) reply = s;
      std::this_thread::sleep_for(milliseconds(20));
    }
    ASSERT_TRUE(reply.has_value()) << "the server sent no reply";
    EXPECT_EQ(reply->status, c.status) << reply->message;
    EXPECT_NE(reply->message.find("; "), std::string::npos) << "no fix in: " << reply->message;
    return;
  }
  const dds::PlanMessage m = Ask(r);
  EXPECT_EQ(m.plan.status, c.status) << "message: " << m.plan.message.substr(0, 300);
  EXPECT_FALSE(m.plan.message.empty()) << "a refusal must say why";
  if (!c.message_prefix.empty()) {
    EXPECT_EQ(m.plan.message.rfind(c.message_prefix, 0), 0u)
        << "message should start with '" << c.message_prefix << "': " << m.plan.message.substr(0, 300);
  }
  if (c.says_fix) {
    EXPECT_NE(m.plan.message.find("; "), std::string::npos) << "no fix in: " << m.plan.message.substr(0, 300);
  }
  EXPECT_EQ(m.client_id, "attacker");
  EXPECT_LE(m.plan.message.size(), kMaxMessageLength) << "unbounded message: " << m.plan.message.substr(0, 300);
  EXPECT_TRUE(std::isfinite(m.plan.cost)) << "a reply's cost is never NaN or infinite";
  EXPECT_EQ(m.plan.nominal.states.size(), 0) << "a refused request carries no trajectory";
  if (m.plan.status == Status::kInvalidRequest) {
    EXPECT_TRUE(m.request.model.empty() && m.request.start.empty() && m.request.horizon == 0)
        << "an invalid request is not echoed in its reply (bounded reply size)";
  }
}

// A request of 32 MiB of numbers (a sample far beyond anything valid): refused with
// invalid_request, a small reply (the request is not echoed), and the server keeps serving.
TEST(Hostile, HugeRequestIsRefusedWithASmallReplyAndTheServerKeepsServing) {
  Request r = PaperRequest();
  r.start.assign(std::size_t{4} << 20, 0.5);
  const dds::PlanMessage m = Ask(r);
  EXPECT_EQ(m.plan.status, Status::kInvalidRequest) << m.plan.message.substr(0, 300);
  EXPECT_EQ(m.plan.message.rfind("start", 0), 0u) << m.plan.message.substr(0, 300);
  EXPECT_LT(m.plan.message.size(), 1000u);
  EXPECT_TRUE(m.request.start.empty()) << "the reply carries no copy of the request";
  const dds::PlanMessage good = Ask(PaperRequest());
  EXPECT_EQ(good.plan.status, Status::kOk) << good.plan.message;
  EXPECT_EQ(good.request.horizon, PaperRequest().horizon) << "a solved request is echoed (replanning)";
}

// An infeasible plan carries the last iterate (states, controls) but no gains; the client
// library must still deliver it (it used to reject it, so the caller saw a timeout).
TEST(Hostile, NonOkPlanWithTrajectoryReachesTheClientLibrary) {
  Request r = PaperRequest();
  r.terminal_equality = true;
  r.goal = {48.5, 1.0, 0.0};
  r.obstacles.clear();
  const dds::PlanMessage m = Ask(r);
  EXPECT_EQ(m.plan.status, Status::kInfeasible) << m.plan.message;
}

INSTANTIATE_TEST_SUITE_P(Hostile, Malformed, ::testing::ValuesIn(Cases()),
                         [](const auto& test) { return test.param.name; });

TEST(Hostile, ValidEdgeValuesAreServed) {
  // Legal extremes must not be refused: -inf / +inf state bounds mean "no bound".
  Request r = PaperRequest();
  r.bounds.x_min = Numbers{-kInf, -kInf, -kInf};
  r.bounds.x_max = Numbers{kInf, kInf, kInf};
  r.obstacles.clear();
  const dds::PlanMessage m = Ask(r);
  EXPECT_EQ(CheckPlan(r, m), "");
}

TEST(Hostile, ReusedRequestIdWithOtherContentIsRefusedAndTheFirstAnswerKept) {
  const Request a = PaperRequest();
  const dds::PlanMessage first = Ask(a, "reused-1");
  ASSERT_EQ(CheckPlan(a, first), "");
  Request b = a;
  b.goal = {-0.4, 1.1, 0.0};
  // The attacker's client keeps the first reply per id: read the conflict off the spy.
  service->attacker->Send(b, "reused-1");
  const auto until = Clock::now() + milliseconds(10000);
  bool refused = false;
  while (!refused && Clock::now() < until) {
    for (const auto& s : service->spy->seen()) {
      if (s.client_id == "attacker" && s.request_id == "reused-1" && s.status == Status::kInvalidRequest) {
        refused = true;
        EXPECT_EQ(s.message.rfind("request_id: 'reused-1' was already used", 0), 0u) << s.message;
      }
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  EXPECT_TRUE(refused) << "no invalid_request for the reused id";
  // The original content under the same id is a retry: the same plan (same plan id) again.
  auto ok_copies = [] {
    std::set<std::string> ids;
    int n = 0;
    for (const auto& s : service->spy->seen()) {
      if (s.request_id == "reused-1" && s.status == Status::kOk) {
        ids.insert(s.plan_id);
        ++n;
      }
    }
    return std::pair{n, ids};
  };
  service->attacker->Send(a, "reused-1");
  const auto until2 = Clock::now() + milliseconds(10000);
  while (ok_copies().first < 2 && Clock::now() < until2) std::this_thread::sleep_for(milliseconds(20));
  const auto [copies, ids] = ok_copies();
  EXPECT_EQ(copies, 2) << "the retry was not answered";
  EXPECT_EQ(ids, std::set<std::string>{first.plan.plan_id}) << "a retry must not be solved again";
}

// Raw samples the client library cannot write: empty ids.
TEST(Hostile, EmptyIdsAreRefused) {
  const dds::Participant& p = *service->participant;
  dds::Topic<tlqr_idl_PlanRequest> topic(p);
  dds::Writer<tlqr_idl_PlanRequest> writer(p, topic, dds::qos::RequestWriter());
  ASSERT_TRUE(writer.WaitForReaders(1, milliseconds(10000)));
  writer.Write(dds::RequestSample(dds::RequestMessage{"attacker", "", PaperRequest()}).get());
  writer.Write(dds::RequestSample(dds::RequestMessage{"", "no-client", PaperRequest()}).get());
  const auto until = Clock::now() + milliseconds(10000);
  bool empty_request = false, empty_client = false;
  while (!(empty_request && empty_client) && Clock::now() < until) {
    for (const auto& s : service->spy->seen()) {
      const bool refused = s.status == Status::kInvalidRequest && s.message.rfind("client_id, request_id", 0) == 0;
      if (refused && s.client_id == "attacker" && s.request_id.empty()) empty_request = true;
      if (refused && s.client_id.empty() && s.request_id == "no-client") empty_client = true;
    }
    std::this_thread::sleep_for(milliseconds(20));
  }
  EXPECT_TRUE(empty_request);
  EXPECT_TRUE(empty_client);
}

/// Replan events for `client` seen by a reader of tlqr/replan_event while `act` runs and
/// `window` after it.
int EventsFor(const std::string& client, const std::function<void()>& act, milliseconds window) {
  const dds::Participant& p = *service->participant;
  dds::Topic<tlqr_idl_ReplanEvent> topic(p);
  dds::Reader<tlqr_idl_ReplanEvent> reader(p, topic, dds::qos::ReplanEvent());
  EXPECT_TRUE(reader.WaitForWriters(1, milliseconds(5000))) << "the monitor's event writer is not matched";
  act();
  std::this_thread::sleep_for(window);
  int n = 0;
  reader.Take([&](const tlqr_idl_ReplanEvent& e, const dds_sample_info_t&) {
    if (client == e.client_id) ++n;
  });
  return n;
}

TEST(Hostile, TrackingReportsForUnknownPlansAreIgnored) {
  const size_t plans_before = service->spy->seen().size();
  dds::TrackingReport r;
  r.plan_id = "no-such-plan";
  r.revision = 0;
  r.step = 3;
  r.state = Eigen::Vector3d(0, 0, 0);
  r.error = 1e6;
  const int events = EventsFor("attacker", [&] {
    for (int i = 0; i < 20; ++i) {
      r.step = i;
      service->attacker->Report(r);
      std::this_thread::sleep_for(milliseconds(10));
    }
  }, milliseconds(1000));
  EXPECT_EQ(events, 0) << "a report for an unknown plan must not trigger anything";
  int attacker_revisions = 0;
  const auto seen = service->spy->seen();
  for (size_t i = plans_before; i < seen.size(); ++i)
    if (seen[i].client_id == "attacker" && seen[i].revision > 0) ++attacker_revisions;
  EXPECT_EQ(attacker_revisions, 0);
}

TEST(Hostile, TrackingReportsUnderAnotherClientsIdWithAGuessedPlanIdAreIgnored) {
  // Written raw: the client library always stamps its own id.
  const dds::Participant& p = *service->participant;
  dds::Topic<tlqr_idl_TrackingReport> topic(p);
  dds::Writer<tlqr_idl_TrackingReport> writer(p, topic, dds::qos::Tracking());
  ASSERT_TRUE(writer.WaitForReaders(1, milliseconds(10000)));
  const auto latest = service->good->LatestPlan();
  ASSERT_TRUE(latest.has_value());
  dds::TrackingReport r;
  r.client_id = "good";
  r.plan_id = latest->plan.plan_id + "-guess";
  r.revision = 0;
  r.step = 2;
  r.state = Eigen::Vector3d(0, 0, 0);
  r.error = 1e6;
  const int events = EventsFor("good", [&] {
    for (int i = 0; i < 10; ++i) {
      writer.Write(dds::TrackingSample(r).get());
      std::this_thread::sleep_for(milliseconds(20));
    }
  }, milliseconds(1000));
  EXPECT_EQ(events, 0) << "a spoofed report with a wrong plan id must not trigger a replan";
}

TEST(Hostile, SpoofedReportWithTheRightPlanIdFromAnotherParticipantIsIgnored) {
  // Plan ids are not secrets (the spy reads them off tlqr/plan): an attacker in its own DDS
  // participant writes a report under the victim's client id and plan id. The monitor acts
  // only on reports from the participant that requested the plan, so nothing happens; the
  // victim's own report of the same deviation then does trigger a replan (the check is not
  // simply blocking everything).
  const dds::Participant& p = *service->participant;
  client::Client victim(p, client::ClientOptions{"victim"});
  ASSERT_TRUE(victim.WaitForServer(milliseconds(10000)));
  const Request req = PaperRequest();
  const dds::PlanMessage plan = victim.RequestPlan(req);
  ASSERT_EQ(CheckPlan(req, plan), "");
  ASSERT_FALSE(plan.requester.empty()) << "the server records who requested the plan";
  dds::TrackingReport r;
  r.client_id = "victim";
  r.plan_id = plan.plan.plan_id;
  r.revision = 0;
  r.step = 1;
  r.state = Eigen::Vector3d(plan.plan.nominal.states(0, 1), plan.plan.nominal.states(1, 1) - 0.2,
                            plan.plan.nominal.states(2, 1));
  r.error = 0.2 + plan.replan_threshold;
  {
    dds::Participant intruder(service->env.domain_options());
    dds::Topic<tlqr_idl_TrackingReport> topic(intruder);
    dds::Writer<tlqr_idl_TrackingReport> writer(intruder, topic, dds::qos::Tracking());
    ASSERT_TRUE(writer.WaitForReaders(1, milliseconds(10000)));
    for (int i = 0; i < 5; ++i) writer.Write(dds::TrackingSample(r).get());
    ASSERT_TRUE(writer.WaitForAcks(milliseconds(5000))) << "the monitor received the spoofed reports";
    EXPECT_FALSE(victim.WaitRevision(r.plan_id, 0, Clock::now() + milliseconds(2000)))
        << "a report from another participant replanned the victim's plan";
  }
  victim.Report(r);
  const auto next = victim.WaitRevision(r.plan_id, 0, Clock::now() + milliseconds(10000));
  ASSERT_TRUE(next) << "the victim's own report must still trigger a replan";
  EXPECT_EQ(next->client_id, "victim");
  EXPECT_EQ(next->plan.revision, 1);
  EXPECT_EQ(next->requester, plan.requester) << "a revision keeps the requester";
  for (const auto& e : service->attacker->TakeEvents()) EXPECT_NE(e.client_id, "victim") << "event leaked to the attacker";
}

TEST(Hostile, MalformedReportsForOwnPlanNeverBreakTheMonitor) {
  const Request req = PaperRequest();
  const dds::PlanMessage m = Ask(req);
  ASSERT_EQ(CheckPlan(req, m), "");
  dds::TrackingReport r;
  r.plan_id = m.plan.plan_id;
  r.revision = 0;
  r.error = 10;
  // Wrong state dimension, a NaN state, steps outside the plan, a NaN error.
  for (auto [step, state, error] : std::vector<std::tuple<int, Eigen::VectorXd, double>>{
           {2, Eigen::VectorXd::Zero(7), 10.0},
           {3, Eigen::Vector3d(kNaN, 0, 0), 10.0},
           {-5, Eigen::Vector3d(0, 0, 0), 10.0},
           {1000000, Eigen::Vector3d(0, 0, 0), 10.0},
           {4, Eigen::Vector3d(0, 0, 0), kNaN}}) {
    r.step = step;
    r.state = state;
    r.error = error;
    service->attacker->Report(r);
    std::this_thread::sleep_for(milliseconds(100));
  }
  std::this_thread::sleep_for(milliseconds(500));
  // Whatever the monitor made of them, it published no revision with a non-finite state and
  // still replans a sane report.
  for (const auto& e : service->attacker->TakeEvents()) {
    EXPECT_NE(e.kind, dds::ReplanEventKind::kPublished) << "published a replan from a malformed report";
  }
  r.step = 2;
  r.state = Eigen::Vector3d(m.plan.nominal.states(0, 2), m.plan.nominal.states(1, 2) - 0.3,
                            m.plan.nominal.states(2, 2));
  r.error = 0.5;
  service->attacker->Report(r);
  auto next = service->attacker->WaitRevision(m.plan.plan_id, 0, Clock::now() + milliseconds(10000));
  ASSERT_TRUE(next.has_value()) << "the monitor no longer replans";
  EXPECT_EQ(next->plan.status, Status::kOk);
  EXPECT_TRUE(next->plan.nominal.states.allFinite());
}

/// Writes a raw request sample (the suite's raw writer, matched first).
void WriteRaw(const tlqr_idl_PlanRequest& sample) {
  ASSERT_TRUE(service->raw->WaitForReaders(1, milliseconds(10000)));
  service->raw->Write(sample);
}
void WriteRaw(const dds::RequestMessage& m) { WriteRaw(dds::RequestSample(m).get()); }

/// The replies (revision 0) the spy saw for (client, request), waiting up to 20 s for `n`.
std::vector<PlanSpy::Seen> RepliesTo(const std::string& client, const std::string& request, size_t n = 1) {
  const auto until = Clock::now() + milliseconds(20000);
  for (;;) {
    std::vector<PlanSpy::Seen> found;
    for (const auto& s : service->spy->seen())
      if (s.client_id == client && s.request_id == request && s.revision == 0) found.push_back(s);
    if (found.size() >= n || Clock::now() >= until) return found;
    std::this_thread::sleep_for(milliseconds(20));
  }
}

/// The id of the suite's server (from a plan it made).
std::string ServerId() {
  const auto latest = service->good->LatestPlan();
  return latest ? latest->server_id : std::string();
}

// A negative target epoch used to be solved and its reply dropped (fenced as stale) on every
// resend, forever. It is refused, every time, addressed or not.
TEST(Hostile, NegativeTargetEpochIsRefusedEveryTime) {
  const std::string server_id = ServerId();
  ASSERT_FALSE(server_id.empty());
  for (const std::string& target : {std::string(), server_id}) {
    dds::RequestMessage m{"attacker", "negative-epoch-" + std::to_string(target.size()), PaperRequest()};
    m.target_server = target;
    m.target_epoch = -1;
    for (size_t copy = 1; copy <= 2; ++copy) {
      WriteRaw(m);
      const auto replies = RepliesTo(m.client_id, m.request_id, copy);
      ASSERT_EQ(replies.size(), copy) << "no reply to copy " << copy << " (target '" << target << "')";
      EXPECT_EQ(replies.back().status, Status::kInvalidRequest) << replies.back().message;
      EXPECT_EQ(replies.back().message.rfind("target_epoch: must be >= 0, got -1; ", 0), 0u) << replies.back().message;
    }
  }
}

// A request addressed to a server that is not live (mistyped, or one that died) used to get
// no answer from anyone. After one lease the client's owner answers it, saying so.
TEST(Hostile, UnknownTargetIsAnsweredByTheOwner) {
  const std::string server_id = ServerId();
  ASSERT_FALSE(server_id.empty());
  dds::RequestMessage m{"attacker", "unknown-target", PaperRequest()};
  m.target_server = "no-such-server";
  WriteRaw(m);
  const auto first = RepliesTo(m.client_id, m.request_id);
  ASSERT_EQ(first.size(), 1u) << "a request for an unknown target got no reply";
  EXPECT_EQ(first[0].status, Status::kOk) << first[0].message;
  EXPECT_NE(first[0].message.find("target_server 'no-such-server' is not a live server; answered by '" + server_id + "'"),
            std::string::npos) << first[0].message;
  // A resend (same target still unknown) gets the same plan again, not a second solve.
  WriteRaw(m);
  const auto both = RepliesTo(m.client_id, m.request_id, 2);
  ASSERT_EQ(both.size(), 2u) << "the resend got no reply";
  EXPECT_EQ(both[1].plan_id, both[0].plan_id);
  // An invalid request for an unknown target gets the validator's message, then the note.
  dds::RequestMessage bad{"attacker", "unknown-target-invalid", PaperRequest()};
  bad.request.horizon = 0;
  bad.target_server = "no-such-server";
  WriteRaw(bad);
  const auto refused = RepliesTo(bad.client_id, bad.request_id);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_EQ(refused[0].status, Status::kInvalidRequest);
  EXPECT_EQ(refused[0].message.rfind("horizon: is 0; ", 0), 0u) << refused[0].message;
  EXPECT_NE(refused[0].message.find("(target_server 'no-such-server' is not a live server"), std::string::npos)
      << refused[0].message;
}

// Our client library takes the owner's answer to a request it (or a previous life of it)
// addressed to a server that is gone: it does not wait for the dead target, and its next
// request goes to the server that answered.
TEST(Hostile, OurClientGetsTheAnswerForAStaleTarget) {
  client::Client client(*service->participant, client::ClientOptions{"stale-target-client"});
  ASSERT_TRUE(client.WaitForServer(milliseconds(10000)));
  dds::RequestMessage m{"stale-target-client", "stale-1", PaperRequest()};
  m.target_server = "a-server-that-died";
  WriteRaw(m);
  const auto reply = client.WaitReply("stale-1", Clock::now() + milliseconds(20000));
  ASSERT_TRUE(reply.has_value()) << "the client waited for the dead target";
  EXPECT_EQ(CheckPlan(m.request, *reply), "");
  EXPECT_EQ(reply->server_id, ServerId());
  EXPECT_EQ(client.Owner(), ServerId());
  const dds::PlanMessage next = client.RequestPlan(PaperRequest());
  EXPECT_EQ(CheckPlan(PaperRequest(), next), "");
  EXPECT_TRUE(next.plan.message.empty()) << "addressed to a live server: no note (" << next.plan.message << ")";
}

// Two model parameters with one name: the map a request is read into keeps one of them, so
// the sample is refused, naming the key, instead of planning with whichever won.
TEST(Hostile, ModelParameterGivenTwiceIsRefused) {
  dds::RequestMessage m{"attacker", "duplicate-param", PaperRequest()};
  dds::RequestSample sample(m);
  tlqr_idl_PlanRequest s = sample.get();  // points into m and sample
  tlqr_idl_ModelParam params[2] = {{const_cast<char*>("wheelbase"), 0.5}, {const_cast<char*>("wheelbase"), 0.7}};
  s.model_params._buffer = params;
  s.model_params._length = s.model_params._maximum = 2;
  s.model_params._release = false;
  WriteRaw(s);
  const auto replies = RepliesTo(m.client_id, m.request_id);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].status, Status::kInvalidRequest) << replies[0].message;
  EXPECT_EQ(replies[0].message, "model_params.wheelbase: is given twice; give each key once");
}

// Ids and a target longer than their limit (128): refused, the message bounded; the reply
// carries the ids as sent (the client matches on them).
TEST(Hostile, OverlongIdsAreRefused) {
  dds::RequestMessage long_client{std::string(200, 'c'), "long-client", PaperRequest()};
  WriteRaw(long_client);
  auto replies = RepliesTo(long_client.client_id, long_client.request_id);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].status, Status::kInvalidRequest);
  EXPECT_EQ(replies[0].message, "client_id: is 200 characters long; give at most 128 characters");

  dds::RequestMessage long_request{"attacker", std::string(std::size_t{1} << 20, 'r'), PaperRequest()};
  WriteRaw(long_request);
  replies = RepliesTo(long_request.client_id, long_request.request_id);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].message, "request_id: is 1048576 characters long; give at most 128 characters");

  // No server can have such an id: the owner answers at once (no lease to wait for).
  dds::RequestMessage long_target{"attacker", "long-target", PaperRequest()};
  long_target.target_server = std::string(300, 't');
  WriteRaw(long_target);
  replies = RepliesTo(long_target.client_id, long_target.request_id);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].message, "target_server: is 300 characters long; give at most 128 characters");
}

TEST(Hostile, EveryRequestGotExactlyOneReplyAndNoOneElsesPlan) {
  // The spy saw every plan: none for an unknown client, no request id answered twice with
  // different plans (retries of one id share one plan id).
  std::map<std::pair<std::string, std::string>, std::set<std::string>> plans_per_request;
  for (const auto& s : service->spy->seen()) {
    EXPECT_TRUE(s.client_id == "attacker" || s.client_id == "good" || s.client_id == "victim" ||
                s.client_id == "stale-target-client" || s.client_id == std::string(200, 'c') ||
                s.client_id.empty())
        << "plan for an unknown client '" << s.client_id << "'";
    if (s.revision == 0 && s.status == Status::kOk) plans_per_request[{s.client_id, s.request_id}].insert(s.plan_id);
  }
  for (const auto& [key, ids] : plans_per_request)
    EXPECT_EQ(ids.size(), 1u) << key.first << "/" << key.second << " was solved " << ids.size() << " times";
  EXPECT_GT(plans_per_request.size(), 5u);
}

}  // namespace
}  // namespace tlqr::reliability

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  tlqr::reliability::service = new tlqr::reliability::Service;
  ::testing::AddGlobalTestEnvironment(tlqr::reliability::service);  // gtest owns it
  return RUN_ALL_TESTS();
}
