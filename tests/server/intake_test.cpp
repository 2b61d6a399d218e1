// The server's intake, dispatch and reply parts without DDS (server/intake.hpp,
// dispatch.hpp, reply.hpp): each request gets exactly one reply, through the sink its job
// carries; a request is validated once, and its job carries the validated problem.
#include "tlqr/server/intake.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include "tlqr/scenarios/scenarios.hpp"

namespace tlqr::server {
namespace {

using Clock = std::chrono::steady_clock;

/// Records what it is sent.
struct Recorder : ReplySink {
  std::vector<std::shared_ptr<const dds::PlanMessage>> got;
  std::vector<std::string> what;
  std::mutex mutex;
  void Send(std::shared_ptr<const dds::PlanMessage> reply, const char* w) override {
    std::lock_guard lock(mutex);
    got.push_back(std::move(reply));
    what.emplace_back(w);
  }
};

/// An intake with a fake solver queue: jobs are kept, not solved; `accept` false = full.
struct Rig {
  explicit Rig(std::chrono::milliseconds refusal_holdoff = RequestCache::kDefaultHoldoff)
      : cache{64, 1 << 20, refusal_holdoff} {}
  RequestCache cache;
  PlanStore store;
  Replier replier{{"srv", 0.25}, cache};
  std::vector<std::pair<SolveJob, WorkerPool::Done>> jobs;
  bool accept = true;
  bool draining = false;
  Dispatch dispatch{{"srv",
                     [this](SolveJob j, WorkerPool::Done d) {
                       if (!accept) return false;
                       jobs.emplace_back(std::move(j), std::move(d));
                       return true;
                     },
                     [] { return 7; }},
                    replier, cache, store};
  Intake intake{{0, [this] { return draining; }}, cache, store, replier, dispatch};
  std::shared_ptr<Recorder> now = std::make_shared<Recorder>();
  std::shared_ptr<Recorder> solved = std::make_shared<Recorder>();
  ReplyTo to{now, solved};

  void Submit(const dds::RequestMessage& m) { intake.Submit(std::make_shared<const dds::RequestMessage>(m), to); }
};

dds::RequestMessage Message(const std::string& request_id, Request r = testing::SmallUnicycleRequest(1, 1)) {
  dds::RequestMessage m;
  m.client_id = "client";
  m.request_id = request_id;
  m.request = std::move(r);
  return m;
}

Plan SomePlan() {
  Plan p;
  p.status = Status::kOk;
  p.model = "unicycle";
  p.cost = 1.5;
  return p;
}

TEST(Intake, AnInvalidRequestGetsOneReplyAtOnceAndNoJob) {
  Rig rig;
  Request r = testing::SmallUnicycleRequest(1, 1);
  r.model = "boat";
  rig.Submit(Message("r1", r));
  ASSERT_EQ(rig.now->got.size(), 1u);
  EXPECT_TRUE(rig.solved->got.empty());
  EXPECT_TRUE(rig.jobs.empty());
  const auto& reply = *rig.now->got[0];
  EXPECT_EQ(reply.plan.status, Status::kInvalidRequest);
  EXPECT_EQ(reply.plan.message.rfind("model: unknown model 'boat'", 0), 0u) << reply.plan.message;
  EXPECT_EQ(reply.client_id, "client");
  EXPECT_EQ(reply.request_id, "r1");
  EXPECT_EQ(reply.server_id, "srv");
  EXPECT_EQ(reply.plan.plan_id, "srv-1");
  // The same request again gets the cached answer (same plan id), still no job.
  rig.Submit(Message("r1", r));
  ASSERT_EQ(rig.now->got.size(), 2u);
  EXPECT_EQ(rig.now->got[1]->plan.plan_id, "srv-1");
  EXPECT_TRUE(rig.jobs.empty());
  EXPECT_EQ(rig.intake.requests_total(), 2u);
}

TEST(Intake, EmptyIdsAndWireRefusalsAreRefusedWithTheirMessage) {
  Rig rig;
  rig.Submit(Message(""));
  dds::RequestMessage refused = Message("r2");
  refused.refused = "model_params: 'k' given twice; give each parameter once";
  rig.Submit(refused);
  ASSERT_EQ(rig.now->got.size(), 2u);
  EXPECT_EQ(rig.now->got[0]->plan.status, Status::kInvalidRequest);
  EXPECT_EQ(rig.now->got[0]->plan.message, "client_id, request_id: must not be empty; give every request an id");
  EXPECT_EQ(rig.now->got[1]->plan.message, refused.refused);
  EXPECT_TRUE(rig.jobs.empty());
}

TEST(Intake, AValidRequestTravelsValidatedAndItsReplyGoesToTheSolvedSink) {
  Rig rig;
  const dds::RequestMessage m = Message("r3");
  rig.Submit(m);
  EXPECT_TRUE(rig.now->got.empty());
  ASSERT_EQ(rig.jobs.size(), 1u);
  const SolveJob& job = rig.jobs[0].first;
  ASSERT_TRUE(job.valid) << "the job carries the validated request";
  EXPECT_EQ(job.get().model, "unicycle");
  EXPECT_EQ(job.get().horizon, m.request.horizon);
  EXPECT_GT(job.deadline, Clock::now() - std::chrono::seconds(1));
  // A retry while it is solved: no second job, no reply.
  rig.Submit(m);
  EXPECT_EQ(rig.jobs.size(), 1u);
  EXPECT_TRUE(rig.now->got.empty());
  rig.jobs[0].second(SomePlan());  // the solver thread finishes
  EXPECT_TRUE(rig.now->got.empty());
  ASSERT_EQ(rig.solved->got.size(), 1u);
  const auto& reply = *rig.solved->got[0];
  EXPECT_EQ(reply.plan.status, Status::kOk);
  EXPECT_EQ(reply.request.model, "unicycle") << "a solved reply echoes its request";
  EXPECT_DOUBLE_EQ(reply.replan_threshold, 0.25);
  // Now answered: a retry gets the same reply through the sink for immediate answers.
  rig.Submit(m);
  ASSERT_EQ(rig.now->got.size(), 1u);
  EXPECT_EQ(rig.now->got[0]->plan.plan_id, reply.plan.plan_id);
}

TEST(Intake, OneSinkForEveryReplyIsOneCall) {
  Rig rig;
  auto sink = std::make_shared<Recorder>();
  rig.intake.Submit(std::make_shared<const dds::RequestMessage>(Message("r4")), sink);
  ASSERT_EQ(rig.jobs.size(), 1u);
  rig.jobs[0].second(SomePlan());
  ASSERT_EQ(sink->got.size(), 1u);
  EXPECT_TRUE(rig.now->got.empty() && rig.solved->got.empty());
}

TEST(Intake, AnIdReusedWithOtherContentIsRefusedAndTheFirstStillAnswered) {
  Rig rig;
  rig.Submit(Message("r5"));
  rig.Submit(Message("r5", testing::SmallUnicycleRequest(2, 2)));
  ASSERT_EQ(rig.now->got.size(), 1u);
  EXPECT_EQ(rig.now->got[0]->plan.status, Status::kInvalidRequest);
  EXPECT_EQ(rig.now->got[0]->plan.message,
            "request_id: 'r5' was already used for a different request; use a new request id");
  ASSERT_EQ(rig.jobs.size(), 1u);
  rig.jobs[0].second(SomePlan());
  EXPECT_EQ(rig.solved->got.size(), 1u);
}

TEST(Intake, ACopyOfABusyRequestWithinTheHoldoffGetsNoSecondAnswer) {
  Rig rig;  // the default hold-off, 250 ms: the copy below comes at once
  rig.accept = false;
  rig.Submit(Message("r6"));
  ASSERT_EQ(rig.now->got.size(), 1u);
  EXPECT_EQ(rig.now->got[0]->plan.status, Status::kBusy);
  // The server marks a refusal when its write returned (until then every copy is answered
  // by it); the hold-off runs from there.
  rig.cache.RefusalWritten("client", "r6", rig.now->got[0]->plan.plan_id);
  rig.accept = true;
  rig.Submit(Message("r6"));  // a copy taken within the hold-off: the busy answered it
  EXPECT_TRUE(rig.jobs.empty());
  EXPECT_EQ(rig.now->got.size(), 1u);
  EXPECT_EQ(rig.replier.busy_total(), 1u);
}

TEST(Intake, AFullQueueAndShutdownAnswerBusyAndARetryIsHandledAnew) {
  Rig rig(std::chrono::milliseconds(0));  // no hold-off: a retry is a new request at once
  rig.accept = false;
  rig.Submit(Message("r6"));
  ASSERT_EQ(rig.now->got.size(), 1u);
  EXPECT_EQ(rig.now->got[0]->plan.status, Status::kBusy);
  EXPECT_EQ(rig.now->got[0]->plan.message, "server busy: 7 requests already queued; retry later");
  EXPECT_EQ(rig.replier.busy_total(), 1u);
  rig.cache.RefusalWritten("client", "r6", rig.now->got[0]->plan.plan_id);
  rig.accept = true;
  rig.Submit(Message("r6"));  // busy is not cached past the hold-off
  EXPECT_EQ(rig.jobs.size(), 1u);
  rig.draining = true;
  rig.Submit(Message("r7"));
  ASSERT_EQ(rig.now->got.size(), 2u);
  EXPECT_EQ(rig.now->got[1]->plan.status, Status::kBusy);
  EXPECT_EQ(rig.now->got[1]->plan.message, "server is shutting down; retry (another server may answer)");
}

TEST(Intake, ASolvedReplyForARequestMovedElsewhereIsDropped) {
  Rig rig;
  const dds::RequestMessage m = Message("r8");
  rig.Submit(m);
  ASSERT_EQ(rig.jobs.size(), 1u);
  dds::RequestMessage moved = m;  // the client re-addressed it to another server meanwhile
  moved.target_server = "other";
  moved.target_epoch = 1;
  rig.store.NoteRequest(moved, Clock::now());
  rig.jobs[0].second(SomePlan());
  EXPECT_TRUE(rig.solved->got.empty());
  EXPECT_EQ(rig.dispatch.dropped_total(), 1u);
}

TEST(Replier, ANoteIsAddedAndANonFinitePlanBecomesAnInternalError) {
  RequestCache cache(8, 1 << 20);
  std::vector<std::string> followed;
  Replier replier({"s", 0.5, [] { return std::uint64_t{42}; },
                   [&](const std::shared_ptr<const dds::PlanMessage>& p) { followed.push_back(p->plan.plan_id); }},
                  cache);
  Recorder sink;
  const dds::RequestMessage m = Message("a");
  Plan bad = SomePlan();
  bad.cost = std::numeric_limits<double>::quiet_NaN();
  replier.Reply(m, bad, Keep::kCache, sink, true, -1, "a note");
  ASSERT_EQ(sink.got.size(), 1u);
  EXPECT_EQ(sink.got[0]->plan.status, Status::kInternalError);
  EXPECT_NE(sink.got[0]->plan.message.find("is not finite"), std::string::npos) << sink.got[0]->plan.message;
  EXPECT_NE(sink.got[0]->plan.message.find("(a note)"), std::string::npos) << sink.got[0]->plan.message;
  EXPECT_EQ(sink.got[0]->solves_total, 42u);
  EXPECT_TRUE(sink.got[0]->request.model.empty()) << "no echo for a failure";
  EXPECT_EQ(followed, std::vector<std::string>{"s-1"});
}

TEST(DeferredReplies, KeepsRepliesInOrderUntilFlushed) {
  int wakes = 0;
  DeferredReplies deferred([&] { ++wakes; });
  for (const char* id : {"x", "y", "z"}) {
    auto m = std::make_shared<dds::PlanMessage>();
    m->request_id = id;
    deferred.Send(m, "reply");
  }
  EXPECT_EQ(wakes, 3);
  EXPECT_EQ(deferred.pending(), 3u);
  Recorder to;
  deferred.Flush(to);
  ASSERT_EQ(to.got.size(), 3u);
  EXPECT_EQ(to.got[0]->request_id, "x");
  EXPECT_EQ(to.got[2]->request_id, "z");
  EXPECT_EQ(deferred.pending(), 0u);
  // A sink that fails does not lose the replies after it.
  int calls = 0;
  FunctionSink failing([&](std::shared_ptr<const dds::PlanMessage>, const char*) {
    if (++calls == 1) throw std::runtime_error("write failed");
  });
  deferred.Send(std::make_shared<dds::PlanMessage>(), "reply");
  deferred.Send(std::make_shared<dds::PlanMessage>(), "republish");
  deferred.Flush(failing);
  EXPECT_EQ(calls, 2);
}

}  // namespace
}  // namespace tlqr::server
