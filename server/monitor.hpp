#pragma once
/// @file monitor.hpp
/// The replanning monitor (docs/protocol.md). Follows every client's latest plan (from the
/// plan topic, so it works in its own process and after a late start: plans are
/// transient-local and carry the request they answer) and its tracking reports. When a
/// report's error exceeds the plan's replan threshold it replans from the reported state
/// over the remaining horizon to the same goal, warm-started from the current plan's tail,
/// and publishes revision + 1 starting at the reported step.
///
/// Rules: reports about another plan or an older revision are ignored, and so are reports
/// whose writer belongs to another DDS participant than the one that requested the plan; at most one replan
/// in flight per client; after a replan (or a failed one) triggered at step s the client is
/// left alone for the cool-down (the reports of steps s .. s + cooldown_steps - 1 of that
/// plan, and MonitorConfig::cooldown of wall time); a replan whose plan was superseded
/// meanwhile, or whose client another server owns by then, is dropped without a cool-down.
///
/// Several servers (docs/protocol.md): every monitor follows every client's latest plan (the plan
/// topic carries plans of all servers), but only the owner of a client (Owns: the server of
/// its latest revision while it lives, else the rendezvous winner) handles its reports, so a
/// dead server's clients are replanned by the server that takes them over, from the plan
/// it already holds.
///
/// Fencing (docs/protocol.md, reply_fence.hpp): a plan answering a request at a lower target
/// epoch than the highest one seen for it (a stale answer of a server the client left) is
/// never followed; a follower of such a plan switches to the new target's answer when it
/// arrives. At the same revision the copy dds::Supersedes picks is followed (every monitor
/// picks the same one), and a replan is published only if this server still owns the
/// client when the solve ends.

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "config.hpp"
#include "tlqr/protocol/messages.hpp"
#include "tlqr/dds/participant.hpp"
#include "worker_pool.hpp"

namespace tlqr::server {

/// Builds the replan request: `current`'s request from `report.state` over the remaining
/// horizon, warm-started from the current plan's tail. nullopt when nothing remains to plan
/// (the report is at or past the plan's last step, or before its first).
std::optional<Request> ReplanRequest(const dds::PlanMessage& current,
                                     const dds::TrackingReport& report,
                                     std::chrono::milliseconds deadline);

class ReplanMonitor {
 public:
  /// Queues a solve; false when it cannot be queued (the replan then fails as busy).
  using Submit = std::function<bool(SolveJob, WorkerPool::Done)>;
  /// The server's solve counter, stamped on published plans.
  using Solves = std::function<std::uint64_t()>;
  /// Scale-out: true when this server owns the client of `current` (its latest
  /// plan revision), i.e. handles its reports; by default every client is ours.
  using Owns = std::function<bool(const dds::PlanMessage& current)>;
  /// Told of every revision this monitor publishes (the monitor's plan reader, like the
  /// server's, does not get its own participant's plans back).
  using Published = std::function<void(const dds::PlanMessage& revision)>;

  ReplanMonitor(const dds::Participant& participant, MonitorConfig config, Submit submit,
                Solves solves, std::string server_id, Owns owns = {}, Published published = {});
  ~ReplanMonitor();
  ReplanMonitor(const ReplanMonitor&) = delete;
  ReplanMonitor& operator=(const ReplanMonitor&) = delete;

  /// Stops following reports; replans in flight still publish when they finish, so drain
  /// the solver pool before destroying the monitor.
  void Stop();
  /// Follows `plan` now: a plan of this participant (the server's reply), which the
  /// monitor's reader does not receive (it reads other participants' plans only). Shared,
  /// not copied: the reply is written right after.
  void Follow(std::shared_ptr<const dds::PlanMessage> plan);
  /// A tracking report that came another way than tlqr/tracking (the ROS 2 door), with the
  /// participant (GUID hex) whose writer sent it: handled as one read there.
  void Report(const dds::TrackingReport& report, const std::string& sender);
  std::uint64_t replans() const { return replans_.load(); }
  /// Tracking reports dropped because their writer's participant did not request the plan.
  std::uint64_t foreign_reports() const { return foreign_reports_.load(); }
  /// Stale plans ignored (fencing) and replans dropped because ownership moved meanwhile.
  std::uint64_t fenced() const { return fenced_.load(); }
  /// Forgets clients with no plan and no report for `idle` (docs/protocol.md, idle
  /// clients); the monitor's plan
  /// writer unregisters their instances. Safe from any thread.
  void Sweep(std::chrono::milliseconds idle);
  /// Clients followed now.
  std::size_t clients() const;

 private:
  std::atomic<std::uint64_t> replans_{0};  // before impl_: its threads count here
  std::atomic<std::uint64_t> foreign_reports_{0};
  std::atomic<std::uint64_t> fenced_{0};
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tlqr::server
