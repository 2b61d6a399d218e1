// Idempotency rules (server/request_cache.hpp).
#include <gtest/gtest.h>

#include "tlqr/server/request_cache.hpp"

namespace tlqr::server {
namespace {

std::shared_ptr<const dds::PlanMessage> Reply(const std::string& plan_id) {
  auto m = std::make_shared<dds::PlanMessage>();
  m->plan.plan_id = plan_id;
  return m;
}

using L = RequestCache::Lookup;

TEST(RequestCache, NewThenPendingThenAnsweredWithTheSameReply) {
  RequestCache cache(10, 1 << 20);
  std::shared_ptr<const dds::PlanMessage> r;
  EXPECT_EQ(cache.Begin("c", "1", "req", r), L::kNew);
  EXPECT_EQ(cache.Begin("c", "1", "req", r), L::kPending);
  EXPECT_TRUE(cache.Finish("c", "1", Reply("p1"), true));
  EXPECT_EQ(cache.Begin("c", "1", "req", r), L::kAnswered);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->plan.plan_id, "p1");
}

TEST(RequestCache, SameIdDifferentContentIsAConflict) {
  RequestCache cache(10, 1 << 20);
  std::shared_ptr<const dds::PlanMessage> r;
  EXPECT_EQ(cache.Begin("c", "1", "req", r), L::kNew);
  EXPECT_EQ(cache.Begin("c", "1", "other", r), L::kConflict);
  EXPECT_EQ(cache.Begin("d", "1", "other", r), L::kNew) << "ids are per client";
}

TEST(RequestCache, ASecondReplyIsRefused) {
  RequestCache cache(10, 1 << 20);
  std::shared_ptr<const dds::PlanMessage> r;
  cache.Begin("c", "1", "req", r);
  EXPECT_TRUE(cache.Finish("c", "1", Reply("p1"), true));
  EXPECT_FALSE(cache.Finish("c", "1", Reply("p2"), true));
}

TEST(RequestCache, TransientRepliesAreForgotten) {
  RequestCache cache(10, 1 << 20);
  std::shared_ptr<const dds::PlanMessage> r;
  cache.Begin("c", "1", "req", r);
  EXPECT_TRUE(cache.Finish("c", "1", Reply("busy"), false));
  EXPECT_EQ(cache.Begin("c", "1", "req", r), L::kNew) << "a retry after busy is served anew";
}

TEST(RequestCache, OldestAnsweredEntriesAreEvicted) {
  RequestCache cache(2, 1 << 20);
  std::shared_ptr<const dds::PlanMessage> r;
  for (const char* id : {"1", "2", "3"}) {
    cache.Begin("c", id, "req", r);
    cache.Finish("c", id, Reply(id), true);
  }
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_EQ(cache.Begin("c", "1", "req", r), L::kNew);
  EXPECT_EQ(cache.Begin("c", "3", "req", r), L::kAnswered);
}

// A transient refusal (busy) answers the copies of the request taken before it is written
// and within the hold-off after (sent before the client could read it): one id, one answer.
TEST(RequestCache, CopiesOfARefusedRequestUntilTheHoldoffAreAnsweredByTheRefusal) {
  using namespace std::chrono_literals;
  RequestCache cache(10, 1 << 20, 250ms);
  const auto t0 = RequestCache::Clock::time_point{} + 1h;
  std::shared_ptr<const dds::PlanMessage> r;
  ASSERT_EQ(cache.Begin("c", "1", "req", r, 0, t0), L::kNew);
  EXPECT_TRUE(cache.Refuse("c", "1", 0, "busy-1"));
  // Not written yet (e.g. the writer is stalled): however long, copies are absorbed.
  EXPECT_EQ(cache.Begin("c", "1", "req", r, 0, t0 + 10s), L::kRefused) << "a resend queued before the busy";
  cache.RefusalWritten("c", "1", "other-plan", t0 + 10s);  // not this refusal: no effect
  EXPECT_EQ(cache.Begin("c", "1", "req", r, 0, t0 + 20s), L::kRefused);
  cache.RefusalWritten("c", "1", "busy-1", t0 + 20s);
  EXPECT_EQ(cache.Begin("c", "1", "req", r, 0, t0 + 20s + 249ms), L::kRefused);
  EXPECT_EQ(cache.Begin("c", "1", "req", r, 0, t0 + 20s + 250ms), L::kNew) << "a retry after the hold-off: anew";
  EXPECT_EQ(cache.Begin("c", "1", "req", r, 0, t0 + 20s + 251ms), L::kPending);
}

TEST(RequestCache, ARefusedRequestReaddressedOrChangedIsServedAnew) {
  using namespace std::chrono_literals;
  RequestCache cache(10, 1 << 20, 250ms);
  const auto t0 = RequestCache::Clock::time_point{} + 1h;
  std::shared_ptr<const dds::PlanMessage> r;
  cache.Begin("c", "1", "req", r, 0, t0);
  ASSERT_TRUE(cache.Refuse("c", "1", 0, "busy-1"));
  cache.RefusalWritten("c", "1", "busy-1", t0);
  // At a higher target epoch the client has moved it: the busy (epoch 0) is fenced off there.
  EXPECT_EQ(cache.Begin("c", "1", "req", r, 1, t0 + 1ms), L::kNew);
  ASSERT_TRUE(cache.Refuse("c", "1", 1, "busy-2"));
  cache.RefusalWritten("c", "1", "busy-2", t0 + 2ms);
  EXPECT_EQ(cache.Begin("c", "1", "req", r, 0, t0 + 3ms), L::kRefused) << "a lower epoch's copy";
  EXPECT_EQ(cache.Begin("c", "1", "other", r, 1, t0 + 4ms), L::kNew) << "other content: as after any refusal";
  EXPECT_TRUE(cache.Finish("c", "1", Reply("p1"), true));
  EXPECT_FALSE(cache.Refuse("c", "1", 1, "busy-3")) << "answered: no refusal after the answer";
  EXPECT_EQ(cache.Begin("c", "1", "other", r, 1, t0 + 6ms), L::kAnswered);
}

TEST(RequestCache, ExpiredRefusalsAreForgotten) {
  using namespace std::chrono_literals;
  RequestCache cache(10, 1 << 20, 250ms);
  const auto t0 = RequestCache::Clock::time_point{} + 1h;
  std::shared_ptr<const dds::PlanMessage> r;
  for (const char* id : {"1", "2", "3"}) {
    cache.Begin("c", id, "req", r, 0, t0);
    cache.Refuse("c", id, 0, id);
    cache.RefusalWritten("c", id, id, t0);
  }
  EXPECT_EQ(cache.size(), 3u);
  EXPECT_EQ(cache.Begin("d", "1", "req", r, 0, t0 + 1s), L::kNew);
  EXPECT_EQ(cache.size(), 1u) << "only d/1 is left";
}

}  // namespace
}  // namespace tlqr::server
