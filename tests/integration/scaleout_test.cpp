// Scale-out on loopback (docs/protocol.md): several tlqr_server processes in one DDS domain route
// each client to one owner (rendezvous hash over the live set, sticky while the owner
// lives), take over a killed server's clients (pending requests, retries, replanning), and
// answer every request exactly once. Each test has a DDS domain of its own (dds_domain.hpp);
// every server is stopped at the end.
#include <gtest/gtest.h>

#include <csignal>
#include <map>
#include <memory>

#include "tlqr/protocol/membership.hpp"
#include "tlqr/harness/live_servers.hpp"
#include "service_fixture.hpp"

namespace tlqr::testing {
namespace {

using client::Clock;
using std::chrono::milliseconds;
using std::chrono::seconds;

class ScaleOut : public ::testing::Test {
 protected:
  void SetUp() override { unsetenv("CYCLONEDDS_URI"); }
  void TearDown() override {
    clients_.clear();
    if (HasFailure()) {
      for (auto& [id, s] : servers_) {
        if (s) std::cerr << "---- server " << id << " ----\n" << s->Log();
      }
    }
  }

  /// Starts server `id` on the test's domain.
  void Start(const std::string& id, std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{TLQR_SERVER_EXE, "--domain", std::to_string(domain_), "--server-id", id,
                                  "--workers", "1", "--lease-ms", "1500", "--status-period-ms", "250"};
    if (std::find(extra.begin(), extra.end(), "--log-level") == extra.end()) {
      argv.insert(argv.end(), {"--log-level", "debug"});
    }
    argv.insert(argv.end(), extra.begin(), extra.end());
    servers_[id] = std::make_unique<Process>(argv, TestTmp(id + ".log"));
    if (!participant_) participant_ = std::make_unique<dds::Participant>(dds::DomainOptions{domain_, ""});
  }
  void Kill(const std::string& id) { servers_.at(id).reset(); }  // SIGKILL, reaped

  client::Client& NewClient(const std::string& id) {
    clients_.push_back(std::make_unique<client::Client>(*participant_, client::ClientOptions{id}));
    return *clients_.back();
  }

  /// Waits until a client sees exactly `ids` live.
  bool WaitLive(client::Client& c, std::vector<std::string> ids, milliseconds timeout = milliseconds(20000)) {
    return testing::WaitLive(c, std::move(ids), Scaled(timeout));
  }

  static Request Small(double gx, double gy, int horizon = 10) {
    return testing::SmallUnicycleRequest(gx, gy, horizon);
  }

  /// Waits until `server`'s status says it holds the plans of at least `n` clients (it has
  /// read them from the plan topic: the precondition of a takeover).
  bool WaitHeld(client::Client& c, const std::string& server, int n) {
    const auto deadline = Clock::now() + Scaled(seconds(20));
    while (Clock::now() < deadline) {
      for (const auto& [s, live] : c.Servers()) {
        if (live && s.server_id == server && s.clients >= n) return true;
      }
      std::this_thread::sleep_for(milliseconds(20));
    }
    return false;
  }

  /// A client id whose rendezvous owner over `servers` is `want`.
  static std::string ClientOwnedBy(const std::string& want, const std::vector<std::string>& servers,
                                   const std::string& prefix) {
    for (int i = 0;; ++i) {
      const std::string id = prefix + std::to_string(i);
      if (dds::RendezvousOwner(id, servers) == want) return id;
    }
  }

  /// The servers' published counters once they stopped changing for two status periods.
  std::map<std::string, dds::ServerStatus> Settled(client::Client& c) {
    std::map<std::string, dds::ServerStatus> last;
    for (int stable = 0, i = 0; stable < 3 && i < 100; ++i) {
      std::this_thread::sleep_for(milliseconds(250));
      std::map<std::string, dds::ServerStatus> now;
      for (const auto& [s, ok] : c.Servers()) {
        if (ok) now[s.server_id] = s;
      }
      bool same = now.size() == last.size();
      for (const auto& [id, s] : now) {
        same = same && last.count(id) && last[id].replies_total == s.replies_total &&
               last[id].solves_total == s.solves_total;
      }
      stable = same ? stable + 1 : 0;
      last = std::move(now);
    }
    return last;
  }

  DdsDomain dds_domain_;  // the test's own (dds_domain.hpp); released after the servers
  const int domain_ = dds_domain_.id();
  std::map<std::string, std::unique_ptr<Process>> servers_;
  std::unique_ptr<dds::Participant> participant_;
  std::vector<std::unique_ptr<client::Client>> clients_;
};

TEST_F(ScaleOut, EachRequestIsAnsweredOnceByItsOwner) {
  const std::vector<std::string> ids{"s1", "s2", "s3"};
  for (const auto& id : ids) Start(id);
  client::Client& probe = NewClient("probe");
  ASSERT_TRUE(WaitLive(probe, ids));
  constexpr int kClients = 12;
  std::vector<client::Client*> cs;
  for (int i = 0; i < kClients; ++i) cs.push_back(&NewClient("c" + std::to_string(i)));
  std::vector<std::string> request_ids(kClients);
  std::map<std::string, int> per_server;
  for (int i = 0; i < kClients; ++i) {
    ASSERT_TRUE(cs[i]->WaitForServer(seconds(10)));
    ASSERT_TRUE(WaitLive(*cs[i], ids));
    EXPECT_EQ(cs[i]->Owner(), dds::RendezvousOwner(cs[i]->id(), ids));
    request_ids[i] = cs[i]->Send(Small(1.0 + 0.1 * i, 0.5));
  }
  for (int i = 0; i < kClients; ++i) {
    auto reply = cs[i]->WaitReply(request_ids[i], Clock::now() + seconds(30));
    ASSERT_TRUE(reply) << cs[i]->id();
    EXPECT_EQ(reply->plan.status, Status::kOk) << reply->plan.message;
    EXPECT_EQ(reply->server_id, dds::RendezvousOwner(cs[i]->id(), ids));
    ++per_server[reply->server_id];
  }
  // Every server answered exactly its share: the published counters add up to one reply and
  // one solve per request, and every server left the others' requests alone.
  const auto status = Settled(probe);
  ASSERT_EQ(status.size(), 3u);
  std::uint64_t replies = 0, solves = 0, ignored = 0;
  for (const auto& [id, s] : status) {
    replies += s.replies_total;
    solves += s.solves_total;
    ignored += s.ignored_total;
    EXPECT_EQ(s.replies_total, static_cast<std::uint64_t>(per_server[id])) << id;
  }
  EXPECT_EQ(replies, static_cast<std::uint64_t>(kClients));
  EXPECT_EQ(solves, static_cast<std::uint64_t>(kClients));
  EXPECT_EQ(ignored, static_cast<std::uint64_t>(2 * kClients));
  for (int i = 0; i < kClients; ++i) EXPECT_EQ(cs[i]->ReplyCount(request_ids[i]), 1);
}

TEST_F(ScaleOut, AKilledServersClientsMoveToTheOthers) {
  const std::vector<std::string> ids{"a", "b"};
  for (const auto& id : ids) Start(id);
  client::Client& c = NewClient(ClientOwnedBy("a", ids, "victim-"));
  ASSERT_TRUE(c.WaitForServer(seconds(10)));
  ASSERT_TRUE(WaitLive(c, ids));
  const auto first = c.RequestPlan(Small(1, 1));
  ASSERT_EQ(first.plan.status, Status::kOk) << first.plan.message;
  EXPECT_EQ(first.server_id, "a");
  Kill("a");
  // A new request goes to b as soon as a has left the live set (within the lease).
  const auto t0 = Clock::now();
  const auto second = c.RequestPlan(Small(2, 1), {"", milliseconds(15000), 2});
  const double took_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  ASSERT_EQ(second.plan.status, Status::kOk) << second.plan.message;
  EXPECT_EQ(second.server_id, "b");
  // A failure bound, not a measurement (the figure is printed below): it scales with
  // TLQR_TEST_TIME_SCALE on a slow machine.
  EXPECT_LT(took_ms, (1500 + 5000) * TimeScale()) << "lease 1.5 s + solve";
  std::cout << "takeover: reply from b " << took_ms << " ms after a was killed\n";
}

TEST_F(ScaleOut, ARetryToTheNewOwnerGetsTheReplyThatExists) {
  const std::vector<std::string> ids{"a", "b"};
  for (const auto& id : ids) Start(id);
  client::Client& c = NewClient(ClientOwnedBy("a", ids, "retry-"));
  ASSERT_TRUE(c.WaitForServer(seconds(10)));
  ASSERT_TRUE(WaitLive(c, ids));
  const auto first = c.RequestPlan(Small(1, 1), {"req-1", milliseconds(15000), 2});
  ASSERT_EQ(first.plan.status, Status::kOk);
  ASSERT_EQ(first.server_id, "a");
  ASSERT_TRUE(WaitHeld(c, "b", 1));
  const auto before = Settled(c);
  ASSERT_EQ(before.count("b"), 1u);
  Kill("a");
  ASSERT_TRUE(WaitLive(c, {"b"}, milliseconds(10000)));
  EXPECT_EQ(c.Owner(), "b");
  c.Send(Small(1, 1), "req-1");  // the same request again, now to b (target epoch 1)
  // b's answer to it (its takeover republishes a's plan too; a copy at epoch 0 that reaches
  // the client after it moved the request is discarded: the same plan, fenced).
  auto again = c.WaitReply("req-1", Clock::now() + seconds(10));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->plan.plan_id, first.plan.plan_id);
  const auto after = Settled(c);
  // b answered with a's plan, without solving.
  EXPECT_EQ(after.at("b").solves_total, before.at("b").solves_total);
  auto latest = c.LatestPlan();
  ASSERT_TRUE(latest);
  EXPECT_EQ(latest->plan.plan_id, first.plan.plan_id);
  EXPECT_EQ(latest->plan.cost, first.plan.cost);
}

TEST_F(ScaleOut, TheNewOwnerReplansAKilledServersClient) {
  const std::vector<std::string> ids{"a", "b"};
  for (const auto& id : ids) Start(id, {"--replan-cooldown-ms", "0"});
  client::Client& c = NewClient(ClientOwnedBy("a", ids, "tracked-"));
  ASSERT_TRUE(c.WaitForServer(seconds(10)));
  ASSERT_TRUE(WaitLive(c, ids));
  const auto plan = c.RequestPlan(Small(1, 1, 10));
  ASSERT_EQ(plan.plan.status, Status::kOk);
  ASSERT_EQ(plan.server_id, "a");
  ASSERT_TRUE(WaitHeld(c, "b", 1));
  Kill("a");
  ASSERT_TRUE(WaitLive(c, {"b"}, milliseconds(10000)));
  // A report far off the plan at step 2: b (which holds a's plan from the topic) replans.
  Eigen::VectorXd x = plan.plan.nominal.states.col(2);
  x(0) += 0.5;
  // b may hear of a's death a little after the client: the robot reports every step, so
  // the report is repeated until b, now the owner, replans.
  std::optional<dds::PlanMessage> next;
  for (int i = 0; i < 40 && !next; ++i) {
    c.Report({"", plan.plan.plan_id, 0, 2, x, 0.5});
    next = c.WaitRevision(plan.plan.plan_id, 0, Clock::now() + milliseconds(250));
  }
  ASSERT_TRUE(next) << "no replan from b";
  EXPECT_EQ(next->server_id, "b");
  EXPECT_EQ(next->plan.revision, 1);
  EXPECT_EQ(next->plan.start_step, 2);
  EXPECT_NEAR((next->plan.nominal.states.col(0) - x).norm(), 0, 1e-9);
}

TEST_F(ScaleOut, AJoiningServerDoesNotTakeClientsMidPlan) {
  Start("a");
  client::Client& c = NewClient(ClientOwnedBy("n", {"a", "n"}, "sticky-"));
  ASSERT_TRUE(c.WaitForServer(seconds(10)));
  ASSERT_TRUE(WaitLive(c, {"a"}));
  const auto first = c.RequestPlan(Small(1, 1));
  ASSERT_EQ(first.server_id, "a");
  Start("n");
  ASSERT_TRUE(WaitLive(c, {"a", "n"}));
  // The hash now says n, but the client is on a plan of a, which lives: it stays.
  EXPECT_EQ(c.Owner(), "a");
  const auto second = c.RequestPlan(Small(2, 1));
  EXPECT_EQ(second.server_id, "a");
  // A new client owned by n goes to n.
  client::Client& fresh = NewClient(ClientOwnedBy("n", {"a", "n"}, "fresh-"));
  ASSERT_TRUE(fresh.WaitForServer(seconds(10)));
  ASSERT_TRUE(WaitLive(fresh, {"a", "n"}));
  EXPECT_EQ(fresh.RequestPlan(Small(1, 2)).server_id, "n");
}

// The fencing hole (docs/protocol.md, fencing): a server frozen (SIGSTOP) while it solves a
// request outlives its lease; the client re-addresses the request to the other server and
// accepts that plan; when the frozen server resumes it finishes its own solve. Its plan must
// not reach the client as a second answer, must not become anybody's latest plan, and must
// not be what a takeover republishes.
TEST_F(ScaleOut, AFrozenServersLateReplyIsFencedOff) {
  const std::vector<std::string> ids{"a", "b"};
  for (const auto& id : ids) Start(id);
  const std::string client_id = ClientOwnedBy("a", ids, "fenced-");
  client::Client& c = NewClient(client_id);
  ASSERT_TRUE(c.WaitForServer(seconds(10)));
  ASSERT_TRUE(WaitLive(c, ids));
  // A solve long enough to freeze a in the middle of it: Ipopt, K = 1000 (cold solve times in
  // docs/benchmarks.md).
  Request slow = testing::PaperRequest();
  slow.horizon = 1000;
  slow.dt = 14.0 / 1000;
  slow.solver = "ipopt";
  slow.initial_guess = "zero";
  slow.deadline_ms = 30000;
  const std::string rid = c.Send(slow, "slow-1");
  ASSERT_TRUE(c.WaitForRequestAcks(milliseconds(5000)));  // a (and b) hold the request
  servers_.at("a")->Signal(SIGSTOP);
  bool resumed = false;
  struct Resume {  // never leave a frozen on a failed assertion (its SIGKILL reaps it anyway)
    Process* p;
    bool* done;
    ~Resume() { if (!*done) p->Signal(SIGCONT); }
  } resume{servers_.at("a").get(), &resumed};
  // a's lease passes; the client sends the request again, same id, to b, and takes b's plan.
  auto reply = c.WaitReplyOrTakeover(slow, rid, Clock::now() + seconds(30));
  ASSERT_TRUE(reply) << "no reply from b";
  ASSERT_EQ(reply->plan.status, Status::kOk) << reply->plan.message;
  ASSERT_EQ(reply->server_id, "b");
  servers_.at("a")->Signal(SIGCONT);
  resumed = true;
  ASSERT_TRUE(WaitLive(c, ids));
  // a finishes its solve (its solve counter says so), then everything settles.
  const auto deadline = Clock::now() + seconds(30);
  bool solved = false;
  while (!solved && Clock::now() < deadline) {
    for (const auto& [s, live] : c.Servers()) solved = solved || (live && s.server_id == "a" && s.solves_total >= 1);
    std::this_thread::sleep_for(milliseconds(50));
  }
  ASSERT_TRUE(solved) << "a never finished its solve";
  Settled(c);
  // The client got one answer to the request: b's.
  EXPECT_EQ(c.ReplyCount(rid), 1);
  ASSERT_TRUE(c.LatestPlan());
  EXPECT_EQ(c.LatestPlan()->plan.plan_id, reply->plan.plan_id);
  // The monitors follow b's plan, not a's: a report far off b's plan is replanned by b.
  Eigen::VectorXd x = reply->plan.nominal.states.col(2);
  x(0) += 0.5;
  std::optional<dds::PlanMessage> next;
  for (int i = 0; i < 20 && !next; ++i) {
    c.Report({"", reply->plan.plan_id, 0, 2, x, 0.5});
    next = c.WaitRevision(reply->plan.plan_id, 0, Clock::now() + milliseconds(500));
  }
  ASSERT_TRUE(next) << "no monitor replans b's plan (do they follow a's stale one?)";
  EXPECT_EQ(next->server_id, "b");
  EXPECT_EQ(c.LatestPlan()->plan.plan_id, reply->plan.plan_id);
  // What the plan topic holds for the client (every writer's latest, as a late joiner gets
  // it) comes down to b's plan.
  {
    dds::Participant late_participant(dds::DomainOptions{domain_, ""});
    client::Client late(late_participant, client::ClientOptions{client_id});
    auto latest = late.WaitLatestPlan(Clock::now() + seconds(10));
    std::this_thread::sleep_for(milliseconds(1000));  // every writer's copy
    latest = late.LatestPlan();
    ASSERT_TRUE(latest);
    EXPECT_EQ(latest->plan.plan_id, reply->plan.plan_id) << "a late joiner follows a's stale plan";
  }
  // b leaves: a takes the client over and republishes the latest plan it holds, which must
  // be b's, not its own stale one.
  Kill("b");
  ASSERT_TRUE(WaitLive(c, {"a"}, milliseconds(10000)));
  std::this_thread::sleep_for(milliseconds(1500));  // a's takeover pass
  {
    dds::Participant late_participant(dds::DomainOptions{domain_, ""});
    client::Client late(late_participant, client::ClientOptions{client_id});
    auto latest = late.WaitLatestPlan(Clock::now() + seconds(10));
    std::this_thread::sleep_for(milliseconds(500));
    latest = late.LatestPlan();
    ASSERT_TRUE(latest) << "a holds no plan for the client";
    EXPECT_EQ(latest->plan.plan_id, reply->plan.plan_id) << "a republished its stale plan";
    EXPECT_EQ(latest->plan.revision, next->plan.revision);
  }
}

}  // namespace
}  // namespace tlqr::testing
