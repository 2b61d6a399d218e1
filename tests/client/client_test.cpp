// The client library's own rules (client/client.hpp), against a fake server in this process:
// resend interval capped at about a second, reply bookkeeping bounded (oldest forgotten
// first), tlqr_client's --discovery-timeout-ms, and the fencing of stale answers. Every test
// on DDS (loopback) has domains of its own, chosen by the harness (dds_domain.hpp).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <functional>
#include <cstdio>
#include <map>
#include <mutex>
#include <thread>

#include "tlqr/client/client.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/protocol/membership.hpp"
#include "tlqr/dds/topics.hpp"
#include "dds_domain.hpp"
#include "tlqr/scenarios/scenarios.hpp"
#include "time_scale.hpp"

namespace tlqr::client {
namespace {

using namespace std::chrono_literals;

TEST(NewId, IdsNameThisHostAndProcessAndNeverRepeatInAForkedChild) {
  char host[64] = {};
  gethostname(host, sizeof host - 1);
  const std::string mine = std::string(host) + "-" + std::to_string(getpid()) + "-";
  const std::string a = NewId("r-"), b = NewId("r-");
  EXPECT_EQ(a.rfind("r-" + mine, 0), 0u) << a;
  EXPECT_NE(a, b);
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the child's next id, through the pipe
    const std::string id = NewId("r-");
    _exit(write(pipe_fds[1], id.data(), id.size()) == static_cast<ssize_t>(id.size()) ? 0 : 1);
  }
  close(pipe_fds[1]);
  char buf[256] = {};
  const ssize_t n = read(pipe_fds[0], buf, sizeof buf - 1);
  close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_GT(n, 0);
  const std::string child_id(buf, static_cast<size_t>(n));
  EXPECT_EQ(child_id.rfind("r-" + std::string(host) + "-" + std::to_string(child) + "-", 0), 0u)
      << child_id << ": the child's own pid";
  EXPECT_NE(child_id, NewId("r-")) << "the parent's next id";
}

/// Answers a request only when its `answer_on`-th copy arrives; records when copies came.
class FakeServer {
 public:
  FakeServer(const dds::Participant& p, int answer_on)
      : answer_on_(answer_on), request_topic_(p), plan_topic_(p),
        requests_(p, request_topic_, dds::qos::RequestReader()),
        plans_(p, plan_topic_, dds::qos::PlanWriter()), stop_(p) {
    thread_ = std::thread([this, &p] {
      dds::WaitSet ws(p);
      ws.Attach(requests_.read_condition(), 1);
      ws.Attach(stop_.get(), 2);
      while (!stop_.triggered()) {
        ws.Wait(std::chrono::milliseconds(200));
        requests_.Take([this](const tlqr_idl_PlanRequest& s, const dds_sample_info_t&) {
          const dds::RequestMessage m = dds::ToRequestMessage(s);
          std::lock_guard lock(mutex_);
          auto& times = copies_[m.request_id];
          times.push_back(Clock::now());
          if (static_cast<int>(times.size()) == answer_on_) {
            dds::PlanMessage reply;
            reply.client_id = m.client_id;
            reply.request_id = m.request_id;
            reply.plan = Plan::Failure(Status::kBusy, "fake: answered copy " + std::to_string(answer_on_));
            plans_.Write(dds::PlanSample(reply).get());
          }
        });
      }
    });
  }
  ~FakeServer() {
    stop_.Trigger();
    thread_.join();
  }
  std::vector<Clock::time_point> Copies(const std::string& id) {
    std::lock_guard lock(mutex_);
    return copies_[id];
  }

 private:
  int answer_on_;
  dds::Topic<tlqr_idl_PlanRequest> request_topic_;
  dds::Topic<tlqr_idl_Plan> plan_topic_;
  dds::Reader<tlqr_idl_PlanRequest> requests_;
  dds::Writer<tlqr_idl_Plan> plans_;
  dds::GuardCondition stop_;
  std::mutex mutex_;
  std::map<std::string, std::vector<Clock::time_point>> copies_;
  std::thread thread_;
};

TEST(Client, ResendsAreAtMostAboutASecondApartWhateverTheTimeout) {
  const testing::DdsDomain domain;
  dds::Participant p({domain.id(), ""});
  FakeServer server(p, 3);  // a request and its first resend are "lost"
  Client c(p);
  ASSERT_TRUE(c.WaitForServer(10s));
  RequestOptions o;
  o.request_id = "resend-1";
  o.timeout = 60s;  // the old schedule: a resend every timeout / (retries + 1) = 20 s
  o.retries = 2;
  const auto t0 = Clock::now();
  const dds::PlanMessage m = c.RequestPlan(testing::PaperRequest(), o);
  EXPECT_EQ(m.plan.status, Status::kBusy) << m.plan.message;
  EXPECT_EQ(m.plan.message, "fake: answered copy 3");
  const auto copies = server.Copies("resend-1");
  ASSERT_GE(copies.size(), 3u);
  EXPECT_GE(copies[1] - copies[0], 150ms) << "not a resend storm";
  for (size_t i = 1; i < 3; ++i) EXPECT_LT(copies[i] - copies[i - 1], testing::Scaled(3s)) << "resend " << i;
  EXPECT_LT(Clock::now() - t0, testing::Scaled(20s));
}

// A client and a plan writer in one participant: plans written here reach the client as a
// server's would.
class ClientWithPlanWriter : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(writer.WaitForReaders(1, 10s)); }
  testing::DdsDomain domain;  // first: released after the participant is gone
  dds::Participant p{{domain.id(), ""}};
  Client c{p};
  dds::Topic<tlqr_idl_Plan> topic{p};
  dds::Writer<tlqr_idl_Plan> writer{p, topic, dds::qos::PlanWriter()};
};

TEST_F(ClientWithPlanWriter, ReplyBookkeepingIsBoundedAndForgetsTheOldestFirst) {
  // Ids in descending order, so that key order and arrival order disagree.
  const int n = 4096 + 200;
  auto id = [](int i) { return "r-" + std::to_string(100000 - i); };
  for (int i = 0; i < n; ++i) {
    dds::PlanMessage m;
    m.client_id = c.id();
    m.request_id = id(i);
    m.plan = Plan::Failure(Status::kBusy, "bookkeeping");
    writer.Write(dds::PlanSample(m).get());
    if (i % 100 == 99) {
      ASSERT_TRUE(writer.WaitForAcks(10s));
    }
  }
  ASSERT_TRUE(c.WaitReplyCount(id(n - 1), 1, Clock::now() + 30s));
  for (int i = 0; i < 200; ++i) EXPECT_EQ(c.ReplyCount(id(i)), 0) << "oldest " << id(i) << " kept";
  for (int i = n - 200; i < n; ++i) {
    EXPECT_EQ(c.ReplyCount(id(i)), 1) << "recent " << id(i) << " forgotten";
    EXPECT_TRUE(c.WaitReply(id(i), Clock::now()).has_value()) << id(i);
  }
}

// Revisions are kept for the 8 plan ids revised last (client.cpp kMaxFollowed): the plan a
// client follows stays however many other plans are revised; an old plan nobody revises goes.
TEST_F(ClientWithPlanWriter, RevisionsAreKeptForTheRecentlyRevisedPlansOnly) {
  auto write = [&](const std::string& plan_id, int revision) {
    dds::PlanMessage m;
    m.client_id = c.id();
    m.request_id = "req-" + plan_id;
    m.plan = Plan::Failure(Status::kBusy, "revisions");
    m.plan.plan_id = plan_id;
    m.plan.revision = revision;
    writer.Write(dds::PlanSample(m).get());
  };
  write("followed", 1);
  write("old", 1);
  for (int i = 0; i < 40; ++i) {
    write("other-" + std::to_string(i), 1);
    write("followed", i + 2);
  }
  ASSERT_TRUE(writer.WaitForAcks(10s));
  const auto followed = c.WaitRevision("followed", 40, Clock::now() + 10s);
  ASSERT_TRUE(followed.has_value());
  EXPECT_EQ(followed->plan.revision, 41);
  EXPECT_TRUE(c.WaitRevision("other-39", 0, Clock::now() + 5s).has_value()) << "a recent plan is kept";
  EXPECT_FALSE(c.WaitRevision("old", 0, Clock::now()).has_value()) << "41 plans later, the old one is gone";
  EXPECT_FALSE(c.WaitRevision("other-0", 0, Clock::now()).has_value());
  write("reply", 0);
  ASSERT_TRUE(writer.WaitForAcks(10s));
  ASSERT_TRUE(c.WaitReplyCount("req-reply", 1, Clock::now() + 5s));
  EXPECT_TRUE(c.WaitRevision("other-33", 0, Clock::now()).has_value()) << "a reply (revision 0) evicts nothing";
}

TEST(Client, RequestPlanForgetsItsReplyOnceReturned) {
  const testing::DdsDomain domain;
  dds::Participant p({domain.id(), ""});
  FakeServer server(p, 1);
  Client c(p);
  ASSERT_TRUE(c.WaitForServer(10s));
  RequestOptions o;
  o.request_id = "forget-1";
  EXPECT_EQ(c.RequestPlan(testing::PaperRequest(), o).plan.status, Status::kBusy);
  EXPECT_EQ(c.ReplyCount("forget-1"), 0) << "answered entries are not kept";
  // The shared (uncopied) variant: the same reply, not kept either.
  o.request_id = "forget-2";
  const auto shared = c.RequestPlanShared(testing::PaperRequest(), o);
  ASSERT_NE(shared, nullptr);
  EXPECT_EQ(shared->request_id, "forget-2");
  EXPECT_EQ(shared->client_id, c.id());
  EXPECT_EQ(shared->plan.status, Status::kBusy);
  EXPECT_EQ(shared->plan.message, "fake: answered copy 1");
  EXPECT_EQ(c.ReplyCount("forget-2"), 0);
  // Polling first (ClientOptions::busy_wait): a poll that outlasts the reply, and one that
  // ends before it (then the blocking wait gets it). Same reply, nothing kept, none missed.
  for (const auto poll : {std::chrono::microseconds(2s), std::chrono::microseconds(1)}) {
    ClientOptions options;
    options.busy_wait = poll;
    Client polling(p, options);
    // Matched at once (the fake server is in this participant); the rest of the wait is for a
    // server status, which the fake server never publishes.
    ASSERT_TRUE(polling.WaitForServer(2s));
    // A reply that stays (Send + WaitReply keep it): the polls must pick their own.
    const std::string kept = "a-kept-" + std::to_string(poll.count());
    polling.Send(testing::PaperRequest(), kept);
    ASSERT_TRUE(polling.WaitReply(kept, Clock::now() + 10s));
    for (int i = 0; i < 3; ++i) {
      o.request_id = "poll-" + std::to_string(poll.count()) + "-" + std::to_string(i);
      const auto reply = polling.RequestPlanShared(testing::PaperRequest(), o);
      EXPECT_EQ(reply->request_id, o.request_id);
      EXPECT_EQ(reply->client_id, polling.id());
      EXPECT_EQ(reply->plan.message, "fake: answered copy 1");
      EXPECT_EQ(polling.ReplyCount(o.request_id), 0);
    }
  }
}

// Fencing (docs/protocol.md; client.hpp Send()): against fake servers "a" and "b" in this
// process (their statuses, requests and plans written here).
class ClientFencing : public ::testing::Test {
 protected:
  ClientFencing()
      : p_({domain_.id(), ""}), status_topic_(p_), plan_topic_(p_), request_topic_(p_),
        status_(p_, status_topic_, dds::qos::ServerStatus(60s)),
        plans_(p_, plan_topic_, dds::qos::PlanWriter()),
        requests_(p_, request_topic_, dds::qos::RequestReader()) {}

  void Announce(const std::string& id, bool draining = false) {
    dds::ServerStatus s;
    s.server_id = id;
    s.lease_ms = 60000;
    s.workers = 1;
    s.draining = draining;  // draining: out of the live set at once
    status_.Write(dds::ServerStatusSample(s).get());
  }
  /// The next request sample the fake servers get.
  dds::RequestMessage NextRequest() {
    const auto deadline = Clock::now() + 10s;
    std::optional<dds::RequestMessage> got;
    while (!got && Clock::now() < deadline) {
      requests_.Take([&](const tlqr_idl_PlanRequest& s, const dds_sample_info_t&) {
        if (!got) got = dds::ToRequestMessage(s);
      });
      if (!got) std::this_thread::sleep_for(10ms);
    }
    if (!got) throw std::runtime_error("no request arrived");
    return *got;
  }
  void Answer(const std::string& client, const std::string& request, const std::string& plan_id,
              int revision, const std::string& publisher, int epoch) {
    dds::PlanMessage m;
    m.client_id = client;
    m.request_id = request;
    m.plan = Plan::Failure(Status::kInfeasible, "fake plan " + plan_id);
    m.plan.plan_id = plan_id;
    m.plan.revision = revision;
    m.server_id = publisher.empty() ? "old" : publisher;
    m.publisher = publisher;
    m.target_epoch = epoch;
    plans_.Write(dds::PlanSample(m).get());
  }
  static bool WaitFor(const std::function<bool()>& pred) {
    const auto deadline = Clock::now() + 10s;
    while (!pred()) {
      if (Clock::now() > deadline) return false;
      std::this_thread::sleep_for(10ms);
    }
    return true;
  }
  static std::string OwnedByA() {
    for (int i = 0;; ++i) {
      const std::string id = "fence-client-" + std::to_string(i);
      if (dds::RendezvousOwner(id, {"a", "b"}) == "a") return id;
    }
  }

  testing::DdsDomain domain_;  // first: released after the participant is gone
  dds::Participant p_;
  dds::Topic<tlqr_idl_ServerStatus> status_topic_;
  dds::Topic<tlqr_idl_Plan> plan_topic_;
  dds::Topic<tlqr_idl_PlanRequest> request_topic_;
  dds::Writer<tlqr_idl_ServerStatus> status_;
  dds::Writer<tlqr_idl_Plan> plans_;
  dds::Reader<tlqr_idl_PlanRequest> requests_;
};

TEST_F(ClientFencing, AnAnswerOfTheServerARequestLeftIsDiscarded) {
  std::mutex mutex;
  std::vector<std::pair<std::string, int>> stale;  // (plan id, epoch it lost against)
  ClientOptions o;
  o.client_id = OwnedByA();
  o.on_stale = [&](const dds::PlanMessage& m, int current) {
    std::lock_guard lock(mutex);
    stale.emplace_back(m.plan.plan_id, current);
  };
  Client c(p_, o);
  ASSERT_TRUE(plans_.WaitForReaders(1, 10s));
  Announce("a");
  Announce("b");
  ASSERT_TRUE(WaitFor([&] { return c.Owner() == "a"; }));
  const Request r = testing::PaperRequest();
  EXPECT_EQ(c.TargetEpoch("r1"), -1);
  c.Send(r, "r1");
  auto sent = NextRequest();
  EXPECT_EQ(sent.target_server, "a");
  EXPECT_EQ(sent.target_epoch, 0);
  c.Send(r, "r1");  // a resend to the same live server keeps the epoch
  sent = NextRequest();
  EXPECT_EQ(sent.target_server, "a");
  EXPECT_EQ(sent.target_epoch, 0);
  // a leaves the live set (as a cut-off server does when its lease passes): the request
  // goes to b at epoch 1.
  Announce("a", /*draining=*/true);
  ASSERT_TRUE(WaitFor([&] { return c.Owner() == "b"; }));
  c.Send(r, "r1");
  sent = NextRequest();
  EXPECT_EQ(sent.target_server, "b");
  EXPECT_EQ(sent.target_epoch, 1);
  EXPECT_EQ(c.TargetEpoch("r1"), 1);
  // a's answer (solved during the cut) arrives first, then b's: only b's counts.
  Answer(c.id(), "r1", "a-1", 0, "a", 0);
  Answer(c.id(), "r1", "b-1", 0, "b", 1);
  auto reply = c.WaitReply("r1", Clock::now() + 10s);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->plan.plan_id, "b-1");
  EXPECT_EQ(c.ReplyCount("r1"), 1);
  EXPECT_EQ(c.StaleCount(), 1u);
  EXPECT_EQ(c.LatestPlan()->plan.plan_id, "b-1");
  {
    std::lock_guard lock(mutex);
    ASSERT_EQ(stale.size(), 1u);
    EXPECT_EQ(stale[0], std::make_pair(std::string("a-1"), 1));
  }
  // Revisions of a's stale plan are discarded too; b's are followed.
  Answer(c.id(), "r1", "a-1", 1, "a", 0);
  Answer(c.id(), "r1", "b-1", 1, "b", 1);
  ASSERT_TRUE(c.WaitRevision("b-1", 0, Clock::now() + 10s));
  EXPECT_FALSE(c.WaitRevision("a-1", 0, Clock::now()));
  EXPECT_EQ(c.StaleCount(), 2u);
  // A late copy of b's reply (another writer's) does not take the latest back to revision 0.
  Answer(c.id(), "r1", "b-1", 0, "c", 1);
  ASSERT_TRUE(c.WaitReplyCount("r1", 2, Clock::now() + 10s));
  EXPECT_EQ(c.LatestPlan()->plan.revision, 1);
  // Odd epochs: negative counts as 0 (stale here); an unknown request has nothing to lose
  // against; a plan of an older server (no publisher) is not fenced.
  Answer(c.id(), "r1", "a-2", 0, "a", -7);
  Answer(c.id(), "other", "x-1", 0, "a", 99);
  ASSERT_TRUE(c.WaitReplyCount("other", 1, Clock::now() + 10s));
  EXPECT_EQ(c.StaleCount(), 3u);
  Answer(c.id(), "r1", "old-1", 0, "", 0);
  ASSERT_TRUE(c.WaitReplyCount("r1", 3, Clock::now() + 10s));
  EXPECT_EQ(c.StaleCount(), 3u);
  // a comes back: a resend stays with b (which lives) at epoch 1.
  Announce("a");
  ASSERT_TRUE(WaitFor([&] {
    for (const auto& [s, live] : c.Servers()) {
      if (s.server_id == "a" && live) return true;
    }
    return false;
  }));
  c.Send(r, "r1");
  sent = NextRequest();
  EXPECT_EQ(sent.target_server, "b");
  EXPECT_EQ(sent.target_epoch, 1);
}

// tlqr_client's exit status per plan status, the table of docs/plan.md written out (1 is
// the client's own usage or I/O error: no status maps to it).
TEST(ExitCode, FollowsTheDocumentedTable) {
  const std::pair<const char*, int> table[] = {
      {"ok", 0},         {"invalid_request", 2}, {"infeasible", 3},     {"max_iterations", 4},
      {"timeout", 5},    {"busy", 6},            {"internal_error", 7},
  };
  for (const auto& [text, code] : table) {
    const std::optional<Status> status = StatusFromString(text);
    ASSERT_TRUE(status) << text;
    EXPECT_EQ(ExitCode(*status), code) << text;
  }
}

TEST(TlqrClient, DiscoveryTimeoutFailsWithAClearMessageAndExitCode) {
  const std::string req = ::testing::TempDir() + "/tlqr-discovery-req.json";
  {
    FILE* f = std::fopen(req.c_str(), "w");
    ASSERT_TRUE(f);
    std::fputs(R"({"model": "car", "start": [-1.5, 0.5, 0], "goal": [-0.5, 1, 0], "horizon": 20})", f);
    std::fclose(f);
  }
  // No server on this domain (held by this test, so nobody else's either): the command must
  // give up after the discovery timeout, not the request timeout.
  const testing::DdsDomain empty;
  const std::string cmd = std::string(TLQR_CLIENT_EXE) + " plan " + req + " --domain " +
                          std::to_string(empty.id()) +
                          " --timeout-ms 60000 --discovery-timeout-ms 300 -o /dev/null 2>&1";
  const auto t0 = Clock::now();
  FILE* out = popen(cmd.c_str(), "r");
  ASSERT_TRUE(out);
  std::string text;
  char buf[512];
  while (std::fgets(buf, sizeof buf, out)) text += buf;
  const int status = pclose(out);
  ASSERT_TRUE(WIFEXITED(status)) << text;
  EXPECT_EQ(WEXITSTATUS(status), ExitCode(Status::kTimeout)) << text;
  EXPECT_NE(text.find("no tlqr_server found in DDS domain"), std::string::npos) << text;
  EXPECT_NE(text.find("within 300 ms"), std::string::npos) << text;
  EXPECT_LT(Clock::now() - t0, testing::Scaled(30s)) << "gave up only at the request timeout";
}

}  // namespace
}  // namespace tlqr::client
