#include "monitor.hpp"

#include <spdlog/spdlog.h>

#include <deque>

#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/plan_writers.hpp"
#include "tlqr/types/limits.hpp"
#include "tlqr/protocol/reply_fence.hpp"
#include "tlqr/dds/topics.hpp"
#include "tlqr/replan/replan_rule.hpp"

namespace tlqr::server {

namespace {
using Clock = std::chrono::steady_clock;
constexpr dds_attach_t kPlans = 1, kReports = 2, kStop = 3;

Numbers Column(const Eigen::MatrixXd& m, int c) {
  return Numbers(m.col(c).data(), m.col(c).data() + m.rows());
}
}  // namespace

std::optional<Request> ReplanRequest(const dds::PlanMessage& current,
                                     const dds::TrackingReport& report,
                                     std::chrono::milliseconds deadline) {
  const Plan& p = current.plan;
  const int local = report.step - p.start_step;
  const int remaining = p.horizon - local;
  if (local < 0 || remaining < 1 || report.state.size() != p.nx) return std::nullopt;
  Request r = current.request;
  r.start.assign(report.state.data(), report.state.data() + report.state.size());
  r.horizon = remaining;
  r.starts = 1;
  r.deadline_ms = static_cast<double>(deadline.count());
  WarmStart w;
  w.states.push_back(r.start);
  for (int t = local + 1; t <= p.horizon; ++t) w.states.push_back(Column(p.nominal.states, t));
  for (int t = local; t < p.horizon; ++t) w.controls.push_back(Column(p.nominal.controls, t));
  r.warm_start = std::move(w);
  return r;
}

struct ReplanMonitor::Impl {
  ReplanMonitor& owner;
  MonitorConfig config;
  Submit submit;
  Solves solves;
  std::string server_id;
  Owns owns;
  Published published;
  dds::Topic<tlqr_idl_Plan> plan_topic;
  dds::Topic<tlqr_idl_TrackingReport> report_topic;
  dds::Topic<tlqr_idl_ReplanEvent> event_topic;
  dds::Reader<tlqr_idl_Plan> plans;
  dds::Reader<tlqr_idl_TrackingReport> reports;
  dds::PlanWriters plan_writer;
  dds::Writer<tlqr_idl_ReplanEvent> events;
  dds::GuardCondition stop;
  dds::WaitSet waitset;

  using Shared = std::shared_ptr<const dds::PlanMessage>;
  struct Track {
    Shared current;  // the plan followed (shared with the server's reply: no copy); null
                     // until one passes the fence
    bool in_flight = false;
    Clock::time_point quiet_until{};  // MonitorConfig::cooldown
    std::string quiet_plan;           // MonitorConfig::cooldown_steps: the steps
    int quiet_from_step = 0;          // quiet_from_step .. + cooldown_steps - 1 of quiet_plan
    std::deque<std::pair<std::string, int>> seen;  ///< recent (plan id, revision), newest last
    std::deque<Shared> recent;  ///< the last kRecentPlans plans followed, newest last
    Clock::time_point active = Clock::now();
    bool written = false;  // this monitor's writer holds the client's instance
    dds::ReplyFence fence{kSeenPlans};  // target epochs of the client's recent requests
  };
  static constexpr size_t kSeenPlans = 16;
  // Replies to requests in flight together can reach the client in another order than they
  // reached the monitor: a report on one of the client's last few plans makes it the one
  // followed (docs/protocol.md "Tracking and replanning").
  static constexpr size_t kRecentPlans = 4;

  static void Followed(Track& t, const Shared& plan) {
    t.current = plan;
    t.recent.push_back(plan);
    if (t.recent.size() > kRecentPlans) t.recent.pop_front();
  }

  // The plan of t.recent the report names, if it is the newest revision of its plan seen.
  static Shared Reported(const Track& t, const dds::TrackingReport& r) {
    for (const auto& [id, revision] : t.seen)
      if (id == r.plan_id && revision > r.revision) return nullptr;
    for (const Shared& s : t.recent)
      if (s->plan.plan_id == r.plan_id && s->plan.revision == r.revision) return s;
    return nullptr;
  }
  std::mutex mutex;
  std::map<std::string, Track> tracks;
  std::thread thread;

  Impl(ReplanMonitor& o, const dds::Participant& p, MonitorConfig c, Submit s, Solves n,
       std::string id, Owns w, Published pub)
      : owner(o), config(c), submit(std::move(s)), solves(std::move(n)), server_id(std::move(id)),
        owns(std::move(w)), published(std::move(pub)),
        plan_topic(p), report_topic(p), event_topic(p),
        plans(p, plan_topic, dds::qos::PeerPlanReader().Partitions(dds::PlanReaderPartitions(""))),
        reports(p, report_topic, dds::qos::Tracking()),
        plan_writer(p, plan_topic, dds::qos::PlanWriter(), c.client_partitions, kMaxIdLength),
        events(p, event_topic, dds::qos::ReplanEvent()), stop(p), waitset(p) {
    waitset.Attach(plans.read_condition(), kPlans);
    waitset.Attach(reports.read_condition(), kReports);
    waitset.Attach(stop.get(), kStop);
    thread = std::thread([this] { Loop(); });
  }

  void Loop() {
    while (!stop.triggered()) {
      waitset.WaitForever();
      try {
        // Reports first, then plans: every plan delivered before a report is known when
        // that report is handled (a client reports only on plans it has received).
        std::vector<std::pair<dds::TrackingReport, std::string>> batch;
        reports.Take([&](const tlqr_idl_TrackingReport& s, const dds_sample_info_t& info) {
          batch.emplace_back(dds::ToTrackingReport(s), reports.WriterParticipant(info.publication_handle));
        });
        plans.Take([this](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
          OnPlan(std::make_shared<const dds::PlanMessage>(dds::ToPlanMessage(s)));
        });
        for (const auto& [r, sender] : batch) OnReport(r, sender);
      } catch (const std::exception& e) {
        spdlog::warn("monitor: dropped a malformed sample: {}", e.what());
      }
    }
  }

  void OnPlan(const Shared& shared) {
    const dds::PlanMessage& m = *shared;
    if (!m.plan.ok()) return;
    std::lock_guard lock(mutex);
    auto [it, inserted] = tracks.try_emplace(m.client_id);
    Track& t = it->second;
    t.active = Clock::now();
    // Fencing: a stale answer (its request went to another server since) is never followed.
    if (!t.fence.Admit(m.request_id, m.target_epoch)) {
      ++owner.fenced_;
      spdlog::info("monitor: stale plan {} rev {} of {} ignored (target epoch {})", m.plan.plan_id,
                   m.plan.revision, m.client_id, m.target_epoch);
      return;
    }
    if (t.current && t.current->plan.plan_id == m.plan.plan_id) {
      // The plan followed: a newer revision, or the copy of this revision that every monitor
      // picks (a republished reply at a higher epoch; of two monitors' revisions, one).
      if (!dds::Supersedes(m, *t.current)) return;
      if (m.plan.revision == t.current->plan.revision) {
        t.current = shared;
        return;
      }
    }
    // A plan arrives twice when the server hands it over directly (Follow) and then over the
    // topic: the second copy, or an older plan arriving late, must not replace a newer one.
    for (const auto& [id, revision] : t.seen) {
      if (id == m.plan.plan_id && revision >= m.plan.revision) return;
    }
    t.seen.emplace_back(m.plan.plan_id, m.plan.revision);
    if (t.seen.size() > kSeenPlans) t.seen.pop_front();
    Followed(t, shared);
  }

  // The reported error against the plan's threshold, or with replan_metric "mahalanobis"
  // d^2 of the reported state on the plan's predicted tube against the chi-square level
  // (eval/replan_rule.hpp). False when the report cannot be judged (step outside the plan).
  static bool Measure(const dds::PlanMessage& current, const dds::TrackingReport& r,
                      double* measure, double* threshold) {
    if (current.request.replan_metric != "mahalanobis") return true;
    const Plan& p = current.plan;
    const int k = r.step - p.start_step;
    if (k < 0 || k > p.horizon || r.state.size() != p.nx) return false;
    try {
      const ReplanRule rule = ReplanRuleFor(current.request);
      *measure = TrackingMeasure(rule, k, r.state - p.nominal.states.col(k), p);
      *threshold = TriggerLevel(rule, p.nx);
      return true;
    } catch (const std::exception& e) {
      spdlog::warn("mahalanobis rule for {}: {}", r.client_id, e.what());
      return false;
    }
  }

  /// `sender`: the participant whose writer delivered the report. Only the participant that
  /// requested the plan may steer it: a report under its client id from anyone else (plan ids
  /// are readable on tlqr/plan) is dropped and counted.
  void OnReport(const dds::TrackingReport& r, const std::string& sender) {
    std::optional<Request> request;
    dds::ReplanEvent event;
    {
      std::lock_guard lock(mutex);
      auto it = tracks.find(r.client_id);
      if (it == tracks.end()) return;
      Track& t = it->second;
      t.active = Clock::now();
      if (!t.current) return;
      if (r.plan_id != t.current->plan.plan_id || r.revision != t.current->plan.revision) {
        Shared reported = Reported(t, r);
        if (!reported) return;  // an older revision, or a plan not among its last ones
        t.current = reported;
      }
      const dds::PlanMessage& current = *t.current;
      const Plan& p = current.plan;
      if (!current.requester.empty() && sender != current.requester) {
        if (owner.foreign_reports_++ % 1000 == 0) {
          spdlog::warn("monitor: dropped a tracking report under client id '{}' from participant "
                       "{}, which did not request its plan ({} such reports so far)",
                       r.client_id, sender.empty() ? "(unknown)" : sender, owner.foreign_reports_.load());
        }
        return;
      }
      if (owns && !owns(current)) {  // another live server follows this client
        spdlog::trace("report {} step {}: not ours", r.client_id, r.step);
        return;
      }
      double measure = r.error, threshold = current.replan_threshold;
      if (!Measure(current, r, &measure, &threshold) || !(measure > threshold)) return;
      event = {r.client_id, p.plan_id, dds::ReplanEventKind::kSkipped, p.revision,
               p.revision, r.step, measure, threshold, "", Status::kOk, ""};
      if (t.in_flight) {
        event.reason = "a replan is in flight";
      } else if (Clock::now() < t.quiet_until ||
                 (r.plan_id == t.quiet_plan && r.step >= t.quiet_from_step &&
                  r.step < t.quiet_from_step + config.cooldown_steps)) {
        event.reason = "cool-down";
      } else if (!(request = ReplanRequest(current, r, config.replan_deadline))) {
        event.reason = "nothing left to plan";
      } else {
        t.in_flight = true;
        event.kind = dds::ReplanEventKind::kTriggered;
        event.to_revision = p.revision + 1;
        event.reason = "tracking_error";
      }
    }
    Publish(event);
    if (!request) return;
    spdlog::info("replan {} rev {} at step {}: error {:.4f} > {:.4f}", r.client_id,
                 event.from_revision, r.step, r.error, event.threshold);
    SolveJob job{*request, Clock::now() + config.replan_deadline};
    auto done = [this, event, request = *request](Plan plan) mutable {
      Finish(event, std::move(request), std::move(plan));
    };
    if (!submit(std::move(job), done)) {
      Finish(event, std::move(*request),
             Plan::Failure(Status::kBusy, "replan: the solver queue is full"));
    }
  }

  /// Like the server's replies (server.cpp): a reliable keep-all writer whose readers lag
  /// (a peer server killed: its readers hold back acknowledgements until its DDS lease ends)
  /// times out after max_blocking; written again for up to 60 s. An exception here would
  /// leave the solver thread that runs Finish and end the process (seen with fleet_bench
  /// --kill-after-s). False when it could not be written.
  bool WriteAgainWhileFull(const dds::PlanMessage& m) {
    const auto give_up = Clock::now() + std::chrono::seconds(60);
    for (int attempt = 1;; ++attempt) {
      try {
        plan_writer.Write(dds::PlanSample(m).get());
        return true;
      } catch (const dds::Error& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT || Clock::now() >= give_up) {
          spdlog::error("monitor: revision {} of {} not written: {}", m.plan.revision, m.client_id, e.what());
          return false;
        }
        spdlog::warn("monitor: revision {} of {}: the plan writer is full; writing again (attempt {})",
                     m.plan.revision, m.client_id, attempt + 1);
      } catch (const std::exception& e) {
        spdlog::error("monitor: revision {} of {} not written: {}", m.plan.revision, m.client_id, e.what());
        return false;
      }
    }
  }

  void Finish(dds::ReplanEvent event, Request request, Plan plan) {
    std::shared_ptr<dds::PlanMessage> next;
    Shared previous;
    {
      std::lock_guard lock(mutex);
      auto it = tracks.find(event.client_id);
      if (it == tracks.end()) return;
      Track& t = it->second;
      t.in_flight = false;
      const Plan* cur = t.current ? &t.current->plan : nullptr;  // set: a replan needs one
      if (!cur || cur->plan_id != event.plan_id || cur->revision != event.from_revision) {
        // Dropped, not tried: no cool-down (the newer plan is judged afresh).
        plan = Plan::Failure(Status::kInternalError, "replan superseded by a newer plan");
      } else if (plan.ok() && owns && !owns(*t.current)) {
        // Ownership moved while this replan was solved (lease boundary): the new owner
        // handles the client's reports now; publishing would give a second revision. No
        // cool-down either: should the client come back, its reports are judged afresh.
        ++owner.fenced_;
        plan = Plan::Failure(Status::kInternalError, "replan dropped: another server owns the client now");
      } else {
        // Published or failed in the solver: the client is left alone for the cool-down.
        t.quiet_until = Clock::now() + config.cooldown;
        t.quiet_plan = event.plan_id;
        t.quiet_from_step = event.step;
      }
      if (plan.ok()) {
        plan.plan_id = cur->plan_id;
        plan.revision = cur->revision + 1;
        plan.start_step = event.step;
        plan.replan_reason = event.reason;
        plan.trigger_error = event.trigger_error;
        request.warm_start.reset();
        const dds::PlanMessage& c = *t.current;
        previous = t.current;
        next = std::make_shared<dds::PlanMessage>(dds::PlanMessage{
            c.client_id, c.request_id, std::move(plan), c.replan_threshold, server_id, solves(),
            std::move(request), c.requester, c.target_epoch, server_id});
        Followed(t, next);
        t.seen.emplace_back(next->plan.plan_id, next->plan.revision);
        if (t.seen.size() > kSeenPlans) t.seen.pop_front();
        t.written = true;
      }
    }
    if (next && !WriteAgainWhileFull(*next)) {
      // Not published: the client's reports still name the plan it follows, so that one
      // stays current here (else no later report of this client would be judged).
      std::lock_guard lock(mutex);
      if (auto it = tracks.find(event.client_id); it != tracks.end() && it->second.current == next) {
        it->second.current = previous;
      }
      plan = Plan::Failure(Status::kInternalError, "replan: the plan could not be written");
      next.reset();
    }
    if (next) {
      if (published) published(*next);
      ++owner.replans_;
      spdlog::info("replanned {}: rev {} from step {} published", event.client_id, next->plan.revision,
                   next->plan.start_step);
      event.kind = dds::ReplanEventKind::kPublished;
      event.status = Status::kOk;
    } else {
      event.kind = dds::ReplanEventKind::kFailed;
      event.status = plan.status;
      event.message = plan.message;
      spdlog::warn("replan {} failed: {}", event.client_id, plan.message);
    }
    Publish(event);
  }

  void Publish(const dds::ReplanEvent& e) {
    try {
      events.Write(dds::ReplanEventSample(e).get());
    } catch (const std::exception& ex) {
      spdlog::warn("monitor: replan event not published: {}", ex.what());
    }
  }
};

ReplanMonitor::ReplanMonitor(const dds::Participant& participant, MonitorConfig config,
                             Submit submit, Solves solves, std::string server_id, Owns owns,
                             Published published)
    : impl_(std::make_unique<Impl>(*this, participant, config, std::move(submit),
                                   std::move(solves), std::move(server_id), std::move(owns),
                                   std::move(published))) {}

void ReplanMonitor::Sweep(std::chrono::milliseconds idle) {
  std::vector<std::string> unregister;
  {
    std::lock_guard lock(impl_->mutex);
    const auto now = Clock::now();
    for (auto it = impl_->tracks.begin(); it != impl_->tracks.end();) {
      if (!it->second.in_flight && now - it->second.active >= idle) {
        if (it->second.written) unregister.push_back(it->first);
        it = impl_->tracks.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (const auto& id : unregister) {
    dds::PlanMessage key;
    key.client_id = id;
    try {
      impl_->plan_writer.Unregister(dds::PlanSample(key).get());
    } catch (const std::exception& e) {
      spdlog::warn("monitor: unregister {}: {}", id, e.what());
    }
  }
}

std::size_t ReplanMonitor::clients() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->tracks.size();
}

ReplanMonitor::~ReplanMonitor() { Stop(); }

void ReplanMonitor::Follow(std::shared_ptr<const dds::PlanMessage> plan) { impl_->OnPlan(plan); }

void ReplanMonitor::Report(const dds::TrackingReport& report, const std::string& sender) {
  impl_->OnReport(report, sender);
}

void ReplanMonitor::Stop() {
  if (!impl_->thread.joinable()) return;
  impl_->stop.Trigger();
  impl_->thread.join();
}

}  // namespace tlqr::server
