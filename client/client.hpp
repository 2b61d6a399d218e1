#pragma once
/// @file client.hpp
/// The C++ client of the tlqr planning service: request a plan (timeout, retries with the
/// same request id), receive later revisions of it, report tracking.
///
/// One Client per client id; several Clients may share one Participant (one per process).
/// A background thread takes this client's plans and replan events (filtered by client id)
/// and wakes whoever waits. Thread-safe.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "tlqr/protocol/messages.hpp"
#include "tlqr/dds/participant.hpp"

namespace tlqr::client {

using Clock = std::chrono::steady_clock;

struct ClientOptions {
  std::string client_id;  ///< empty = "<host>-<pid>-<n>"
  /// How long the first request waits for a server to be discovered (then its plan has
  /// status timeout and a message starting with kNoServer).
  std::chrono::milliseconds discovery_timeout{5000};
  /// Called (on the receive thread, no lock held) for every plan discarded as stale: an
  /// answer at target epoch `stale.target_epoch` to a request this client has since
  /// addressed to another server (epoch `current`). E.g. the CLI prints a line.
  std::function<void(const dds::PlanMessage& stale, int current)> on_stale = {};
  /// Called (on the receive thread, no lock held) for every plan accepted: a reply or a
  /// revision past the fence, after waiters were woken. E.g. a fleet of simulated robots
  /// in one process takes its plans from here instead of a thread per robot waiting.
  std::function<void(const std::shared_ptr<const dds::PlanMessage>& plan)> on_plan = {};
  /// A caller waiting for a reply (RequestPlan, WaitReply) first polls for it this long, then
  /// blocks. 0 (the default): it blocks at once. Polling saves the wake-up of the waiting
  /// thread and keeps its core awake (measured in docs/benchmarks.md "Service"). It costs up
  /// to this much CPU per request, and where the client shares cores with the server the
  /// polling thread competes with the solvers (longer tails): for clients with a core to
  /// spare and fast plans.
  std::chrono::microseconds busy_wait{0};
  /// Many clients in one process (a fleet of robots): all clients of a participant with
  /// this option share one plan reader, one replan-event reader and one server directory,
  /// and each plan is handed to the client whose id it carries. Without it every client
  /// has its own filtered readers, and each plan reaching the process is deserialized once
  /// per client to be filtered (the cost per plan grows with the fleet; measured in
  /// docs/benchmarks.md "Fleet"). With it a client does not get the plans published for
  /// its id before it was created (no late-joiner replay), and client ids must differ
  /// within the participant.
  bool shared_readers = false;
};

/// How the message of a request that found no server begins.
inline constexpr const char* kNoServer = "no tlqr_server found";

struct RequestOptions {
  std::string request_id;                  ///< empty = a new unique id
  std::chrono::milliseconds timeout{15000};  ///< total, over all attempts
  /// 0: send once. Otherwise resend (same request id) until the timeout, 250 ms apart at
  /// first, doubling up to min(timeout / (retries + 1), 1 s).
  int retries = 2;
};

class Client {
 public:
  /// @throws tlqr::dds::Error when the readers and writers cannot be created.
  Client(const dds::Participant& participant, ClientOptions options = {});
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  const std::string& id() const;

  /// Sends the request and waits for its reply, resending it (same id, RequestOptions) while
  /// none came. Never throws for a missing server: the plan then has status timeout and a
  /// message saying so. The reply is not kept (ReplyCount of its id is 0 afterwards).
  dds::PlanMessage RequestPlan(const Request& request, const RequestOptions& options = {});
  /// RequestPlan() without the copy: the reply as received, shared and immutable (never
  /// null). RequestPlan() copies it (a K=1000 plan is ~100 kB; the copy's cost is measured
  /// in docs/benchmarks.md).
  std::shared_ptr<const dds::PlanMessage> RequestPlanShared(const Request& request,
                                                            const RequestOptions& options = {});

  /// Waits (once) until a server's request reader and plan writer are matched (and, within
  /// the same timeout, until a server's status says which servers are live).
  bool WaitForServer(std::chrono::milliseconds timeout);
  /// Writes the request once, addressed to Owner(); returns its id (`request_id` or a new one).
  /// Fencing (docs/protocol.md, reply_fence.hpp): a resend goes to the server the request went
  /// to while that one lives; sending it to another server raises its target epoch, and
  /// from then on plans answering it at a lower epoch (the old server's) are discarded:
  /// they never count as a reply, a revision or the latest plan (StaleCount()).
  std::string Send(const Request& request, const std::string& request_id = {});
  /// WaitReply(), but when the server the request went to leaves the live set meanwhile,
  /// the request is sent again (same id) to the new owner at once.
  std::optional<dds::PlanMessage> WaitReplyOrTakeover(const Request& request,
                                                      const std::string& request_id,
                                                      Clock::time_point deadline);
  /// Scale-out (docs/protocol.md, membership.hpp): the server that owns this client now (the server
  /// of its latest plan while it lives, else the rendezvous winner); empty = none known.
  std::string Owner() const;
  /// Every server heard of, with its latest status and whether it is live now.
  std::vector<std::pair<dds::ServerStatus, bool>> Servers() const;
  /// The first reply to `request_id`, waiting until `deadline`; nullopt on timeout.
  std::optional<dds::PlanMessage> WaitReply(const std::string& request_id, Clock::time_point deadline);
  /// Drops what this client keeps of `request_id` (its reply, its count): for callers of
  /// Send() that took the reply (WaitReply(), ClientOptions::on_plan) and will not resend.
  void Forget(const std::string& request_id);
  /// How many replies arrived for `request_id` so far (a retry answered again counts twice).
  /// The client remembers the 4096 request ids that got replies last (oldest forgotten).
  int ReplyCount(const std::string& request_id) const;
  /// Waits until ReplyCount(request_id) >= n; false on timeout.
  bool WaitReplyCount(const std::string& request_id, int n, Clock::time_point deadline);

  /// The newest revision of `plan_id` above `revision` (>= 0), waiting until `deadline`.
  /// Revisions are kept for the 8 plan ids revised last (the plan being followed stays while
  /// fewer than 8 others are revised after it).
  std::optional<dds::PlanMessage> WaitRevision(const std::string& plan_id, int revision,
                                               Clock::time_point deadline);
  /// After reporting an error above the threshold at `step`: waits until `deadline` for
  /// either a newer revision of `plan_id` (returned) or the monitor's word that it will not
  /// replan this report (skipped or failed event: nullopt, early).
  std::optional<dds::PlanMessage> WaitReplan(const std::string& plan_id, int revision, int step,
                                             Clock::time_point deadline);
  /// Plans discarded so far as stale answers (see Send()).
  std::uint64_t StaleCount() const;
  /// The target epoch of `request_id` (0 until it is re-addressed; -1 if unknown).
  int TargetEpoch(const std::string& request_id) const;
  /// The latest plan this client received (e.g. a late joiner's last plan), if any. Of two
  /// copies of one revision, the one dds::Supersedes picks.
  std::optional<dds::PlanMessage> LatestPlan() const;
  /// LatestPlan(), waiting until `deadline` for one to arrive.
  std::optional<dds::PlanMessage> WaitLatestPlan(Clock::time_point deadline);

  /// Publishes one tracking report (client_id is filled in).
  void Report(dds::TrackingReport report);
  /// Replan events received since the last call.
  std::vector<dds::ReplanEvent> TakeEvents();
  /// Blocks until every reader acknowledged this client's requests (test support).
  bool WaitForRequestAcks(std::chrono::milliseconds timeout);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The process exit status of a plan status (docs/plan.md, statuses: 0 only for ok).
/// ok 0, invalid_request 2, infeasible 3, max_iterations 4, timeout 5, busy 6,
/// internal_error 7; 1 is left for usage and I/O errors.
int ExitCode(Status status);

/// A fresh id: "<host>-<pid>-<counter>-<random>".
std::string NewId(const std::string& prefix = "");

}  // namespace tlqr::client
