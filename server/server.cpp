#include "server.hpp"

#include <spdlog/spdlog.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <set>
#include <stdexcept>

#include "dispatch.hpp"
#include "intake.hpp"
#include "monitor_link.hpp"
#include "reply.hpp"
#include "tlqr/dds/mapping.hpp"
#include "tlqr/dds/plan_writers.hpp"
#include "tlqr/dds/server_directory.hpp"
#include "tlqr/dds/topics.hpp"
#include "monitor.hpp"
#include "plan_store.hpp"
#include "tlqr/types/limits.hpp"
#include "request_cache.hpp"
#include "ros2_door.hpp"
#include "tlqr/runtime/version.hpp"

namespace tlqr::server {

namespace {
using Clock = std::chrono::steady_clock;
constexpr dds_attach_t kStop = 2, kPlans = 3, kStatus = 4, kDeferred = 5;
}  // namespace

struct Server::Impl {
  ServerConfig config;
  std::unique_ptr<WorkerPool> pool;  // before DDS: workers are spawned without DDS sockets
  dds::Participant participant;
  dds::Topic<tlqr_idl_PlanRequest> request_topic;
  dds::Topic<tlqr_idl_Plan> plan_topic;
  dds::Topic<tlqr_idl_ServerStatus> status_topic;
  std::optional<dds::Reader<tlqr_idl_PlanRequest>> requests;
  dds::PlanWriters plans;  // one, or one per client partition (config.client_partitions)
  dds::Writer<tlqr_idl_ServerStatus> status;
  dds::Reader<tlqr_idl_Plan> plan_reader;  // every server's plans: the PlanStore
  dds::ServerDirectory directory;          // the live servers
  dds::GuardCondition stop;
  // Requests are taken on Cyclone's delivering thread (a request listener: no wake-up of a
  // thread of ours before the solver's). Taking in (plans, statuses and requests, and
  // judging them) runs under `intake_mutex`, there or on the main thread, never both at
  // once, and in that order, so a retry's reply and a client's sticky owner are known before
  // its request is judged. Plans are never written under `intake_mutex`: a write can wait
  // for acknowledgements that Cyclone's receive thread, waiting for the mutex, would have to
  // process. So a DDS request's job carries two sinks (ReplyTo): `deferred` for what is
  // answered while it is taken in (refusals, repeated replies; also takeovers), written by
  // the main thread, and `writer` for its solved reply, written by the solver thread.
  std::mutex intake_mutex;
  dds::GuardCondition deferred_ready;
  std::shared_ptr<ReplySink> writer;          // writes to the plan topic now (WritePlan)
  std::shared_ptr<DeferredReplies> deferred;  // flushed to `writer` by the main thread
  ReplyTo dds_reply;                          // {deferred, writer}
  RequestCache cache;
  PlanStore store;
  // Replies waiting until the plan writer matches their requester's plan reader (Publish).
  struct AwaitingMatch {
    std::shared_ptr<const dds::PlanMessage> reply;
    const char* what;
    Clock::time_point since;
  };
  std::mutex awaiting_mutex;
  std::vector<AwaitingMatch> awaiting_match;  // under awaiting_mutex
  static constexpr auto kRequesterMatchWait = std::chrono::seconds(10);
  static constexpr std::size_t kMaxMatchedRequesters = 16384;
  std::mutex matched_mutex;
  std::set<std::string> matched_requesters;  // participants whose plan reader matched
  Replier replier;
  Dispatch dispatch;
  Intake intake;
  std::mutex written_mutex;
  std::map<std::string, Clock::time_point> written;  // clients this server's writer holds
  std::set<std::pair<std::string, std::string>> adopted;  // (client, plan@revision) republished
  std::uint64_t last_solves = 0;
  Clock::time_point last_status_time = Clock::now();
  // This process's own loop stalled (frozen, SIGSTOP, swapped out; CheckStall): its view of
  // the live set is stale (peers look gone) until fresh statuses are read, so no takeover
  // and no answer for another target before adopt_after. Atomic: intake reads them on the
  // DDS listener's thread, which can run before the main loop has seen the stall.
  std::atomic<Clock::time_point> last_pass{Clock::now()};
  std::atomic<Clock::time_point> adopt_after{Clock::time_point{}};
  double solves_per_s = 0;
  std::unique_ptr<ReplanMonitor> monitor;
  std::unique_ptr<Ros2Door> ros2;  // [ros2] enabled (docs/ros2.md)
  std::atomic<bool> draining{false};
  std::atomic<std::uint64_t> replies_total{0}, ignored_total{0}, unknown_target_total{0};
  // Requests addressed to a server that is not live in this server's view (a mistyped or
  // stale target, a server that died or is monitor-only), by (client id, request id): held
  // for one lease, since the target may be a server whose status has not reached this one
  // yet, then answered by the client's owner (docs/protocol.md "Routing"). Under `intake_mutex`.
  struct Held {
    std::shared_ptr<const dds::RequestMessage> request;
    Clock::time_point since;  ///< the first copy's arrival
  };
  std::map<std::pair<std::string, std::string>, Held> held;
  static constexpr std::size_t kMaxHeld = 1024;

  static ServerConfig WithPoolReserve(ServerConfig c) {
    c.pool.heap_reserve_bytes = c.heap_reserve_bytes;
    return c;
  }

  explicit Impl(ServerConfig c)
      : config(WithPoolReserve(std::move(c))),
        pool(std::make_unique<WorkerPool>(config.pool)),
        participant(config.dds),
        request_topic(participant), plan_topic(participant), status_topic(participant),
        plans(participant, plan_topic, dds::qos::PlanWriter(), config.client_partitions, kMaxIdLength),
        status(participant, status_topic, dds::qos::ServerStatus(config.lease)),
        plan_reader(participant, plan_topic,
                    dds::qos::PeerPlanReader().Partitions(dds::PlanReaderPartitions(""))),
        directory(participant),
        stop(participant),
        deferred_ready(participant),
        writer(std::make_shared<FunctionSink>(
            [this](std::shared_ptr<const dds::PlanMessage> m, const char* what) { WritePlan(m, what); })),
        deferred(std::make_shared<DeferredReplies>([this] { deferred_ready.Trigger(); })),
        dds_reply{deferred, writer},
        cache(config.cache_entries, config.cache_bytes, config.refusal_holdoff),
        replier({config.server_id, config.monitor.default_threshold, [this] { return pool->solves(); },
                 [this](const std::shared_ptr<const dds::PlanMessage>& reply) {
                   if (monitor) monitor->Follow(reply);
                 }},
                cache),
        dispatch({config.server_id,
                  [this](SolveJob job, WorkerPool::Done done) { return pool->Submit(std::move(job), std::move(done)); },
                  [this] { return pool->capacity(); }},
                 replier, cache, store),
        intake({config.default_deadline_ms, [this] { return draining.load(); }}, cache, store, replier, dispatch) {
    monitor = LinkMonitor(participant, config, *pool, store,
                          [this](const std::string& client_id, const std::string& sticky) {
                            return Owner(client_id, sticky);
                          },
                          [this](const dds::PlanMessage& revision) {
                            if (ros2) ros2->OnPlan(std::make_shared<const dds::PlanMessage>(revision));
                          });
    if (!config.monitor_only) requests.emplace(participant, request_topic, dds::qos::RequestReader());
    if (config.ros2.enabled && !config.monitor_only) {
      ros2 = std::make_unique<Ros2Door>(
          participant, config.ros2, config.server_id,
          [this](std::shared_ptr<const dds::RequestMessage> m) { return SubmitForeign(std::move(m)); },
          [this](const dds::TrackingReport& r, const std::string& sender) {
            if (monitor) monitor->Report(r, sender);
          });
    }
    spdlog::info("tlqr_server {} ({}): domain {}, dds config {}, {} workers, monitor {}, plans in {}",
                 config.server_id, config.monitor_only ? "monitor only" : "planning service",
                 participant.domain(), participant.config_source(), pool->workers(),
                 monitor ? "on" : "off",
                 config.client_partitions ? "each client's partition" : "the default partition");
  }

  /// A request from another door (ROS 2): judged like one read from tlqr/plan_request,
  /// untargeted (its client's owner answers), under `intake_mutex`; any thread. False when it is
  /// left to another server.
  bool SubmitForeign(std::shared_ptr<const dds::RequestMessage> m) {
    std::lock_guard lock(intake_mutex);
    const bool mine = OwnerIsMe(m->client_id);
    if (mine) {
      OnRequest(std::move(m));
    } else {
      ++ignored_total;
    }
    return mine;
  }

  /// The ownership rule of membership.hpp over the live servers, this one included while it
  /// serves (its own status may not have come back yet).
  std::string Owner(const std::string& client_id, const std::string& sticky) const {
    std::vector<std::string> live = directory.membership().Live(Clock::now());
    if (!draining && !config.monitor_only &&
        !std::binary_search(live.begin(), live.end(), config.server_id)) {
      live.insert(std::upper_bound(live.begin(), live.end(), config.server_id), config.server_id);
    }
    if (!sticky.empty() && std::binary_search(live.begin(), live.end(), sticky)) return sticky;
    return dds::RendezvousOwner(client_id, live);
  }

  /// Whether this server answers for the client's owner (empty: none live, e.g. while
  /// draining; this server then answers, busy).
  bool OwnerIsMe(const std::string& client_id) const {
    const std::string owner = Owner(client_id, store.LatestServer(client_id));
    return owner == config.server_id || owner.empty();
  }

  enum class Route {
    kMine,           ///< this server answers
    kOther,          ///< another live server answers (ignored here)
    kUnknownTarget,  ///< addressed to a server that is not live here: held (see `held`)
  };
  /// Routing: a request addressed to a live server is that server's alone; an untargeted one
  /// (an older client, or one that cannot read statuses) is answered by the owner in this
  /// server's view; one addressed to a server that is not live is held, then the owner's.
  /// A target longer than any server id can be (a refused sample) counts as none.
  Route RouteOf(const dds::RequestMessage& m) const {
    const std::string& target = m.target_server;
    if (target.empty() || target.size() > kMaxIdLength) {
      return OwnerIsMe(m.client_id) ? Route::kMine : Route::kOther;
    }
    if (target == config.server_id) return Route::kMine;
    if (directory.membership().IsLive(target, Clock::now())) return Route::kOther;
    return Route::kUnknownTarget;
  }

  /// What the reply to a request with an unknown target says besides its own message.
  std::string UnknownTargetNote(const std::string& target) const {
    return "target_server " + Quote(target) + " is not a live server; answered by '" + config.server_id +
           "', the client's owner; address requests to a live server's id, or leave target_server empty";
  }

  /// The plan writer keeps all and is reliable: a write blocks up to its max_blocking (1 s)
  /// while the data its readers have not acknowledged passes Cyclone's WhcHigh, then fails
  /// with a timeout. Under heavy loss the acknowledgements can lag for longer
  /// (reliability.burst_loss at 20 % loss: about one run in six), and a reply given up then
  /// was lost for good. So a full writer is written to again, for up to 60 s.
  void WriteAgainWhileFull(const tlqr_idl_Plan& sample, const dds::PlanMessage& m, const char* what) {
    const auto give_up = Clock::now() + std::chrono::seconds(60);
    for (int attempt = 1;; ++attempt) {
      try {
        plans.Write(sample);
        return;
      } catch (const dds::Error& e) {
        if (e.code() != DDS_RETCODE_TIMEOUT || Clock::now() >= give_up) throw;
        spdlog::warn("{} to {}/{}: the plan writer is full (readers have not acknowledged its "
                     "data); writing again (attempt {})", what, m.client_id, m.request_id, attempt + 1);
      }
    }
  }

  /// Whether the plan writer has matched a plan reader of participant `sender` (who sent
  /// the request). Participants seen matched are remembered (a lookup per reply otherwise).
  /// `refresh`: ask DDS when `sender` is not known matched yet (else only what is known).
  bool RequesterMatched(const std::string& sender, bool refresh = true) {
    if (sender.empty()) return true;  // an older client, or unknown: nothing to wait for
    std::lock_guard lock(matched_mutex);
    if (matched_requesters.count(sender)) return true;
    if (!refresh) return false;
    RefreshMatchedLocked();
    return matched_requesters.count(sender) > 0;
  }

  /// Learns the participants of the plan readers matched now (matched_mutex held).
  void RefreshMatchedLocked() {
    if (matched_requesters.size() > kMaxMatchedRequesters) matched_requesters.clear();
    for (auto& p : plans.MatchedReaderParticipants()) matched_requesters.insert(std::move(p));
  }

  /// The writer sink: a reply to a participant whose plan reader this server's plan writer
  /// has not matched yet waits (main thread, up to kRequesterMatchWait) until it has:
  /// discovery runs each way on its own, a request can arrive first, and what the
  /// transient-local writer wrote before it matched a reader reaches that reader only as the
  /// latest plan per client (the replies before it were lost: reliability.burst_loss,
  /// docs/protocol.md "Pitfalls"). Others are written now (WriteNow).
  /// The ROS 2 door gets the plan first and at once: its service replies go on their own
  /// topic, and a ROS 2 client need not read tlqr/plan, so the native write is not held for it.
  void WritePlan(const std::shared_ptr<const dds::PlanMessage>& m, const char* what) {
    const bool ros2_reply = ros2 && ros2->OnPlan(m);
    if (!ros2_reply && !RequesterMatched(m->requester)) {
      spdlog::debug("{} {}/{}: waiting until the plan writer matches the requester's plan reader", what,
                    m->client_id, m->request_id);
      {
        std::lock_guard lock(awaiting_mutex);
        awaiting_match.push_back({m, what, Clock::now()});
      }
      deferred_ready.Trigger();  // wakes the main thread, which looks again every 5 ms
      return;
    }
    WriteNow(m, what);
  }

  /// Replies that wait for their requester's plan reader (Publish): written once it matched,
  /// or once kRequesterMatchWait passed (a participant that reads no plans; the requester is
  /// then taken as matched), or all at once when `all`. Main thread.
  void PublishAwaitingMatch(bool all = false) {
    std::vector<AwaitingMatch> waiting;
    {
      std::lock_guard lock(awaiting_mutex);
      if (awaiting_match.empty()) return;
      waiting.swap(awaiting_match);
    }
    const auto now = Clock::now();
    {
      std::lock_guard lock(matched_mutex);
      RefreshMatchedLocked();  // one look at DDS for the whole pass
    }
    std::vector<AwaitingMatch> still;
    for (auto& a : waiting) {
      const bool expired = now - a.since >= kRequesterMatchWait;
      if (!all && !expired && !RequesterMatched(a.reply->requester, /*refresh=*/false)) {
        still.push_back(std::move(a));
        continue;
      }
      if (expired) {
        spdlog::warn("{} {}/{}: no plan reader of the requester matched within {} ms; written anyway", a.what,
                     a.reply->client_id, a.reply->request_id,
                     std::chrono::duration_cast<std::chrono::milliseconds>(kRequesterMatchWait).count());
        std::lock_guard lock(matched_mutex);
        matched_requesters.insert(a.reply->requester);
      }
      try {
        WriteNow(a.reply, a.what);
      } catch (const std::exception& e) {
        spdlog::error("{} to {}/{} failed: {}", a.what, a.reply->client_id, a.reply->request_id, e.what());
      }
    }
    if (!still.empty()) {
      std::lock_guard lock(awaiting_mutex);
      awaiting_match.insert(awaiting_match.end(), std::make_move_iterator(still.begin()),
                            std::make_move_iterator(still.end()));
    }
  }

  bool HasAwaitingMatch() {
    std::lock_guard lock(awaiting_mutex);
    return !awaiting_match.empty();
  }

  /// Writes a plan now and records it in this server's own store (its plan reader does not
  /// get this participant's plans back: no local delivery, wake-up and copy on the reply
  /// path). Never under `intake_mutex` (see there).
  static bool IsRefusal(const dds::PlanMessage& m) {
    return m.plan.revision == 0 && (m.plan.status == Status::kBusy || m.plan.status == Status::kInternalError);
  }

  void WriteNow(const std::shared_ptr<const dds::PlanMessage>& m, const char* what) {
    // A transient refusal (Keep::kForget): the cache's hold-off for copies of its request
    // starts once it is written (or its write failed), whatever happens below
    // (request_cache.hpp; docs/protocol.md, retries).
    struct RefusalGuard {
      RequestCache* cache;
      const dds::PlanMessage* m;
      ~RefusalGuard() {
        if (cache) cache->RefusalWritten(m->client_id, m->request_id, m->plan.plan_id);
      }
    } refusal_guard{IsRefusal(*m) ? &cache : nullptr, m.get()};
    const auto now = Clock::now();
    // A reply to a sample whose ids break their limit (docs/protocol.md, Limits): no client
    // can have such an id, so nothing of it is kept: not in the store, and its plan instance
    // is unregistered once written (else the writer would keep it, ids and all, for late
    // joiners: a megabyte per distinct over-long id, for as long as the client looks active).
    const bool keep = !HasOverlongIds(*m);
    if (keep) {
      std::lock_guard lock(written_mutex);
      written[m->client_id] = now;
    }
    const dds::PlanSample sample(*m);
    WriteAgainWhileFull(sample.get(), *m, what);
    ++replies_total;
    if (!keep) {
      plans.Unregister(sample.get());
      return;
    }
    store.Add(m, now);
    spdlog::debug("{} {}/{}: {} ({}) epoch {}", what, m->client_id, m->request_id,
                  ToString(m->plan.status), m->plan.plan_id, m->target_epoch);
  }

  /// A request this server answers (`note`: for the reply's message, UnknownTargetNote()).
  void OnRequest(std::shared_ptr<const dds::RequestMessage> m, const std::string& note = {}) {
    intake.Submit(std::move(m), dds_reply, note);
  }

  /// Writes what was answered while taken in (main thread, not under `intake_mutex`).
  void PublishDeferred() {
    deferred_ready.Reset();
    deferred->Flush(*writer);
  }

  /// Plans, membership, then requests (see `intake_mutex`); on any thread.
  void TakeIn() {
    std::lock_guard lock(intake_mutex);
    try {
      TakePlans();
      directory.Poll();
      TakeRequests();
    } catch (const std::exception& e) {
      spdlog::error("intake: {}", e.what());
    }
  }

  void TakeRequests() {
    if (!requests) return;
    requests->Take([this](const tlqr_idl_PlanRequest& s, const dds_sample_info_t& info) {
      std::shared_ptr<const dds::RequestMessage> m;
      try {
        dds::RequestMessage received = dds::ToRequestMessage(s);
        received.sender = requests->WriterParticipant(info.publication_handle);
        m = std::make_shared<const dds::RequestMessage>(std::move(received));
      } catch (const std::exception& e) {
        spdlog::warn("unreadable request dropped: {}", e.what());
        return;
      }
      // Who sent what (tests/reliability/security_test.sh counts these): ids as quoted in
      // messages (bounded), the writer's participant GUID.
      if (spdlog::should_log(spdlog::level::debug)) {
        spdlog::debug("received request {}/{} from participant {} (target {}, epoch {})", Shown(m->client_id),
                      Shown(m->request_id), m->sender.empty() ? "unknown" : m->sender,
                      m->target_server.empty() ? "none" : Shown(m->target_server), m->target_epoch);
      }
      // Every request sample, whoever it is addressed to: its target epoch fences stale
      // answers. Not a refused one: it is no request (and its epoch may be negative).
      if (m->refused.empty() && store.NoteRequest(*m, Clock::now())) {
        spdlog::info("request {}/{} re-addressed to {} (target epoch {})", m->client_id, m->request_id,
                     m->target_server.empty() ? "its owner" : m->target_server, m->target_epoch);
      }
      switch (RouteOf(*m)) {
        case Route::kMine:
          OnRequest(m);
          return;
        case Route::kOther:
          ++ignored_total;
          spdlog::trace("request {}/{} left to {}", m->client_id, m->request_id,
                        m->target_server.empty() ? "its owner" : m->target_server);
          return;
        case Route::kUnknownTarget:
          Hold(m);
          return;
      }
    });
  }

  /// A request for an unknown target (Route::kUnknownTarget; under `intake_mutex`).
  void Hold(const std::shared_ptr<const dds::RequestMessage>& m) {
    // Answered already (e.g. an earlier copy, released here): the owner answers a resend at
    // once, with that reply (Admit() republishes it). Not when this server's live set may be
    // stale: a server that resumes from a freeze sees every peer gone, and would answer a
    // request that its client has addressed to a live peer, which answered it (a second
    // answer); held for a lease, it is dropped when the target's status comes in.
    if (store.Reply(m->client_id, m->request_id) && !ViewSuspect(Clock::now())) {
      if (OwnerIsMe(m->client_id)) {
        OnRequest(m, UnknownTargetNote(m->target_server));
      } else {
        ++ignored_total;
      }
      return;
    }
    const auto key = std::make_pair(m->client_id, m->request_id);
    if (auto it = held.find(key); it != held.end()) {
      it->second.request = m;  // a resend: the latest copy, the first one's time
      return;
    }
    if (held.size() >= kMaxHeld) {
      if (OwnerIsMe(m->client_id)) {
        intake.Count();
        replier.Refuse(*m, {Status::kBusy, "server busy: " + std::to_string(kMaxHeld) +
                                               " requests for unknown target servers wait already; retry later",
                            Keep::kBypass},
                       *deferred, UnknownTargetNote(m->target_server));
      } else {
        ++ignored_total;
      }
      return;
    }
    held.emplace(key, Held{m, Clock::now()});
    spdlog::debug("request {}/{} addressed to {}, which is not live here: held for one lease", m->client_id,
                  m->request_id, Shown(m->target_server));
  }

  /// Held requests whose lease is over go to the client's owner; those whose target came
  /// up, that another server answered or that the client sent elsewhere are dropped.
  /// Main thread, under `intake_mutex`.
  void ReleaseHeld() {
    const auto now = Clock::now();
    for (auto it = held.begin(); it != held.end();) {
      const dds::RequestMessage& m = *it->second.request;
      const auto a = store.Address(m.client_id, m.request_id);
      const bool moved = a && (a->epoch > m.target_epoch ||
                               (a->epoch == m.target_epoch && !a->target.empty() && a->target != m.target_server));
      if (moved || directory.membership().IsLive(m.target_server, now)) {
        ++ignored_total;
        it = held.erase(it);
        continue;
      }
      if (now - it->second.since < config.lease) {
        ++it;
        continue;
      }
      const auto request = std::move(it->second.request);
      it = held.erase(it);
      if (!OwnerIsMe(request->client_id)) {
        ++ignored_total;
        continue;
      }
      ++unknown_target_total;
      spdlog::info("request {}/{} was addressed to {}, not a live server for a lease: answered here as the "
                   "client's owner", request->client_id, request->request_id, Quote(request->target_server));
      OnRequest(request, UnknownTargetNote(request->target_server));
    }
  }

  /// A reply seen on the plan topic answers a held request (e.g. a draining target's busy).
  void AnsweredElsewhere(const char* client_id, const char* request_id, int epoch) {
    if (held.empty() || client_id == nullptr || request_id == nullptr) return;
    auto it = held.find(std::make_pair(std::string(client_id), std::string(request_id)));
    if (it != held.end() && epoch >= it->second.request->target_epoch) {
      ++ignored_total;
      held.erase(it);
    }
  }

  void TakePlans() {
    plan_reader.Take([this](const tlqr_idl_Plan& s, const dds_sample_info_t&) {
      if (s.revision == 0) AnsweredElsewhere(s.client_id, s.request_id, s.target_epoch);
      try {
        if (!store.Add(dds::ToPlanMessage(s), Clock::now())) {
          spdlog::info("stale plan {} rev {} for {}/{} from {} ignored: its request is at a higher "
                       "target epoch than {}", s.plan_id, s.revision, s.client_id, s.request_id,
                       s.publisher != nullptr && *s.publisher ? s.publisher : s.server_id, s.target_epoch);
        }
      } catch (const std::exception& e) {
        spdlog::warn("unreadable plan ignored: {}", e.what());
      }
    });
  }

  /// The main loop passes here at least every status period (its wait's deadline): a longer
  /// gap is a stall of this process (frozen, SIGSTOP, a write blocked during a cable cut), so
  /// its view of the live set is stale: no takeover for one lease. A peer's last status seen
  /// can be a status period older than the stall's start, so a peer looks gone after a stall
  /// of lease - status period already (a 1.7 s freeze with a 1.5 s lease and 0.25 s periods
  /// made a server take over a live peer's client and republish its plan: a second answer).
  /// Never below 1.5 periods, so that a loop a little late is not a stall.
  std::chrono::milliseconds StallLimit() const {
    return std::max(config.lease - config.status_period, config.status_period * 3 / 2);
  }
  void CheckStall() {
    const auto now = Clock::now();
    const auto last = last_pass.load();
    if (now - last > StallLimit()) {
      spdlog::warn("this server stalled for {} ms: no takeover for one lease",
                   std::chrono::duration_cast<std::chrono::milliseconds>(now - last).count());
      adopt_after = now + config.lease;
    }
    last_pass = now;
  }
  /// The live set seen here may be stale: a stall was found less than a lease ago, or the
  /// main loop has not passed for longer than a stall (it is stalled, or resumes just now).
  bool ViewSuspect(Clock::time_point now) const {
    return now < adopt_after.load() || now - last_pass.load() > StallLimit();
  }

  /// Takeover: the latest plans of clients whose server left the set and that this server
  /// now owns are republished by this server's writer, so that they stay on the topic for
  /// late joiners (a restarted server, a reconnecting client) after their writer is gone.
  void AdoptOrphans() {
    if (config.monitor_only || draining) return;
    const auto now = Clock::now();
    if (now < adopt_after.load()) return;
    auto gone = [&](const std::string& id) {
      return id != config.server_id && !directory.membership().IsLive(id, now);
    };
    for (const auto& p : store.Orphans(gone)) {
      if (Owner(p->client_id, {}) != config.server_id) continue;
      auto key = std::make_pair(p->client_id, p->plan.plan_id + "@" + std::to_string(p->plan.revision));
      if (!adopted.insert(key).second) continue;
      spdlog::info("takeover: client {} (plan {} rev {} of {})", p->client_id, p->plan.plan_id,
                   p->plan.revision, p->server_id);
      try {
        deferred->Send(replier.Restamp(*p, p->target_epoch), "republish");
      } catch (const std::exception& e) {
        spdlog::warn("takeover of {} not republished: {}", p->client_id, e.what());
      }
    }
  }

  /// Idle clients (docs/protocol.md): forgotten after client_idle; this writer unregisters
  /// their plan instance (unregister, not dispose: another server's copy stays valid).
  void SweepIdle() {
    const auto now = Clock::now();
    for (const auto& id : store.Sweep(now, config.client_idle)) {
      for (auto it = adopted.begin(); it != adopted.end();) {
        it = it->first == id ? adopted.erase(it) : std::next(it);
      }
    }
    std::vector<std::string> idle;
    {
      std::lock_guard lock(written_mutex);
      for (auto it = written.begin(); it != written.end();) {
        if (now - it->second >= config.client_idle && !store.Latest(it->first)) {
          idle.push_back(it->first);
          it = written.erase(it);
        } else {
          ++it;
        }
      }
    }
    for (const auto& id : idle) {
      dds::PlanMessage key;
      key.client_id = id;
      try {
        plans.Unregister(dds::PlanSample(key).get());
        spdlog::debug("client {} idle: plan instance unregistered", id);
      } catch (const std::exception& e) {
        spdlog::warn("unregister {}: {}", id, e.what());
      }
    }
  }

  void PublishStatus() {
    dds::ServerStatus s;
    s.server_id = config.server_id;
    s.version = runtime::kVersion;
    s.workers = pool->workers();
    s.queue_depth = pool->queued();
    s.queue_capacity = pool->capacity();
    s.in_flight = pool->running();
    s.requests_total = intake.requests_total();
    s.replies_total = replies_total;
    s.solves_total = pool->solves();
    s.busy_total = replier.busy_total();
    s.replans_total = monitor ? monitor->replans() : 0;
    s.draining = draining;
    s.accepts_requests = !config.monitor_only;
    s.lease_ms = static_cast<int>(config.lease.count());
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last_status_time).count();
    if (dt > 0.05) {
      solves_per_s = static_cast<double>(s.solves_total - last_solves) / dt;
      last_solves = s.solves_total;
      last_status_time = now;
    }
    s.solves_per_s = solves_per_s;
    s.load = s.workers > 0 ? static_cast<double>(s.queue_depth + s.in_flight) / s.workers : 0;
    s.clients = static_cast<int>(store.held());
    s.ignored_total = ignored_total;
    s.fenced_total = store.fenced() + dispatch.dropped_total() + (monitor ? monitor->fenced() : 0);
    char host[256] = {};
    gethostname(host, sizeof host - 1);
    s.host = host;
    status.Write(dds::ServerStatusSample(s).get());
  }
};

Server::Server(ServerConfig config) {
  if (config.server_id.empty()) config.server_id = DefaultServerId();
  impl_ = std::make_unique<Impl>(std::move(config));
}

Server::~Server() = default;

void Server::Shutdown() { impl_->stop.Trigger(); }

int Server::Run() {
  Impl& s = *impl_;
  dds::WaitSet waitset(s.participant);
  waitset.Attach(s.plan_reader.read_condition(), kPlans);
  waitset.Attach(s.directory.read_condition(), kStatus);
  waitset.Attach(s.deferred_ready.get(), kDeferred);
  waitset.Attach(s.stop.get(), kStop);
  if (s.requests) s.requests->OnDataAvailable([&s] { s.TakeIn(); });
  if (s.ros2) s.ros2->Start();
  auto adopt = [&s] {
    std::lock_guard lock(s.intake_mutex);
    s.directory.Poll();  // the statuses that came in meanwhile first: who is live now
    s.AdoptOrphans();
  };
  auto release = [&s] {
    std::lock_guard lock(s.intake_mutex);
    if (s.held.empty()) return;
    try {
      s.ReleaseHeld();
    } catch (const std::exception& e) {
      spdlog::error("held requests: {}", e.what());
    }
  };
  auto next_status = Clock::now();
  std::uint64_t generation = s.directory.membership().generation();
  while (!s.stop.triggered()) {
    s.CheckStall();
    if (Clock::now() >= next_status) {
      s.PublishStatus();
      adopt();  // also catches servers that fell silent (lease passed, no event)
      s.SweepIdle();
      if (s.monitor) s.monitor->Sweep(s.config.client_idle);
      next_status = Clock::now() + s.config.status_period;
    }
    // Replies waiting for their requester's plan reader are looked at every 5 ms.
    waitset.WaitUntil(s.HasAwaitingMatch() ? std::min(next_status, Clock::now() + std::chrono::milliseconds(5))
                                        : next_status);
    s.CheckStall();
    s.TakeIn();
    if (const auto g = s.directory.membership().generation(); g != generation) {
      generation = g;
      adopt();
    }
    release();
    s.PublishDeferred();
    s.PublishAwaitingMatch();
  }
  // Drain: late requests get `busy`, queued and running ones are solved and answered.
  spdlog::info("shutting down: answering {} queued and {} running requests", s.pool->queued(),
               s.pool->running());
  s.draining = true;
  s.PublishStatus();  // leave the routing set now: clients send new requests elsewhere
  const auto grace_end = Clock::now() + s.config.drain_grace;
  waitset.Detach(s.stop.get());
  while (Clock::now() < grace_end) {
    waitset.WaitUntil(s.HasAwaitingMatch() ? std::min(grace_end, Clock::now() + std::chrono::milliseconds(5)) : grace_end);
    s.TakeIn();
    s.PublishDeferred();
    s.PublishAwaitingMatch();
  }
  if (s.requests) s.requests->StopListening();  // waits for an intake in progress
  if (s.ros2) s.ros2->Stop();
  s.PublishDeferred();
  if (s.monitor) s.monitor->Stop();
  s.pool->Drain();
  s.PublishAwaitingMatch(/*all=*/true);
  s.PublishStatus();
  if (!s.plans.WaitForAcks(std::chrono::milliseconds(2000))) {
    spdlog::warn("some readers did not acknowledge the last plans");
  }
  spdlog::info("stopped: {} requests, {} replies, {} solves ({} in-process: {} woke a solver thread, "
               "{} missed polls), {} busy, {} left to other servers, {} for unknown targets answered, "
               "{} solved replies dropped (fencing), {} copies of refused requests absorbed",
               s.intake.requests_total(), s.replies_total.load(),
               s.pool->solves(), s.pool->fast_solves(), s.pool->fast_wakeups(), s.pool->poll_misses(),
               s.replier.busy_total(), s.ignored_total.load(), s.unknown_target_total.load(),
               s.dispatch.dropped_total(), s.intake.absorbed_total());
  return 0;
}

}  // namespace tlqr::server
