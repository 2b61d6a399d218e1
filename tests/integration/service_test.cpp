// Multi-process tests of tlqr_server + tlqr_client over DDS. Each test has its own DDS domain
// (chosen by the harness: dds_domain.hpp) and its own server, stopped when the test ends.
#include <atomic>
#include <nlohmann/json.hpp>

#include <fstream>
#include <future>
#include <set>
#include <thread>

#include "service_fixture.hpp"

namespace tlqr::testing {
namespace {

using namespace std::chrono_literals;
using client::Clock;

const char* kPaperJson =
    R"({"model": "car", "start": [-1.5, 0.5, 0.0], "goal": [-0.5, 1.0, 0.0], "horizon": 20, "dt": 0.7,)"
    // The search stops by convergence, not by time: the server's plan and the offline one
    // compare whatever the load (docs/request.md "The search").
    R"( "search_ms": 60000})";

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<double> Flat(const nlohmann::json& j) {
  std::vector<double> out;
  if (j.is_number()) return {j.get<double>()};
  for (const auto& x : j) {
    auto sub = Flat(x);
    out.insert(out.end(), sub.begin(), sub.end());
  }
  return out;
}

TEST_F(Service, PlanOverDdsEqualsOfflineSolve) {
  StartServer({"--workers", "2"});
  const std::string req = WriteFile(TestTmp("paper.json"), kPaperJson);
  const std::string offline = TestTmp("offline.json"), online = TestTmp("online.json");
  ASSERT_EQ(RunProgram({TLQR_CLIENT_EXE, "solve", req, "-o", offline}, TestTmp("solve.log")), 0);
  ASSERT_EQ(RunProgram(ClientArgs({"plan", req, "-o", online, "--timeout-ms", "60000"}), TestTmp("plan.log")), 0)
      << ReadText(TestTmp("plan.log"));
  const auto a = ReadJson(offline), b = ReadJson(online);
  EXPECT_EQ(b["status"], "ok");
  EXPECT_NEAR(a["cost"].get<double>(), b["cost"].get<double>(), 1e-9);
  for (const char* key : {"states", "controls", "gains"}) {
    const auto x = Flat(a[key]), y = Flat(b[key]);
    ASSERT_EQ(x.size(), y.size()) << key;
    for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], y[i], 1e-9) << key << "[" << i << "]";
  }
}

TEST_F(Service, TwentyClientsTimesTenRequestsEachAnsweredOnceWithItsOwnPlan) {
  StartServer({"--workers", "2", "--queue-capacity", "256"});
  constexpr int kClients = 20, kRequests = 10;
  std::vector<client::Client*> clients;
  for (int c = 0; c < kClients; ++c) clients.push_back(&NewClient());
  std::vector<std::vector<std::string>> ids(kClients);
  std::vector<std::thread> senders;
  for (int c = 0; c < kClients; ++c) {
    senders.emplace_back([&, c] {
      for (int k = 0; k < kRequests; ++k) ids[c].push_back(clients[c]->Send(Small(1.0 + 0.05 * c, 0.05 * k)));
    });
  }
  for (auto& t : senders) t.join();
  const auto deadline = Clock::now() + 180s;
  for (int c = 0; c < kClients; ++c) {
    for (int k = 0; k < kRequests; ++k) {
      const auto reply = clients[c]->WaitReply(ids[c][k], deadline);
      ASSERT_TRUE(reply) << "client " << c << " request " << k << " unanswered";
      EXPECT_EQ(reply->plan.status, Status::kOk) << reply->plan.message;
      EXPECT_EQ(reply->client_id, clients[c]->id());
      EXPECT_EQ(reply->request_id, ids[c][k]);
      EXPECT_EQ(reply->request.goal, (Numbers{1.0 + 0.05 * c, 0.05 * k, 0})) << "someone else's plan";
      EXPECT_NEAR((reply->plan.nominal.states.col(reply->plan.horizon) - Eigen::Vector3d(1.0 + 0.05 * c, 0.05 * k, 0)).norm(), 0, 0.2);
    }
  }
  std::this_thread::sleep_for(300ms);  // a duplicate reply would have arrived by now
  std::set<std::string> plan_ids;
  for (int c = 0; c < kClients; ++c) {
    for (const auto& id : ids[c]) {
      EXPECT_EQ(clients[c]->ReplyCount(id), 1) << id;
      plan_ids.insert(clients[c]->WaitReply(id, Clock::now())->plan.plan_id);
    }
  }
  EXPECT_EQ(plan_ids.size(), static_cast<size_t>(kClients * kRequests));
}

TEST_F(Service, SharedReadersHandEachClientOnlyItsOwnPlansAndEvents) {
  StartServer({"--workers", "2", "--queue-capacity", "256"});
  // Eight clients sharing the participant's readers, beside one with readers of its own.
  constexpr int kShared = 8, kRequests = 3;
  std::vector<client::Client*> shared;
  // Shared, not on the stack: the clients outlive this body (the fixture drops them).
  auto seen = std::make_shared<std::vector<std::atomic<int>>>(kShared);
  auto foreign = std::make_shared<std::atomic<int>>(0);
  for (int c = 0; c < kShared; ++c) {
    client::ClientOptions o{"shared-" + std::to_string(c)};
    o.shared_readers = true;
    o.on_plan = [seen, foreign, c](const std::shared_ptr<const dds::PlanMessage>& m) {
      if (m->client_id != "shared-" + std::to_string(c)) ++*foreign;
      ++(*seen)[c];
    };
    shared.push_back(&NewClient(o));
  }
  client::Client& own = NewClient("own-readers");
  ASSERT_TRUE(shared[0]->WaitForServer(20s));
  std::vector<std::vector<std::string>> ids(kShared);
  for (int c = 0; c < kShared; ++c) {
    for (int k = 0; k < kRequests; ++k) ids[c].push_back(shared[c]->Send(Small(1.0 + 0.05 * c, 0.05 * k)));
  }
  const std::string own_id = own.Send(Small(0.5, 0.5));
  const auto deadline = Clock::now() + 120s;
  for (int c = 0; c < kShared; ++c) {
    for (int k = 0; k < kRequests; ++k) {
      const auto reply = shared[c]->WaitReply(ids[c][k], deadline);
      ASSERT_TRUE(reply) << "shared client " << c << " request " << k << " unanswered";
      EXPECT_EQ(reply->client_id, shared[c]->id());
      EXPECT_EQ(reply->request.goal, (Numbers{1.0 + 0.05 * c, 0.05 * k, 0})) << "someone else's plan";
    }
  }
  const auto own_reply = own.WaitReply(own_id, deadline);
  ASSERT_TRUE(own_reply);
  EXPECT_EQ(own_reply->request.goal, (Numbers{0.5, 0.5, 0}));
  // A replan of shared client 0: its revision and events reach it, and no other client.
  const auto first = *shared[0]->LatestPlan();  // the plan the monitor follows for it
  Eigen::VectorXd x = first.plan.nominal.states.col(2);
  x(0) += 0.5;
  shared[0]->Report({"", first.plan.plan_id, first.plan.revision, 2, x, 0.5});
  const auto revision = shared[0]->WaitRevision(first.plan.plan_id, 0, Clock::now() + 30s);
  ASSERT_TRUE(revision) << "no replan reached the shared client";
  EXPECT_EQ(revision->plan.start_step, 2);
  std::this_thread::sleep_for(300ms);  // a misdelivered or duplicate plan would be here by now
  EXPECT_FALSE(shared[0]->TakeEvents().empty()) << "the monitor's events did not reach it";
  for (int c = 1; c < kShared; ++c) EXPECT_TRUE(shared[c]->TakeEvents().empty()) << c;
  EXPECT_TRUE(own.TakeEvents().empty());
  EXPECT_EQ(foreign->load(), 0);
  EXPECT_EQ((*seen)[0].load(), kRequests + 1) << "its replies and the revision, once each";
  for (int c = 1; c < kShared; ++c) EXPECT_EQ((*seen)[c].load(), kRequests) << c;
}

TEST_F(Service, DisturbanceTriggersReplanFromTheReportedStateAndStep) {
  StartServer({"--workers", "2"});
  const std::string req = WriteFile(TestTmp("paper.json"), kPaperJson);
  const std::string trace = TestTmp("trace.json");
  ASSERT_EQ(RunProgram(ClientArgs({"run", req, "--eps", "0.02", "--seed", "3", "--disturb-step", "8",
                                   "--disturb", "0.3,-0.2,0.2", "--trace", trace, "--timeout-ms", "60000"}),
                       TestTmp("run.log")),
            0);
  const auto t = ReadJson(trace);
  ASSERT_GE(t["summary"]["replans"].get<int>(), 1) << t["events"].dump();
  const auto& rev1 = t["revisions"][1];
  EXPECT_EQ(rev1["revision"], 1);
  EXPECT_EQ(rev1["start_step"], 9) << "the step right after the disturbance";
  EXPECT_GT(rev1["trigger_error"].get<double>(), 0.25);
  const auto executed9 = Flat(t["steps"][9]["executed"]), start = Flat(rev1["start"]);
  for (size_t i = 0; i < start.size(); ++i) EXPECT_NEAR(start[i], executed9[i], 1e-12) << i;
  for (int s = 9; s <= 20; ++s) EXPECT_GE(t["steps"][s]["revision"].get<int>(), 1) << s;
  EXPECT_NEAR(t["steps"][9]["error"].get<double>(), 0.0, 1e-12);
  EXPECT_LT(t["steps"][20]["error"].get<double>(), 0.25) << "tracking continued on the new plan";
  bool triggered = false, published = false;
  for (const auto& e : t["events"]) {
    triggered |= e["kind"] == "triggered" && e["step"] == 9;
    published |= e["kind"] == "published" && e["to_revision"] == 1;
  }
  EXPECT_TRUE(triggered && published) << t["events"].dump();
}

TEST_F(Service, MahalanobisMetricReplansOnASmallDeviationOutsideThePredictedTube) {
  // Noise eps = 0.01: the Lemma 1 tube is a few centimetres wide, so a 0.1 m push is far
  // outside it (d^2 >> chi2(3, 0.99) = 11.34) but below the Euclidean default 0.25.
  StartServer({"--workers", "2"});
  const char* kTube =
      R"({"model": "car", "start": [-1.5, 0.5, 0.0], "goal": [-0.5, 1.0, 0.0], "horizon": 20,
          "dt": 0.7, "noise_eps": 0.01, "replan_metric": "mahalanobis", "replan_threshold": 0.99})";
  const std::string tube = WriteFile(TestTmp("tube.json"), kTube);
  const std::string euclid = WriteFile(TestTmp("euclid.json"), kPaperJson);
  const std::vector<std::string> common = {"--eps", "0.0", "--seed", "5", "--disturb-step", "8",
                                           "--disturb", "0.1,0.1,0.0", "--step-ms", "20",
                                           "--timeout-ms", "60000"};
  auto run = [&](const std::string& req, const std::string& name) {
    std::vector<std::string> args = {"run", req, "--trace", TestTmp(name + ".json")};
    args.insert(args.end(), common.begin(), common.end());
    EXPECT_EQ(RunProgram(ClientArgs(args), TestTmp(name + ".log")), 0);
    return ReadJson(TestTmp(name + ".json"));
  };
  const auto m = run(tube, "mahalanobis");
  ASSERT_GE(m["summary"]["replans"].get<int>(), 1) << m["events"].dump();
  EXPECT_GT(m["revisions"][1]["trigger_error"].get<double>(), 11.34) << "d^2, not metres";
  const auto e = run(euclid, "euclidean");
  EXPECT_EQ(e["summary"]["replans"].get<int>(), 0) << "0.14 m is below the Euclidean 0.25";
}

TEST_F(Service, BadRequestsGetInvalidRequestWhileGoodOnesAreServed) {
  StartServer({"--workers", "2"});
  client::Client& c = NewClient();
  Request zero = Small(1, 1), boat = Small(1, 1), short_start = Small(1, 1);
  zero.horizon = 0;
  boat.model = "boat";
  short_start.start = {0, 0};
  const std::vector<std::pair<Request, std::string>> bad{{zero, "horizon"}, {boat, "model"}, {short_start, "start"}};
  std::vector<std::string> bad_ids, good_ids;
  for (int round = 0; round < 3; ++round) {
    for (const auto& b : bad) bad_ids.push_back(c.Send(b.first));
    good_ids.push_back(c.Send(Small(1 + 0.1 * round, 0.5)));
  }
  const auto deadline = Clock::now() + 60s;
  for (size_t i = 0; i < bad_ids.size(); ++i) {
    const auto r = c.WaitReply(bad_ids[i], deadline);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->plan.status, Status::kInvalidRequest);
    EXPECT_NE(r->plan.message.find(bad[i % 3].second), std::string::npos) << r->plan.message;
  }
  for (const auto& id : good_ids) {
    const auto r = c.WaitReply(id, deadline);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->plan.status, Status::kOk) << r->plan.message;
  }
}

TEST_F(Service, FullQueueAnswersBusyAtOnce) {
  StartServer({"--workers", "1", "--queue-capacity", "1"});
  client::Client& c = NewClient();
  Request slow = Paper();
  slow.horizon = 300;
  slow.dt = 0.05;
  std::vector<std::string> ids;
  const auto sent = Clock::now();
  for (int i = 0; i < 8; ++i) {
    slow.goal[1] = 1.0 + 0.01 * i;
    ids.push_back(c.Send(slow));
  }
  int busy = 0, ok = 0;
  for (const auto& id : ids) {
    const auto r = c.WaitReply(id, Clock::now() + 120s);
    ASSERT_TRUE(r) << id;
    if (r->plan.status == Status::kBusy) {
      ++busy;
      EXPECT_NE(r->plan.message.find("busy"), std::string::npos);
      EXPECT_EQ(c.ReplyCount(id), 1);
    } else {
      EXPECT_EQ(r->plan.status, Status::kOk) << r->plan.message;
      ++ok;
    }
  }
  EXPECT_GE(busy, 5) << "one solving, one queued, the rest refused";
  EXPECT_GE(ok, 1);
  EXPECT_LT(Clock::now() - sent, 120s);
}

TEST_F(Service, SigtermUnderLoadAnswersEverythingInFlightAndExitsZero) {
  StartServer({"--workers", "2", "--queue-capacity", "64"});
  client::Client& c = NewClient();
  std::vector<std::string> ids;
  for (int i = 0; i < 16; ++i) ids.push_back(c.Send(Small(1 + 0.02 * i, 0.4, 40)));
  ASSERT_TRUE(c.WaitForRequestAcks(10s)) << "the server holds every request";
  server_->Signal(SIGTERM);
  int ok = 0;
  for (const auto& id : ids) {
    const auto r = c.WaitReply(id, Clock::now() + 120s);
    ASSERT_TRUE(r) << "request " << id << " left unanswered at shutdown";
    EXPECT_TRUE(r->plan.status == Status::kOk || r->plan.status == Status::kBusy) << r->plan.message;
    ok += r->plan.ok();
  }
  EXPECT_GE(ok, 1);
  const auto status = server_->Wait(60s);
  ASSERT_TRUE(status) << "server did not exit after SIGTERM";
  EXPECT_EQ(*status, 0);
  for (const auto& id : ids) EXPECT_EQ(c.ReplyCount(id), 1) << id;
}

TEST_F(Service, RetriedRequestIdGetsTheSamePlanWithoutASecondSolve) {
  StartServer({"--workers", "2"});
  client::Client& c = NewClient();
  const Request req = Small(1.2, 0.3);
  const std::string id = c.Send(req, "retry-1");
  const auto first = c.WaitReply(id, Clock::now() + 60s);
  ASSERT_TRUE(first);
  ASSERT_EQ(first->plan.status, Status::kOk);
  c.Send(req, "retry-1");  // the retry
  ASSERT_TRUE(c.WaitReplyCount(id, 2, Clock::now() + 30s));
  const auto again = c.LatestPlan();
  ASSERT_TRUE(again);
  EXPECT_EQ(again->plan.plan_id, first->plan.plan_id);
  EXPECT_EQ(again->plan.nominal.states, first->plan.nominal.states);
  EXPECT_EQ(again->plan.gains.back(), first->plan.gains.back());
  // The next new request is the server's second solve: the retry did not solve.
  const auto next = c.WaitReply(c.Send(Small(1.3, 0.3)), Clock::now() + 60s);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->solves_total, first->solves_total + 1);
  // The same id for a different request is refused, and does not disturb the cached reply.
  Request other = req;
  other.goal[0] = 2.0;
  c.Send(other, "retry-1");
  ASSERT_TRUE(c.WaitReplyCount(id, 3, Clock::now() + 30s));
  const auto conflict = c.LatestPlan();
  EXPECT_EQ(conflict->plan.status, Status::kInvalidRequest);
  EXPECT_NE(conflict->plan.message.find("request_id"), std::string::npos) << conflict->plan.message;
  c.Send(req, "retry-1");
  ASSERT_TRUE(c.WaitReplyCount(id, 4, Clock::now() + 30s));
  EXPECT_EQ(c.LatestPlan()->plan.plan_id, first->plan.plan_id);
}

TEST_F(Service, LateJoiningClientGetsItsLatestPlan) {
  StartServer({"--workers", "1"});
  std::string plan_id;
  {
    client::Client& early = NewClient("late-joiner");
    const auto r = early.RequestPlan(Small(1, 1));
    ASSERT_EQ(r.plan.status, Status::kOk) << r.plan.message;
    plan_id = r.plan.plan_id;
  }
  clients_.clear();
  client::Client& late = NewClient("late-joiner");
  const auto latest = late.WaitLatestPlan(Clock::now() + 20s);
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->plan.plan_id, plan_id);
}

TEST_F(Service, StandaloneMonitorProcessReplans) {
  StartServer({"--workers", "1", "--no-monitor"});
  Process monitor({TLQR_SERVER_EXE, "--monitor-only", "--domain", std::to_string(domain_), "--workers", "1"},
                  TestTmp("monitor.log"));
  const std::string req = WriteFile(TestTmp("paper.json"), kPaperJson);
  const std::string trace = TestTmp("trace.json");
  // The monitor is up (its entities exist) before the client starts; the client's first
  // report waits for the monitor's report reader to match (Client::Report).
  ASSERT_TRUE(WaitForLog(monitor, "domain " + std::to_string(domain_), Scaled(30s))) << monitor.Log();
  ASSERT_EQ(RunProgram(ClientArgs({"run", req, "--eps", "0.0", "--seed", "1", "--disturb-step", "5",
                                   "--disturb", "0.4,0.0,0.0", "--trace", trace}),
                       TestTmp("run.log")),
            0);
  const auto t = ReadJson(trace);
  EXPECT_GE(t["summary"]["replans"].get<int>(), 1) << monitor.Log();
}

TEST_F(Service, KilledWorkerIsReplacedAndItsRequestAnswered) {
  StartServer({"--workers", "1"});
  client::Client& c = NewClient();
  ASSERT_TRUE(c.WaitForServer(Scaled(20s)));
  Request slow = Paper();
  slow.horizon = 400;
  slow.dt = 0.035;
  // Sequenced on events, not on a sleep: the request (resent under its id, as a first write
  // can be lost while the server's reader has not matched this writer yet) is queued at the
  // server, then its worker is killed; a worker that had not taken it yet dies idle and the
  // request goes to the replacement, which is what this test is about as well.
  const std::string id = client::NewId("r-");
  auto reply = std::async(std::launch::async, [&] {
    return c.RequestPlan(slow, {id, std::chrono::duration_cast<std::chrono::milliseconds>(Scaled(120s)), 100});
  });
  ASSERT_TRUE(WaitForLog(*server_, "queued " + c.id() + "/" + id, Scaled(60s))) << server_->Log();
  // The worker is the one child of the server we started.
  std::ifstream children("/proc/" + std::to_string(server_->pid()) + "/task/" +
                         std::to_string(server_->pid()) + "/children");
  pid_t worker = 0;
  ASSERT_TRUE(children >> worker);
  ASSERT_GT(worker, 0);
  ::kill(worker, SIGKILL);
  const auto r = reply.get();
  EXPECT_EQ(r.plan.status, Status::kOk) << r.plan.message;
  const auto after = c.RequestPlan(Small(1, 1));
  EXPECT_EQ(after.plan.status, Status::kOk) << after.plan.message;
}

TEST_F(Service, MonitorIgnoresOlderRevisionsAndHoldsOffDuringCoolDown) {
  StartServer({"--workers", "1", "--replan-cooldown-ms", "30000"});
  client::Client& c = NewClient();
  Request req = Paper();
  req.replan_threshold = 0.3;
  const auto first = c.RequestPlan(req);
  ASSERT_EQ(first.plan.status, Status::kOk) << first.plan.message;
  EXPECT_DOUBLE_EQ(first.replan_threshold, 0.3);
  const std::string& pid = first.plan.plan_id;
  Eigen::VectorXd x = first.plan.nominal.states.col(2);
  x(1) += 0.5;
  c.Report({"", pid, 0, 2, x, 0.1});  // below the threshold: nothing
  c.Report({"", pid, 0, 2, x, 0.5});  // above: revision 1 from step 2
  const auto rev1 = c.WaitReplan(pid, 0, 2, Clock::now() + 30s);
  ASSERT_TRUE(rev1) << "no replan";
  EXPECT_EQ(rev1->plan.revision, 1);
  EXPECT_EQ(rev1->plan.start_step, 2);
  EXPECT_EQ(rev1->plan.horizon, 18);
  EXPECT_EQ(rev1->plan.replan_reason, "tracking_error");
  EXPECT_DOUBLE_EQ(rev1->plan.trigger_error, 0.5);
  EXPECT_LT((rev1->plan.nominal.states.col(0) - x).norm(), 1e-9) << "starts at the reported state";
  c.TakeEvents();
  c.Report({"", pid, 0, 3, x, 0.9});  // about the old revision: ignored
  c.Report({"", pid, 1, 3, x, 0.9});  // current revision, but in the cool-down: skipped
  ASSERT_FALSE(c.WaitReplan(pid, 1, 3, Clock::now() + 5s)) << "no replan during the cool-down";
  bool skipped = false;
  for (const auto& e : c.TakeEvents()) {
    EXPECT_FALSE(e.from_revision == 0 && e.step == 3) << "a report about revision 0 was acted on";
    skipped |= e.kind == dds::ReplanEventKind::kSkipped && e.reason == "cool-down" && e.step == 3;
  }
  EXPECT_TRUE(skipped);
}

// One request id, one answer (docs/protocol.md, retries): copies of a request taken after
// the server refused it (busy) but before the client could have read the refusal (here: sent
// in one burst while the server drains) are answered by that refusal, not refused again each
// with a new plan_id. The hold-off is long in the test so the burst cannot outlast it.
TEST_F(Service, CopiesOfARefusedRequestGetOneAnswer) {
  const std::string config =
      WriteFile(TestTmp("holdoff.toml"), "[server]\ndrain_grace_ms = 600000\nrefusal_holdoff_ms = 600000\n");
  StartServer({"--config", config});
  client::Client& c = NewClient("burst");
  ASSERT_TRUE(c.WaitForServer(std::chrono::seconds(20)));
  server_->Signal(SIGTERM);
  // Draining: the server answers busy from now on (a probe until one says so).
  bool draining = false;
  for (int i = 0; i < 100 && !draining; ++i) {
    auto p = c.RequestPlan(Small(1, 1), {"probe-" + std::to_string(i), std::chrono::milliseconds(15000), 2});
    draining = p.plan.status == Status::kBusy;
  }
  ASSERT_TRUE(draining);
  for (int i = 0; i < 3; ++i) c.Send(Small(2, 1), "req-x");
  // One writer, reliable: req-y is taken after every copy of req-x, and its answer comes
  // after theirs.
  c.Send(Small(3, 1), "req-y");
  auto y = c.WaitReply("req-y", Clock::now() + std::chrono::seconds(20));
  ASSERT_TRUE(y);
  EXPECT_EQ(y->plan.status, Status::kBusy);
  auto x = c.WaitReply("req-x", Clock::now() + std::chrono::seconds(1));
  ASSERT_TRUE(x);
  EXPECT_EQ(x->plan.status, Status::kBusy);
  EXPECT_EQ(c.ReplyCount("req-x"), 1) << "each copy of req-x got its own busy reply";
}

}  // namespace
}  // namespace tlqr::testing
