// What every server keeps of every client's plans (server/plan_store.hpp, issues 3 and 8).
#include "plan_store.hpp"

#include <gtest/gtest.h>

namespace tlqr::server {
namespace {

using Clock = PlanStore::Clock;
using std::chrono::milliseconds;

dds::PlanMessage P(const std::string& client, const std::string& request, const std::string& plan_id,
                   int revision, const std::string& server) {
  dds::PlanMessage m;
  m.client_id = client;
  m.request_id = request;
  m.plan.plan_id = plan_id;
  m.plan.revision = revision;
  m.server_id = server;
  m.plan.status = Status::kOk;
  return m;
}

TEST(PlanStore, KeepsTheReplyAndTheLatestRevision) {
  PlanStore store;
  const auto t = Clock::now();
  store.Add(P("c", "r1", "a-1", 0, "a"), t);
  store.Add(P("c", "r1", "a-1", 1, "a"), t);
  store.Add(P("c", "r1", "a-1", 2, "b"), t);  // b replanned after a died
  ASSERT_TRUE(store.Reply("c", "r1"));
  EXPECT_EQ(store.Reply("c", "r1")->plan.revision, 0);
  EXPECT_EQ(store.Reply("c", "r1")->server_id, "a");
  EXPECT_EQ(store.Latest("c")->plan.revision, 2);
  EXPECT_EQ(store.LatestServer("c"), "b");
  store.Add(P("c", "r1", "a-1", 1, "a"), t);  // a late copy of an older revision
  EXPECT_EQ(store.Latest("c")->plan.revision, 2);
  EXPECT_FALSE(store.Reply("c", "r2"));
  EXPECT_FALSE(store.Reply("other", "r1"));
  EXPECT_EQ(store.LatestServer("other"), "");
}

TEST(PlanStore, TheFirstReplyToARequestStays) {
  PlanStore store;
  const auto t = Clock::now();
  store.Add(P("c", "r1", "a-1", 0, "a"), t);
  store.Add(P("c", "r1", "b-7", 0, "b"), t);
  EXPECT_EQ(store.Reply("c", "r1")->plan.plan_id, "a-1");
  EXPECT_EQ(store.Latest("c")->plan.plan_id, "b-7");  // but the latest sample is the newest plan
}

TEST(PlanStore, TransientRefusalsAreNoAnswerAndFailuresNoLatestPlan) {
  PlanStore store;
  const auto t = Clock::now();
  store.Add(P("c", "r0", "a-1", 0, "a"), t);
  auto busy = P("c", "r1", "b-1", 0, "b");
  busy.plan.status = Status::kBusy;
  store.Add(busy, t);
  auto infeasible = P("c", "r2", "b-2", 0, "b");
  infeasible.plan.status = Status::kInfeasible;
  store.Add(infeasible, t);
  EXPECT_FALSE(store.Reply("c", "r1"));  // a retry must be solved, not told `busy` again
  ASSERT_TRUE(store.Reply("c", "r2"));   // a definitive answer stays the answer
  EXPECT_EQ(store.Reply("c", "r2")->plan.status, Status::kInfeasible);
  EXPECT_EQ(store.LatestServer("c"), "a");  // the plan the client can follow is still a's
}

TEST(PlanStore, RepliesPerClientAreBounded) {
  PlanStore store(2);
  const auto t = Clock::now();
  for (int i = 0; i < 5; ++i) store.Add(P("c", "r" + std::to_string(i), "p" + std::to_string(i), 0, "a"), t);
  EXPECT_FALSE(store.Reply("c", "r2"));
  EXPECT_TRUE(store.Reply("c", "r3"));
  EXPECT_TRUE(store.Reply("c", "r4"));
}

TEST(PlanStore, SweepForgetsIdleClients) {
  PlanStore store;
  const auto t0 = Clock::now();
  store.Add(P("old", "r", "p", 0, "a"), t0);
  store.Add(P("busy", "r", "q", 0, "a"), t0);
  store.Touch("busy", t0 + milliseconds(900));
  const auto dropped = store.Sweep(t0 + milliseconds(1000), milliseconds(1000));
  EXPECT_EQ(dropped, std::vector<std::string>{"old"});
  EXPECT_FALSE(store.Latest("old"));
  EXPECT_TRUE(store.Latest("busy"));
  EXPECT_EQ(store.size(), 1u);
}

TEST(PlanStore, OrphansAreTheClientsOfGoneServers) {
  PlanStore store;
  const auto t = Clock::now();
  store.Add(P("c1", "r", "a-1", 0, "a"), t);
  store.Add(P("c2", "r", "b-1", 0, "b"), t);
  store.Add(P("c3", "r", "a-2", 0, "a"), t);
  store.Add(P("c3", "r", "a-2", 1, "b"), t);  // b took c3 over already
  const auto orphans = store.Orphans([](const std::string& s) { return s == "a"; });
  ASSERT_EQ(orphans.size(), 1u);
  EXPECT_EQ(orphans[0]->client_id, "c1");
}

}  // namespace
}  // namespace tlqr::server
