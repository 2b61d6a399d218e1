// The replanning monitor (server/monitor.hpp, docs/protocol.md "Tracking and replanning"):
// the replan request it builds (remaining horizon, reported start, warm start from the
// current plan's tail), and the monitor itself, driven with tracking reports in a DDS domain
// of its own (tests/support/dds_domain.hpp) with the solver replaced by a queue the test
// answers: a replan is requested exactly when the documented rule says.
#include <gtest/gtest.h>

#include <condition_variable>
#include <deque>
#include <mutex>

#include "dds_domain.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/server/monitor.hpp"

namespace tlqr::server {
namespace {

dds::PlanMessage Current(int start_step) {
  dds::PlanMessage m;
  m.request.model = "car";
  m.request.start = {0, 0, 0};
  m.request.goal = {1, 1, 0};
  m.request.horizon = 6;
  m.request.starts = 5;
  Plan& p = m.plan;
  p.status = Status::kOk;
  p.plan_id = "p";
  p.nx = 3;
  p.nu = 2;
  p.horizon = 6;
  p.start_step = start_step;
  p.nominal.states.resize(3, 7);
  p.nominal.controls.resize(2, 6);
  for (int t = 0; t <= 6; ++t) p.nominal.states.col(t).setConstant(t);
  for (int t = 0; t < 6; ++t) p.nominal.controls.col(t).setConstant(10 + t);
  return m;
}

TEST(ReplanRequest, PlansTheRemainingHorizonFromTheReportedState) {
  const dds::PlanMessage cur = Current(4);  // revision covering steps 4..10
  dds::TrackingReport r{"c", "p", 0, 6, Eigen::Vector3d(9, 8, 7), 1.0};
  const auto req = ReplanRequest(cur, r, std::chrono::milliseconds(500));
  ASSERT_TRUE(req);
  EXPECT_EQ(req->horizon, 4);  // local step 2 of 6
  EXPECT_EQ(req->start, (Numbers{9, 8, 7}));
  EXPECT_EQ(req->goal, cur.request.goal);
  EXPECT_EQ(req->starts, 1);
  EXPECT_EQ(req->deadline_ms, 500);
  ASSERT_TRUE(req->warm_start);
  ASSERT_EQ(req->warm_start->states.size(), 5u);
  EXPECT_EQ(req->warm_start->states[0], (Numbers{9, 8, 7}));
  EXPECT_EQ(req->warm_start->states[1], (Numbers{3, 3, 3}));
  EXPECT_EQ(req->warm_start->states[4], (Numbers{6, 6, 6}));
  ASSERT_EQ(req->warm_start->controls.size(), 4u);
  EXPECT_EQ(req->warm_start->controls[0], (Numbers{12, 12}));
}

TEST(ReplanRequest, NothingToPlanAtTheEndOrBeforeTheStart) {
  const dds::PlanMessage cur = Current(4);
  EXPECT_FALSE(ReplanRequest(cur, {"c", "p", 0, 10, Eigen::Vector3d::Zero(), 1}, std::chrono::milliseconds(1)));
  EXPECT_FALSE(ReplanRequest(cur, {"c", "p", 0, 3, Eigen::Vector3d::Zero(), 1}, std::chrono::milliseconds(1)));
  EXPECT_FALSE(ReplanRequest(cur, {"c", "p", 0, 5, Eigen::Vector2d::Zero(), 1}, std::chrono::milliseconds(1)))
      << "a state of the wrong size";
  EXPECT_TRUE(ReplanRequest(cur, {"c", "p", 0, 9, Eigen::Vector3d::Zero(), 1}, std::chrono::milliseconds(1)));
}

// --- the monitor, driven through tlqr/tracking; its decisions read on tlqr/replan_event ---

using namespace std::chrono_literals;
using dds::ReplanEventKind;

/// An ok plan for `request` (its horizon), as a solver would return it.
Plan SolvedPlan(const Request& request) {
  Plan p;
  p.status = Status::kOk;
  p.model = request.model;
  p.nx = 3;
  p.nu = 2;
  p.horizon = request.horizon;
  p.dt = 0.7;
  p.nominal.states = Eigen::MatrixXd::Zero(3, request.horizon + 1);
  p.nominal.controls = Eigen::MatrixXd::Zero(2, request.horizon);
  p.gains.assign(static_cast<size_t>(request.horizon), Eigen::MatrixXd::Zero(2, 3));
  return p;
}

class Monitor : public ::testing::Test {
 protected:
  static constexpr double kThreshold = 0.25;

  /// The monitor with a wall-clock cool-down and one in plan steps (none by default here).
  void Start(std::chrono::milliseconds cooldown, int cooldown_steps = 0) {
    MonitorConfig config;
    config.cooldown = cooldown;
    config.cooldown_steps = cooldown_steps;
    monitor_ = std::make_unique<ReplanMonitor>(
        participant_, config,
        [this](SolveJob job, WorkerPool::Done done) {
          std::lock_guard lock(mutex_);
          jobs_.push_back({std::move(job), std::move(done)});
          cv_.notify_all();
          return true;
        },
        [] { return std::uint64_t{0}; }, "test-server");
    ASSERT_TRUE(reports_.WaitForReaders(1, 10s));
    ASSERT_TRUE(events_.WaitForWriters(1, 10s));
  }

  void TearDown() override {
    if (monitor_) monitor_->Stop();
  }

  /// Revision 0 of `client`'s plan (6 steps), handed to the monitor as the server does.
  void Follow(const std::string& client, const std::string& plan_id = "") {
    auto m = std::make_shared<dds::PlanMessage>(Current(0));
    m->client_id = client;
    m->request_id = "req-" + (plan_id.empty() ? client : plan_id);
    m->plan.plan_id = plan_id.empty() ? "plan-" + client : plan_id;
    m->replan_threshold = kThreshold;
    monitor_->Follow(m);
  }

  void Report(const std::string& client, int revision, int step, double error,
              const std::string& plan_id = "") {
    const dds::TrackingReport r{client, plan_id.empty() ? "plan-" + client : plan_id, revision, step,
                                Eigen::Vector3d(1, 2, 3), error};
    reports_.Write(dds::TrackingSample(r).get());
  }

  /// The monitor's next decision (fails the test if none comes).
  dds::ReplanEvent NextEvent() {
    const auto deadline = std::chrono::steady_clock::now() + 10s;
    while (pending_.empty() && std::chrono::steady_clock::now() < deadline) {
      waitset_.Wait(1s);
      events_.Take([this](const tlqr_idl_ReplanEvent& s, const dds_sample_info_t&) {
        pending_.push_back(dds::ToReplanEvent(s));
      });
    }
    if (pending_.empty()) {
      ADD_FAILURE() << "no replan event within 10 s";
      return {};
    }
    dds::ReplanEvent e = pending_.front();
    pending_.pop_front();
    return e;
  }

  /// Waits until the monitor has submitted `n` solves in all; returns how many it did.
  size_t WaitForJobs(size_t n) {
    std::unique_lock lock(mutex_);
    cv_.wait_for(lock, 10s, [&] { return jobs_.size() >= n; });
    return jobs_.size();
  }

  /// Answers solve `i` as the solver would: a plan for its request, or `failure`.
  void Answer(size_t i, std::optional<Status> failure = std::nullopt) {
    SolveJob job;
    WorkerPool::Done done;
    {
      std::lock_guard lock(mutex_);
      job = jobs_.at(i).first;
      done = jobs_.at(i).second;
    }
    done(failure ? Plan::Failure(*failure, "test: failed") : SolvedPlan(job.request));
  }

  Request JobRequest(size_t i) {
    std::lock_guard lock(mutex_);
    return jobs_.at(i).first.request;
  }

  testing::DdsDomain domain_;  // first: released after every entity below is gone
  dds::Participant participant_{dds::DomainOptions{domain_.id(), ""}};
  dds::Topic<tlqr_idl_TrackingReport> report_topic_{participant_};
  dds::Writer<tlqr_idl_TrackingReport> reports_{participant_, report_topic_, dds::qos::Tracking()};
  dds::Topic<tlqr_idl_ReplanEvent> event_topic_{participant_};
  dds::Reader<tlqr_idl_ReplanEvent> events_{participant_, event_topic_, dds::qos::ReplanEvent()};
  dds::WaitSet waitset_{participant_};
  std::deque<dds::ReplanEvent> pending_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<std::pair<SolveJob, WorkerPool::Done>> jobs_;
  std::unique_ptr<ReplanMonitor> monitor_;  // last: stopped before the rest goes

  void SetUp() override { waitset_.Attach(events_.read_condition(), 1); }
};

TEST_F(Monitor, ReplansOnlyWhenTheErrorIsStrictlyAboveTheThreshold) {
  Start(0ms);
  Follow("a");
  Report("a", 0, 1, 0.1);
  Report("a", 0, 1, kThreshold);  // equal: no replan
  Report("a", 0, 2, kThreshold + 1e-9);
  // The reports arrive in order: the first event is the third report's.
  const dds::ReplanEvent e = NextEvent();
  EXPECT_EQ(e.kind, ReplanEventKind::kTriggered) << e.reason;
  EXPECT_EQ(e.step, 2);
  EXPECT_DOUBLE_EQ(e.trigger_error, kThreshold + 1e-9);
  EXPECT_DOUBLE_EQ(e.threshold, kThreshold);
  EXPECT_EQ(e.from_revision, 0);
  EXPECT_EQ(e.to_revision, 1);
  ASSERT_EQ(WaitForJobs(1), 1u);
  const Request r = JobRequest(0);
  EXPECT_EQ(r.horizon, 4) << "6 steps from step 0, reported at step 2";
  EXPECT_EQ(r.start, (Numbers{1, 2, 3}));
  Answer(0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kPublished);
  EXPECT_EQ(monitor_->replans(), 1u);
}

TEST_F(Monitor, OneReplanInFlightPerClient) {
  Start(0ms);
  Follow("a");
  Follow("b");
  Report("a", 0, 1, 1.0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kTriggered);
  ASSERT_EQ(WaitForJobs(1), 1u);
  Report("a", 0, 2, 2.0);  // a's replan is not answered yet
  const dds::ReplanEvent skipped = NextEvent();
  EXPECT_EQ(skipped.kind, ReplanEventKind::kSkipped);
  EXPECT_EQ(skipped.reason, "a replan is in flight");
  EXPECT_EQ(skipped.step, 2);
  Report("b", 0, 1, 1.0);  // another client is not held up
  const dds::ReplanEvent other = NextEvent();
  EXPECT_EQ(other.kind, ReplanEventKind::kTriggered);
  EXPECT_EQ(other.client_id, "b");
  ASSERT_EQ(WaitForJobs(2), 2u);
  EXPECT_EQ(JobRequest(1).horizon, 5);

  Answer(0, Status::kTimeout);  // a failed replan ends the flight too
  const dds::ReplanEvent failed = NextEvent();
  EXPECT_EQ(failed.kind, ReplanEventKind::kFailed);
  EXPECT_EQ(failed.status, Status::kTimeout);
  Report("a", 0, 3, 1.0);  // no cool-down configured: a may replan again
  const dds::ReplanEvent again = NextEvent();
  EXPECT_EQ(again.kind, ReplanEventKind::kTriggered) << again.reason;
  EXPECT_EQ(again.step, 3);
  EXPECT_EQ(WaitForJobs(3), 3u);
}

TEST_F(Monitor, HoldsOffForTheCoolDownAfterAReplanPerClient) {
  Start(std::chrono::hours(1));  // never over while the test runs
  Follow("a");
  Follow("b");
  Report("a", 0, 1, 1.0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kTriggered);
  ASSERT_EQ(WaitForJobs(1), 1u);
  Answer(0);
  const dds::ReplanEvent published = NextEvent();
  EXPECT_EQ(published.kind, ReplanEventKind::kPublished);
  EXPECT_EQ(published.to_revision, 1);
  Report("a", 1, 2, 1.0);  // the revision it follows now, still cooling down
  const dds::ReplanEvent skipped = NextEvent();
  EXPECT_EQ(skipped.kind, ReplanEventKind::kSkipped);
  EXPECT_EQ(skipped.reason, "cool-down");
  EXPECT_EQ(skipped.from_revision, 1);
  Report("b", 0, 1, 1.0);  // the cool-down is a's only
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kTriggered);
  EXPECT_EQ(WaitForJobs(2), 2u);
}

TEST_F(Monitor, HoldsOffForTheCoolDownInPlanStepsWhateverTheWallClock) {
  Start(0ms, 2);  // a replan triggered at step s: the reports of steps s and s + 1 are skipped
  Follow("a");
  Report("a", 0, 1, 1.0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kTriggered);
  ASSERT_EQ(WaitForJobs(1), 1u);
  Answer(0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kPublished);
  Report("a", 1, 1, 1.0);  // the new revision at the replan's own step
  Report("a", 1, 2, 1.0);  // the next step: still cooling down, however much time passed
  for (int step : {1, 2}) {
    const dds::ReplanEvent skipped = NextEvent();
    EXPECT_EQ(skipped.kind, ReplanEventKind::kSkipped) << "step " << step;
    EXPECT_EQ(skipped.reason, "cool-down") << "step " << step;
    EXPECT_EQ(skipped.step, step);
  }
  Report("a", 1, 3, 1.0);  // two steps on: replanned again
  const dds::ReplanEvent again = NextEvent();
  EXPECT_EQ(again.kind, ReplanEventKind::kTriggered) << again.reason;
  EXPECT_EQ(again.step, 3);
  ASSERT_EQ(WaitForJobs(2), 2u);
  Answer(1, Status::kTimeout);  // a failed replan starts the cool-down too
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kFailed);
  Report("a", 1, 4, 1.0);
  const dds::ReplanEvent after_failure = NextEvent();
  EXPECT_EQ(after_failure.kind, ReplanEventKind::kSkipped);
  EXPECT_EQ(after_failure.reason, "cool-down");
  Report("a", 1, 5, 1.0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kTriggered);
}

TEST_F(Monitor, IgnoresReportsOfAnOlderRevisionOrAnotherPlan) {
  Start(0ms);
  Follow("a");
  Report("a", 0, 1, 1.0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kTriggered);
  ASSERT_EQ(WaitForJobs(1), 1u);
  Answer(0);
  EXPECT_EQ(NextEvent().kind, ReplanEventKind::kPublished);
  Report("a", 0, 2, 5.0);                // revision 0 was replaced by revision 1
  Report("a", 1, 2, 5.0, "other-plan");  // not the plan followed
  Report("a", 2, 2, 5.0);                // a revision that does not exist
  Report("a", 1, 3, 0.5);                // the plan followed: this one counts
  const dds::ReplanEvent e = NextEvent();
  EXPECT_EQ(e.kind, ReplanEventKind::kTriggered) << e.reason;
  EXPECT_EQ(e.from_revision, 1);
  EXPECT_EQ(e.step, 3);
  EXPECT_DOUBLE_EQ(e.trigger_error, 0.5);
  ASSERT_EQ(WaitForJobs(2), 2u);
  EXPECT_EQ(JobRequest(1).horizon, 3) << "revision 1 covers steps 1..6";
}

TEST_F(Monitor, FollowsThePlanTheClientReportsOnAmongItsLastPlans) {
  // Two requests in flight: the monitor saw plan 1 then plan 2, the client got plan 2 first
  // and follows plan 1, which arrived last.
  Start(0ms);
  Follow("a", "plan-1");
  Follow("a", "plan-2");
  Report("a", 0, 1, 1.0, "plan-1");
  dds::ReplanEvent e = NextEvent();
  EXPECT_EQ(e.kind, ReplanEventKind::kTriggered) << e.reason;
  EXPECT_EQ(e.plan_id, "plan-1");
  ASSERT_EQ(WaitForJobs(1), 1u);
  Answer(0);
  e = NextEvent();
  EXPECT_EQ(e.kind, ReplanEventKind::kPublished) << e.message;
  EXPECT_EQ(e.plan_id, "plan-1");
  EXPECT_EQ(e.to_revision, 1);
  // Revision 0 of plan 1 is replaced now; plan 2 is still one of its plans.
  Report("a", 0, 2, 5.0, "plan-1");
  Report("a", 0, 2, 0.6, "plan-2");
  e = NextEvent();
  EXPECT_EQ(e.kind, ReplanEventKind::kTriggered) << e.reason;
  EXPECT_EQ(e.plan_id, "plan-2");
  EXPECT_DOUBLE_EQ(e.trigger_error, 0.6);
}

TEST_F(Monitor, ForgetsPlansOlderThanTheLastFour) {
  Start(0ms);
  for (int i = 1; i <= 5; ++i) Follow("a", "plan-" + std::to_string(i));
  Report("a", 0, 1, 9.0, "plan-1");  // the fifth plan before the last: forgotten
  Report("a", 0, 1, 0.7, "plan-2");
  const dds::ReplanEvent e = NextEvent();
  EXPECT_EQ(e.kind, ReplanEventKind::kTriggered) << e.reason;
  EXPECT_EQ(e.plan_id, "plan-2");
  EXPECT_DOUBLE_EQ(e.trigger_error, 0.7);
}

}  // namespace
}  // namespace tlqr::server
